#include "case_writer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <glm/geometric.hpp>
#include <map>
#include <numeric>
#include <set>

#include "test_files.hpp"

namespace cfdtiles::foam::testing {
namespace {

glm::dvec3 fan_area(const std::vector<glm::dvec3>& pts, const std::vector<int64_t>& f) {
  glm::dvec3 c(0.0), s(0.0);
  for (int64_t i : f) c += pts[i];
  c /= static_cast<double>(f.size());
  for (size_t i = 0; i < f.size(); ++i) s += glm::cross(pts[f[(i + 1) % f.size()]] - pts[f[i]], c - pts[f[i]]);
  return 0.5 * s;
}

glm::dvec3 point_mean(const std::vector<glm::dvec3>& pts, const std::vector<int64_t>& f) {
  glm::dvec3 c(0.0);
  for (int64_t i : f) c += pts[i];
  return c / static_cast<double>(f.size());
}

// Collects faces with their cells, orients each to point away from its owner's rough centre,
// and orders them as OpenFOAM does: internal by (owner, neighbour), then boundary by patch.
struct FaceSet {
  struct F {
    std::vector<int64_t> pts;
    int64_t own, nei;
    int patch;
  };
  std::vector<F> faces;
  void add(const std::vector<glm::dvec3>& points, std::vector<int64_t> f, int64_t a, int64_t b,
           const glm::dvec3& centre_a, int patch = -1) {
    if (glm::dot(fan_area(points, f), point_mean(points, f) - centre_a) < 0) std::reverse(f.begin(), f.end());
    if (b >= 0 && b < a) {  // the owner is the lower cell; the face points away from it
      std::swap(a, b);
      std::reverse(f.begin(), f.end());
    }
    faces.push_back({f, a, b, patch});
  }
  void finish(TestMesh& m, const std::vector<std::string>& patch_names) {
    std::stable_sort(faces.begin(), faces.end(), [](const F& x, const F& y) {
      bool xi = x.nei >= 0, yi = y.nei >= 0;
      if (xi != yi) return xi;
      if (xi) return x.own != y.own ? x.own < y.own : x.nei < y.nei;
      return x.patch < y.patch;
    });
    for (const F& f : faces) {
      m.faces.push_back(f.pts);
      m.owner.push_back(f.own);
      if (f.nei >= 0) m.neighbour.push_back(f.nei);
    }
    int64_t start = static_cast<int64_t>(m.neighbour.size());
    for (size_t p = 0; p < patch_names.size(); ++p) {
      int64_t n = std::count_if(faces.begin(), faces.end(), [&](const F& f) { return f.patch == static_cast<int>(p); });
      m.patches.push_back({patch_names[p], p == 0 ? "wall" : "processor", start, n});
      start += n;
    }
  }
};

std::string fmt17(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

std::string header(const Variant& v, const char* cls, const char* object, bool binary_ok = true) {
  bool bin = v.binary && binary_ok;
  std::string h = "/* test case written by case_writer.cpp */\nFoamFile\n{\n    version 2.0;\n    format " +
                  std::string(bin ? "binary" : "ascii") + ";\n    class " + cls + ";\n";
  if (bin && v.write_arch)
    h += "    arch \"LSB;label=" + std::to_string(v.label_bits) + ";scalar=" + std::to_string(v.scalar_bits) + "\";\n";
  h += "    object " + std::string(object) + ";\n}\n// * * * //\n\n";
  return h;
}

struct Out {
  const Variant& v;
  std::string s;
  void label(int64_t x) {
    if (v.label_bits == 32) {
      int32_t y = static_cast<int32_t>(x);
      s.append(reinterpret_cast<const char*>(&y), 4);
    } else {
      s.append(reinterpret_cast<const char*>(&x), 8);
    }
  }
  void scalar(double x) {
    if (v.scalar_bits == 32) {
      float y = static_cast<float>(x);
      s.append(reinterpret_cast<const char*>(&y), 4);
    } else {
      s.append(reinterpret_cast<const char*>(&x), 8);
    }
  }
  void open(size_t n) {
    s.append(std::to_string(n)).append(v.inline_counts ? "(" : "\n(").append(v.binary ? "" : "\n");
  }
};

std::string label_list(const Variant& v, const std::vector<int64_t>& l) {
  Out o{v, ""};
  o.open(l.size());
  for (int64_t x : l) {
    if (v.binary) {
      o.label(x);
    } else {
      o.s.append(std::to_string(x)).push_back('\n');
    }
  }
  o.s += ")\n";
  return o.s;
}

std::string vector_list(const Variant& v, const std::vector<glm::dvec3>& pts) {
  Out o{v, ""};
  o.open(pts.size());
  for (const auto& p : pts) {
    if (v.binary) {
      for (int k = 0; k < 3; ++k) o.scalar(p[k]);
    } else {
      o.s.append("(").append(fmt17(p.x)).append(" ").append(fmt17(p.y)).append(" ").append(fmt17(p.z)).append(")\n");
    }
  }
  o.s += ")\n";
  return o.s;
}

std::string face_list(const Variant& v, const TestMesh& m) {
  Out o{v, ""};
  if (v.binary && v.compact) {
    std::vector<int64_t> offsets{0}, flat;
    for (const auto& f : m.faces) {
      flat.insert(flat.end(), f.begin(), f.end());
      offsets.push_back(static_cast<int64_t>(flat.size()));
    }
    return label_list(v, offsets) + "\n" + label_list(v, flat);
  }
  o.open(m.faces.size());
  for (const auto& f : m.faces) {
    o.s.append(std::to_string(f.size())).push_back('(');
    for (size_t i = 0; i < f.size(); ++i) {
      if (v.binary) {
        o.label(f[i]);
      } else {
        if (i) o.s.push_back(' ');
        o.s.append(std::to_string(f[i]));
      }
    }
    o.s += ")\n";
  }
  o.s += ")\n";
  return o.s;
}

}  // namespace

std::string Variant::name() const {
  return std::string(binary ? "binary" : "ascii") + "_l" + std::to_string(label_bits) + "_s" +
         std::to_string(scalar_bits) + (gz ? "_gz" : "") + (mixed_gz ? "_mixedgz" : "") +
         (write_arch ? "" : "_noarch") + (compact ? "" : "_facelist") + (inline_counts ? "_inline" : "");
}

TestMesh hex_block(int nx, int ny, int nz, bool distort, int k_begin, int k_end) {
  if (k_end < 0) k_end = nz;
  TestMesh m;
  const int lz = k_end - k_begin;
  auto pid = [&](int i, int j, int k) -> int64_t { return i + (nx + 1) * (j + (ny + 1) * (k - k_begin)); };
  for (int k = k_begin; k <= k_end; ++k)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) {
        glm::dvec3 p(i, j, k);
        bool interior = i > 0 && i < nx && j > 0 && j < ny && k > 0 && k < nz;
        if (distort && interior)
          p += glm::dvec3(((i * 7 + j * 3 + k) % 5 - 2), ((i + j * 5 + k * 3) % 5 - 2), ((i * 3 + j + k * 7) % 5 - 2)) /
               16.0;
        m.points.push_back(p);
      }
  auto cid = [&](int i, int j, int k) -> int64_t { return i + nx * (j + ny * (k - k_begin)); };
  m.n_cells = static_cast<int64_t>(nx) * ny * lz;
  FaceSet fs;
  for (int k = k_begin; k < k_end; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        int64_t c = cid(i, j, k);
        glm::dvec3 cc(i + 0.5, j + 0.5, k + 0.5);
        // x faces at i and i+1, y at j, j+1, z at k, k+1; each added once by the cell below it.
        std::vector<int64_t> fx1{pid(i + 1, j, k), pid(i + 1, j + 1, k), pid(i + 1, j + 1, k + 1),
                                 pid(i + 1, j, k + 1)};
        std::vector<int64_t> fy1{pid(i, j + 1, k), pid(i, j + 1, k + 1), pid(i + 1, j + 1, k + 1),
                                 pid(i + 1, j + 1, k)};
        std::vector<int64_t> fz1{pid(i, j, k + 1), pid(i + 1, j, k + 1), pid(i + 1, j + 1, k + 1),
                                 pid(i, j + 1, k + 1)};
        fs.add(m.points, fx1, c, i + 1 < nx ? cid(i + 1, j, k) : -1, cc, i + 1 < nx ? -1 : 0);
        fs.add(m.points, fy1, c, j + 1 < ny ? cid(i, j + 1, k) : -1, cc, j + 1 < ny ? -1 : 0);
        int top_patch = k + 1 < nz ? 1 : 0;  // a cut inside the block is a processor patch
        fs.add(m.points, fz1, c, k + 1 < k_end ? cid(i, j, k + 1) : -1, cc, k + 1 < k_end ? -1 : top_patch);
        if (i == 0)
          fs.add(m.points, {pid(0, j, k), pid(0, j + 1, k), pid(0, j + 1, k + 1), pid(0, j, k + 1)}, c, -1, cc, 0);
        if (j == 0)
          fs.add(m.points, {pid(i, 0, k), pid(i, 0, k + 1), pid(i + 1, 0, k + 1), pid(i + 1, 0, k)}, c, -1, cc, 0);
        if (k == k_begin)
          fs.add(m.points, {pid(i, j, k), pid(i + 1, j, k), pid(i + 1, j + 1, k), pid(i, j + 1, k)}, c, -1, cc,
                 k == 0 ? 0 : 1);
      }
  std::vector<std::string> names{"walls"};
  if (k_begin > 0 || k_end < nz) names.push_back("procBoundary");
  fs.finish(m, names);
  return m;
}

TestMesh split_hex() {
  TestMesh m;
  std::map<std::tuple<int, int, int>, int64_t> id;
  auto P = [&](int x, int y, int z) {
    auto key = std::make_tuple(x, y, z);
    auto it = id.find(key);
    if (it != id.end()) return it->second;
    m.points.emplace_back(x, y, z);
    return id[key] = static_cast<int64_t>(m.points.size() - 1);
  };
  m.n_cells = 5;
  FaceSet fs;
  const glm::dvec3 ca(1, 1, 1);
  auto cb = [](int j, int k) { return glm::dvec3(3, j + 0.5, k + 0.5); };
  auto b = [](int j, int k) -> int64_t { return 1 + j + 2 * k; };
  // Cell A: x=0 face, and the four side faces as pentagons (they carry the mid-edge point at x=2).
  fs.add(m.points, {P(0, 0, 0), P(0, 2, 0), P(0, 2, 2), P(0, 0, 2)}, 0, -1, ca, 0);
  fs.add(m.points, {P(0, 0, 0), P(2, 0, 0), P(2, 0, 1), P(2, 0, 2), P(0, 0, 2)}, 0, -1, ca, 0);
  fs.add(m.points, {P(0, 2, 0), P(2, 2, 0), P(2, 2, 1), P(2, 2, 2), P(0, 2, 2)}, 0, -1, ca, 0);
  fs.add(m.points, {P(0, 0, 0), P(2, 0, 0), P(2, 1, 0), P(2, 2, 0), P(0, 2, 0)}, 0, -1, ca, 0);
  fs.add(m.points, {P(0, 0, 2), P(2, 0, 2), P(2, 1, 2), P(2, 2, 2), P(0, 2, 2)}, 0, -1, ca, 0);
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j) {
      // A | B(j,k) at x=2, B's x=4 face, and B's outer y/z faces.
      fs.add(m.points, {P(2, j, k), P(2, j + 1, k), P(2, j + 1, k + 1), P(2, j, k + 1)}, 0, b(j, k), ca);
      fs.add(m.points, {P(4, j, k), P(4, j + 1, k), P(4, j + 1, k + 1), P(4, j, k + 1)}, b(j, k), -1, cb(j, k), 0);
      if (j == 0) fs.add(m.points, {P(2, 0, k), P(4, 0, k), P(4, 0, k + 1), P(2, 0, k + 1)}, b(j, k), -1, cb(j, k), 0);
      if (j == 1) fs.add(m.points, {P(2, 2, k), P(4, 2, k), P(4, 2, k + 1), P(2, 2, k + 1)}, b(j, k), -1, cb(j, k), 0);
      if (k == 0) fs.add(m.points, {P(2, j, 0), P(4, j, 0), P(4, j + 1, 0), P(2, j + 1, 0)}, b(j, k), -1, cb(j, k), 0);
      if (k == 1) fs.add(m.points, {P(2, j, 2), P(4, j, 2), P(4, j + 1, 2), P(2, j + 1, 2)}, b(j, k), -1, cb(j, k), 0);
    }
  fs.add(m.points, {P(2, 1, 0), P(4, 1, 0), P(4, 1, 1), P(2, 1, 1)}, b(0, 0), b(1, 0), cb(0, 0));
  fs.add(m.points, {P(2, 1, 1), P(4, 1, 1), P(4, 1, 2), P(2, 1, 2)}, b(0, 1), b(1, 1), cb(0, 1));
  fs.add(m.points, {P(2, 0, 1), P(4, 0, 1), P(4, 1, 1), P(2, 1, 1)}, b(0, 0), b(0, 1), cb(0, 0));
  fs.add(m.points, {P(2, 1, 1), P(4, 1, 1), P(4, 2, 1), P(2, 2, 1)}, b(1, 0), b(1, 1), cb(1, 0));
  fs.finish(m, {"walls"});
  return m;
}

void write_case(const std::filesystem::path& dir, const TestMesh& m, const Variant& v, const std::string& time,
                int64_t first_cell_value) {
  int file_no = 0;
  auto put = [&](const std::filesystem::path& p, const std::string& bytes) {
    bool gz = v.gz || (v.mixed_gz && (file_no++ % 2 == 0));
    write_file(p, bytes, gz);
  };
  auto mesh = dir / "constant" / "polyMesh";
  put(mesh / "points", header(v, "vectorField", "points") + vector_list(v, m.points));
  put(mesh / "faces", header(v, v.binary && v.compact ? "faceCompactList" : "faceList", "faces") + face_list(v, m));
  std::string owner_header = header(v, "labelList", "owner");
  owner_header.insert(owner_header.find("    object"), "    note \"nPoints:" + std::to_string(m.points.size()) +
                                                           " nCells:" + std::to_string(m.n_cells) + "\";\n");
  put(mesh / "owner", owner_header + label_list(v, m.owner));
  put(mesh / "neighbour", header(v, "labelList", "neighbour") + label_list(v, m.neighbour));
  std::string b = header(v, "polyBoundaryMesh", "boundary", false) + std::to_string(m.patches.size()) + "\n(\n";
  for (const auto& p : m.patches)
    b += "    " + p.name + "\n    {\n        type " + p.type + ";\n        inGroups 1(" + p.type +
         ");\n        nFaces " + std::to_string(p.size) + ";\n        startFace " + std::to_string(p.start) +
         ";\n    }\n";
  put(mesh / "boundary", b + ")\n");
  std::vector<glm::dvec3> u;
  Out ps{v, ""};
  ps.open(static_cast<size_t>(m.n_cells));
  for (int64_t c = 0; c < m.n_cells; ++c) {
    double x = static_cast<double>(first_cell_value + c);
    u.emplace_back(x, -x, 0.5 * x);
    if (v.binary) {
      ps.scalar(0.25 * x);
    } else {
      ps.s.append(fmt17(0.25 * x)).push_back('\n');
    }
  }
  ps.s += ")\n";
  std::string tail = ";\n\nboundaryField\n{\n    walls { type zeroGradient; }\n}\n";
  put(dir / time / "p", header(v, "volScalarField", "p") +
                            "dimensions [0 2 -2 0 0 0 0];\n\ninternalField nonuniform List<scalar> " + ps.s + tail);
  put(dir / time / "U", header(v, "volVectorField", "U") +
                            "dimensions [0 1 -1 0 0 0 0];\n\ninternalField nonuniform List<vector> " +
                            vector_list(v, u) + tail);
  put(dir / time / "T", header(v, "volScalarField", "T") +
                            "Tinit 300;\ndimensions [0 0 0 1 0 0 0];\n\ninternalField uniform $Tinit" + tail);
}

std::vector<glm::dvec3> reference_centres(const TestMesh& m) {
  std::vector<glm::dvec3> cf(m.faces.size()), sf(m.faces.size());
  for (size_t f = 0; f < m.faces.size(); ++f) {
    const auto& face = m.faces[f];
    glm::dvec3 est = point_mean(m.points, face);
    glm::dvec3 sn(0.0), sac(0.0);
    double sa = 0;
    for (size_t i = 0; i < face.size(); ++i) {
      const glm::dvec3& p = m.points[face[i]];
      const glm::dvec3& q = m.points[face[(i + 1) % face.size()]];
      glm::dvec3 n = glm::cross(q - p, est - p);
      sn += n;
      sa += glm::length(n);
      sac += glm::length(n) * (p + q + est);
    }
    cf[f] = face.size() == 3 ? est : sac / (3.0 * sa);
    sf[f] = face.size() == 3
                ? 0.5 * glm::cross(m.points[face[1]] - m.points[face[0]], m.points[face[2]] - m.points[face[0]])
                : 0.5 * sn;
  }
  std::vector<glm::dvec3> cest(static_cast<size_t>(m.n_cells), glm::dvec3(0.0)), out = cest;
  std::vector<double> n(cest.size(), 0.0), vol(cest.size(), 0.0);
  for (size_t f = 0; f < m.faces.size(); ++f) {
    cest[m.owner[f]] += cf[f];
    n[m.owner[f]] += 1;
    if (f < m.neighbour.size()) {
      cest[m.neighbour[f]] += cf[f];
      n[m.neighbour[f]] += 1;
    }
  }
  for (size_t c = 0; c < cest.size(); ++c) cest[c] /= n[c];
  for (size_t f = 0; f < m.faces.size(); ++f) {
    for (int side = 0; side < (f < m.neighbour.size() ? 2 : 1); ++side) {
      int64_t c = side == 0 ? m.owner[f] : m.neighbour[f];
      double v = glm::dot(side == 0 ? sf[f] : -sf[f], cf[f] - cest[c]);
      out[c] += v * (0.75 * cf[f] + 0.25 * cest[c]);
      vol[c] += v;
    }
  }
  for (size_t c = 0; c < out.size(); ++c) out[c] /= vol[c];
  return out;
}

std::vector<glm::dvec3> reference_vertex_average(const TestMesh& m) {
  std::vector<std::set<int64_t>> pts(static_cast<size_t>(m.n_cells));
  for (size_t f = 0; f < m.faces.size(); ++f) {
    pts[m.owner[f]].insert(m.faces[f].begin(), m.faces[f].end());
    if (f < m.neighbour.size()) pts[m.neighbour[f]].insert(m.faces[f].begin(), m.faces[f].end());
  }
  std::vector<glm::dvec3> out;
  for (const auto& s : pts) {
    glm::dvec3 c(0.0);
    for (int64_t p : s) c += m.points[p];
    out.push_back(c / static_cast<double>(s.size()));
  }
  return out;
}

}  // namespace cfdtiles::foam::testing

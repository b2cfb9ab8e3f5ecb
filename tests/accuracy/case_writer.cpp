#include "case_writer.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>

namespace cfdtiles::testing {
namespace {

std::string num(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string header(const std::string& cls, const std::string& object, const std::string& location) {
  return "FoamFile\n{\n    version     2.0;\n    format      ascii;\n    class       " + cls + ";\n    location    \"" +
         location + "\";\n    object      " + object + ";\n}\n\n";
}

double coord(const BlockCase& c, int d, int i) { return c.origin[d] + c.size[d] * i / c.cells[d]; }

struct Writer {
  explicit Writer(const std::filesystem::path& p) : path(p), out(p) {
    if (!out) throw std::runtime_error(p.string() + ": cannot create");
  }
  ~Writer() noexcept(false) {
    out.close();
    if (!out && !std::uncaught_exceptions()) throw std::runtime_error(path.string() + ": write failed");
  }
  std::filesystem::path path;
  std::ofstream out;
};

}  // namespace

std::array<double, 3> block_cell_centre(const BlockCase& c, int i, int j, int k) {
  const int idx[3] = {i, j, k};
  std::array<double, 3> p{};
  for (int d = 0; d < 3; ++d) p[d] = 0.5 * (coord(c, d, idx[d]) + coord(c, d, idx[d] + 1));
  return p;
}

int64_t write_block_case(const std::filesystem::path& dir, const BlockCase& c, const std::vector<ScalarField>& fields) {
  const int nx = c.cells[0], ny = c.cells[1], nz = c.cells[2];
  auto kept = [&](int i, int j, int k) {
    if (i < 0 || j < 0 || k < 0 || i >= nx || j >= ny || k >= nz) return false;
    return !c.keep || c.keep(i, j, k);
  };
  // Cell and point numbering over the kept cells only (x fastest).
  std::vector<int64_t> cell_id(static_cast<size_t>(nx) * ny * nz, -1);
  auto cid = [&](int i, int j, int k) -> int64_t& { return cell_id[(static_cast<size_t>(k) * ny + j) * nx + i]; };
  int64_t n_cells = 0;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        if (kept(i, j, k)) cid(i, j, k) = n_cells++;
  std::vector<int64_t> point_id(static_cast<size_t>(nx + 1) * (ny + 1) * (nz + 1), -1);
  auto pid = [&](int i, int j, int k) -> int64_t& {
    return point_id[(static_cast<size_t>(k) * (ny + 1) + j) * (nx + 1) + i];
  };
  std::vector<std::array<int, 3>> points;
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) {
        bool used = false;
        for (int dk = -1; dk <= 0 && !used; ++dk)
          for (int dj = -1; dj <= 0 && !used; ++dj)
            for (int di = -1; di <= 0 && !used; ++di) used = kept(i + di, j + dj, k + dk);
        if (used) {
          pid(i, j, k) = static_cast<int64_t>(points.size());
          points.push_back({i, j, k});
        }
      }

  // Faces as (points, owner, neighbour). The quad on the +d side of cell (i,j,k), ordered so
  // that its normal points along +d (right-hand rule).
  auto quad = [&](int d, int i, int j, int k) {
    std::array<int64_t, 4> q{};
    if (d == 0) q = {pid(i + 1, j, k), pid(i + 1, j + 1, k), pid(i + 1, j + 1, k + 1), pid(i + 1, j, k + 1)};
    if (d == 1) q = {pid(i, j + 1, k), pid(i, j + 1, k + 1), pid(i + 1, j + 1, k + 1), pid(i + 1, j + 1, k)};
    if (d == 2) q = {pid(i, j, k + 1), pid(i + 1, j, k + 1), pid(i + 1, j + 1, k + 1), pid(i, j + 1, k + 1)};
    return q;
  };
  struct Face {
    std::array<int64_t, 4> p;
    int64_t owner, neighbour;
  };
  std::vector<Face> internal, boundary;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        if (!kept(i, j, k)) continue;
        const int64_t me = cid(i, j, k);
        const int step[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
        for (int d = 0; d < 3; ++d) {
          // +d side: internal face (owner = lower index) or boundary face.
          const int a = i + step[d][0], b = j + step[d][1], e = k + step[d][2];
          if (kept(a, b, e))
            internal.push_back({quad(d, i, j, k), me, cid(a, b, e)});
          else
            boundary.push_back({quad(d, i, j, k), me, -1});
          // -d side: boundary face only (an internal one was written by the lower cell).
          const int ma = i - step[d][0], mb = j - step[d][1], me_ = k - step[d][2];
          if (!kept(ma, mb, me_)) {
            auto q = quad(d, ma, mb, me_);  // the same quad seen from below, reversed: normal -d
            boundary.push_back({{q[0], q[3], q[2], q[1]}, me, -1});
          }
        }
      }

  const auto mesh = dir / "constant" / "polyMesh";
  std::filesystem::create_directories(mesh);
  {
    Writer w(mesh / "points");
    w.out << header("vectorField", "points", "constant/polyMesh") << points.size() << "\n(\n";
    for (const auto& p : points)
      w.out << "(" << num(coord(c, 0, p[0])) << " " << num(coord(c, 1, p[1])) << " " << num(coord(c, 2, p[2])) << ")\n";
    w.out << ")\n";
  }
  const size_t n_faces = internal.size() + boundary.size();
  {
    Writer w(mesh / "faces");
    w.out << header("faceList", "faces", "constant/polyMesh") << n_faces << "\n(\n";
    for (const auto* list : {&internal, &boundary})
      for (const auto& f : *list) w.out << "4(" << f.p[0] << " " << f.p[1] << " " << f.p[2] << " " << f.p[3] << ")\n";
    w.out << ")\n";
  }
  {
    Writer w(mesh / "owner");
    w.out << header("labelList", "owner", "constant/polyMesh") << n_faces << "\n(\n";
    for (const auto* list : {&internal, &boundary})
      for (const auto& f : *list) w.out << f.owner << "\n";
    w.out << ")\n";
  }
  {
    Writer w(mesh / "neighbour");
    w.out << header("labelList", "neighbour", "constant/polyMesh") << internal.size() << "\n(\n";
    for (const auto& f : internal) w.out << f.neighbour << "\n";
    w.out << ")\n";
  }
  {
    Writer w(mesh / "boundary");
    w.out << header("polyBoundaryMesh", "boundary", "constant/polyMesh") << "1\n(\n    walls\n    {\n"
          << "        type            wall;\n        nFaces          " << boundary.size()
          << ";\n        startFace       " << internal.size() << ";\n    }\n)\n";
  }
  const auto tdir = dir / c.time;
  std::filesystem::create_directories(tdir);
  for (const auto& f : fields) {
    Writer w(tdir / f.name);
    w.out << header("volScalarField", f.name, c.time) << "dimensions      [0 2 -2 0 0 0 0];\n\n"
          << "internalField   nonuniform List<scalar>\n"
          << n_cells << "\n(\n";
    for (int k = 0; k < nz; ++k)
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i)
          if (kept(i, j, k)) w.out << num(f.value(i, j, k)) << "\n";
    w.out << ")\n;\n\nboundaryField\n{\n    walls\n    {\n        type            zeroGradient;\n    }\n}\n";
  }
  return n_cells;
}

}  // namespace cfdtiles::testing

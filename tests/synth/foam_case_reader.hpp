// A deliberately small, independent reader of the cases cfdtiles-synth writes, so that the generator's
// tests do not depend on the project's reader (whose tests in turn use the generator). It reads one
// polyMesh and p/U of one time, ascii or binary, plain or .gz, and computes OpenFOAM's cell centres.
#pragma once

#include <zlib.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "subprocess.hpp"

namespace synth_test {

namespace fs = std::filesystem;
using Vec = std::array<double, 3>;

// Runs cfdtiles-synth with the arguments; returns the exit status, output in *log.
inline int run_synth(const std::string& args, std::string* log = nullptr) {
  const cfdtiles::testing::Outcome r =
      cfdtiles::testing::run_shell(cfdtiles::testing::bin("cfdtiles-synth").string() + " " + args + " 2>&1");
  if (log) *log = r.out;
  return r.status;
}

// A fresh, empty temporary directory removed at scope exit.
struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& name)
      : path(fs::temp_directory_path() / ("synth_test_" + name + "_" + std::to_string(::getpid()))) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
  std::string str(const std::string& sub = "") const { return (path / sub).string(); }
};

// Whole file, gunzipped when name.gz exists instead of name.
inline std::string slurp(const fs::path& path) {
  if (fs::exists(path)) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }
  const fs::path gz = path.string() + ".gz";
  gzFile f = gzopen(gz.c_str(), "rb");
  if (!f) throw std::runtime_error("missing " + path.string() + "[.gz]");
  std::string out;
  char buf[1 << 16];
  for (int n; (n = gzread(f, buf, sizeof buf)) > 0;) out.append(buf, static_cast<size_t>(n));
  gzclose(f);
  return out;
}

struct Header {
  bool binary = false;
  int label_bytes = 4, scalar_bytes = 8;
  std::string cls, note;
};

// Parses the FoamFile dictionary; returns the position of the body.
inline size_t parse_header(const std::string& s, Header& h) {
  const size_t start = s.find("FoamFile");
  const size_t end = s.find('}', start);
  if (start == std::string::npos || end == std::string::npos) throw std::runtime_error("no FoamFile header");
  const std::string dict = s.substr(start, end - start);
  auto value = [&](const std::string& key) {
    const size_t k = dict.find("    " + key + " ");
    if (k == std::string::npos) return std::string();
    const size_t v = dict.find_first_not_of(' ', k + key.size() + 4);
    if (dict[v] == '"') return dict.substr(v + 1, dict.find('"', v + 1) - v - 1);  // quoted: arch, note
    return dict.substr(v, dict.find(';', v) - v);
  };
  h.binary = value("format") == "binary";
  h.cls = value("class");
  h.note = value("note");
  const std::string arch = value("arch");
  if (arch.find("label=64") != std::string::npos) h.label_bytes = 8;
  if (arch.find("scalar=32") != std::string::npos) h.scalar_bytes = 4;
  // Past the "// * * *" separator line that follows the dictionary.
  return s.find('\n', s.find("//", end)) + 1;
}

// Reads "N (" ... ")" at pos (after skipping whitespace) with `width` scalars per item.
class ListReader {
 public:
  ListReader(const std::string& s, const Header& h) : s_(s), h_(h) {}

  int64_t count(size_t& pos) const {
    pos = s_.find_first_not_of(" \n\t", pos);
    char* end = nullptr;
    const long long n = std::strtoll(s_.c_str() + pos, &end, 10);
    pos = static_cast<size_t>(end - s_.c_str());
    if (s_[pos] == '\n') ++pos;
    if (s_[pos] != '(') throw std::runtime_error("expected '(' after list size");
    ++pos;
    return n;
  }
  std::vector<int64_t> labels(size_t& pos) const {
    const int64_t n = count(pos);
    std::vector<int64_t> out(static_cast<size_t>(n));
    for (auto& v : out) v = h_.binary ? binary_label(pos) : static_cast<int64_t>(ascii_number(pos));
    close(pos);
    return out;
  }
  std::vector<double> scalars(size_t& pos, int width) const {
    const int64_t n = count(pos);
    std::vector<double> out(static_cast<size_t>(n * width));
    for (auto& v : out) v = h_.binary ? binary_scalar(pos) : ascii_number(pos);
    close(pos, width > 1);
    return out;
  }
  // faceList (ascii) or faceCompactList (binary) as offsets + flat labels.
  void faces(size_t& pos, std::vector<int64_t>& offsets, std::vector<int64_t>& flat) const {
    if (h_.binary) {
      offsets = labels(pos);
      flat = labels(pos);
      return;
    }
    const int64_t n = count(pos);
    offsets.assign(1, 0);
    for (int64_t f = 0; f < n; ++f) {
      const int64_t k = static_cast<int64_t>(ascii_number(pos));
      for (int64_t q = 0; q < k; ++q) flat.push_back(static_cast<int64_t>(ascii_number(pos)));
      offsets.push_back(static_cast<int64_t>(flat.size()));
    }
    close(pos, true);
  }

 private:
  int64_t binary_label(size_t& pos) const {
    if (h_.label_bytes == 4) {
      int32_t v;
      std::memcpy(&v, s_.data() + pos, 4);
      pos += 4;
      return v;
    }
    int64_t v;
    std::memcpy(&v, s_.data() + pos, 8);
    pos += 8;
    return v;
  }
  double binary_scalar(size_t& pos) const {
    if (h_.scalar_bytes == 4) {
      float v;
      std::memcpy(&v, s_.data() + pos, 4);
      pos += 4;
      return v;
    }
    double v;
    std::memcpy(&v, s_.data() + pos, 8);
    pos += 8;
    return v;
  }
  // Next number, skipping blanks and the parentheses of vectors and faces.
  double ascii_number(size_t& pos) const {
    pos = s_.find_first_not_of(" \n\t()", pos);
    char* end = nullptr;
    const double v = std::strtod(s_.c_str() + pos, &end);
    if (end == s_.c_str() + pos) throw std::runtime_error("bad number at byte " + std::to_string(pos));
    pos = static_cast<size_t>(end - s_.c_str());
    return v;
  }
  // The list's ')' (after the last item's own ')' for vectors and faces in ASCII).
  void close(size_t& pos, bool item_paren = false) const {
    for (int round = (item_paren && !h_.binary) ? 0 : 1; round < 2; ++round) {
      pos = s_.find_first_not_of(" \n\t", pos);
      if (s_[pos] != ')') throw std::runtime_error("expected ')' at byte " + std::to_string(pos));
      ++pos;
    }
  }
  const std::string& s_;
  const Header& h_;
};

struct PatchInfo {
  std::string name, type;
  int64_t n_faces = 0, start = 0;
  int my_proc = -1, neighb_proc = -1;
};

struct Mesh {
  Header points_header, owner_header;
  std::vector<Vec> points;
  std::vector<int64_t> face_offsets, face_labels, owner, neighbour;
  std::vector<PatchInfo> patches;
  int64_t n_cells = 0;
  int64_t faces() const { return static_cast<int64_t>(owner.size()); }
};

inline std::vector<PatchInfo> parse_boundary(const std::string& s) {
  std::vector<PatchInfo> out;
  Header h;
  size_t pos = parse_header(s, h);
  pos = s.find('(', pos) + 1;
  std::istringstream in(s.substr(pos));
  std::string tok;
  PatchInfo cur;
  while (in >> tok) {
    if (tok == ")") break;
    if (tok == "{") continue;
    if (tok == "}") {
      out.push_back(cur);
      cur = PatchInfo{};
      continue;
    }
    if (cur.name.empty()) {
      cur.name = tok;
      continue;
    }
    std::string value;
    in >> value;
    if (!value.empty() && value.back() == ';') value.pop_back();
    if (tok == "type") cur.type = value;
    if (tok == "nFaces") cur.n_faces = std::stoll(value);
    if (tok == "startFace") cur.start = std::stoll(value);
    if (tok == "myProcNo") cur.my_proc = std::stoi(value);
    if (tok == "neighbProcNo") cur.neighb_proc = std::stoi(value);
  }
  return out;
}

inline Mesh read_mesh(const fs::path& case_dir) {
  const fs::path dir = case_dir / "constant" / "polyMesh";
  Mesh m;
  {
    const std::string s = slurp(dir / "points");
    size_t pos = parse_header(s, m.points_header);
    const std::vector<double> xyz = ListReader(s, m.points_header).scalars(pos, 3);
    for (size_t i = 0; i < xyz.size(); i += 3) m.points.push_back({xyz[i], xyz[i + 1], xyz[i + 2]});
  }
  {
    const std::string s = slurp(dir / "faces");
    Header h;
    size_t pos = parse_header(s, h);
    ListReader(s, h).faces(pos, m.face_offsets, m.face_labels);
  }
  {
    const std::string s = slurp(dir / "owner");
    size_t pos = parse_header(s, m.owner_header);
    m.owner = ListReader(s, m.owner_header).labels(pos);
  }
  {
    const std::string s = slurp(dir / "neighbour");
    Header h;
    size_t pos = parse_header(s, h);
    m.neighbour = ListReader(s, h).labels(pos);
  }
  m.patches = parse_boundary(slurp(dir / "boundary"));
  for (int64_t o : m.owner) m.n_cells = std::max(m.n_cells, o + 1);
  for (int64_t n : m.neighbour) m.n_cells = std::max(m.n_cells, n + 1);
  return m;
}

// internalField of a volScalarField (width 1) or volVectorField (width 3).
inline std::vector<double> read_internal_field(const fs::path& file, int width) {
  const std::string s = slurp(file);
  Header h;
  parse_header(s, h);
  size_t pos = s.find("internalField");
  pos = s.find('>', pos) + 1;
  return ListReader(s, h).scalars(pos, width);
}

inline Vec sub(const Vec& a, const Vec& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline Vec cross(const Vec& a, const Vec& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
inline double dot(const Vec& a, const Vec& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// OpenFOAM's face centre and area vector: triangle fan about the point average.
inline void face_geometry(const Mesh& m, int64_t f, Vec& centre, Vec& area) {
  const int64_t b = m.face_offsets[f], e = m.face_offsets[f + 1];
  Vec avg{0, 0, 0};
  for (int64_t q = b; q < e; ++q)
    for (int a = 0; a < 3; ++a) avg[a] += m.points[m.face_labels[q]][a] / static_cast<double>(e - b);
  Vec sum_n{0, 0, 0}, sum_ac{0, 0, 0};
  double sum_a = 0;
  for (int64_t q = b; q < e; ++q) {
    const Vec& p0 = m.points[m.face_labels[q]];
    const Vec& p1 = m.points[m.face_labels[q + 1 < e ? q + 1 : b]];
    const Vec c{p0[0] + p1[0] + avg[0], p0[1] + p1[1] + avg[1], p0[2] + p1[2] + avg[2]};
    const Vec n = cross(sub(p1, p0), sub(avg, p0));
    const double a = std::sqrt(dot(n, n));
    for (int k = 0; k < 3; ++k) sum_n[k] += n[k], sum_ac[k] += a * c[k];
    sum_a += a;
  }
  for (int k = 0; k < 3; ++k) centre[k] = sum_a > 0 ? sum_ac[k] / (3.0 * sum_a) : avg[k];
  area = {0.5 * sum_n[0], 0.5 * sum_n[1], 0.5 * sum_n[2]};
}

// OpenFOAM's cell centres (pyramid volumes about the mean of the face centres) and the sum of each
// cell's outward face area vectors (zero for a closed cell).
inline void cell_geometry(const Mesh& m, std::vector<Vec>& centres, std::vector<Vec>& area_sum) {
  const size_t nc = static_cast<size_t>(m.n_cells);
  std::vector<Vec> fc(m.owner.size()), fa(m.owner.size()), est(nc, Vec{0, 0, 0});
  std::vector<int> nf(nc, 0);
  area_sum.assign(nc, Vec{0, 0, 0});
  for (size_t f = 0; f < m.owner.size(); ++f) {
    face_geometry(m, static_cast<int64_t>(f), fc[f], fa[f]);
    const int64_t cells[2] = {m.owner[f], f < m.neighbour.size() ? m.neighbour[f] : -1};
    for (int s = 0; s < 2; ++s) {
      if (cells[s] < 0) continue;
      for (int k = 0; k < 3; ++k) {
        est[cells[s]][k] += fc[f][k];
        area_sum[cells[s]][k] += s == 0 ? fa[f][k] : -fa[f][k];
      }
      ++nf[cells[s]];
    }
  }
  for (size_t c = 0; c < nc; ++c)
    for (int k = 0; k < 3; ++k) est[c][k] /= nf[c];
  std::vector<Vec> sum_vc(nc, Vec{0, 0, 0});
  std::vector<double> sum_v(nc, 0.0);
  for (size_t f = 0; f < m.owner.size(); ++f) {
    const int64_t cells[2] = {m.owner[f], f < m.neighbour.size() ? m.neighbour[f] : -1};
    for (int s = 0; s < 2; ++s) {
      if (cells[s] < 0) continue;
      const int64_t c = cells[s];
      const double v = std::abs(dot(fa[f], sub(fc[f], est[c])));
      for (int k = 0; k < 3; ++k) sum_vc[c][k] += v * (0.75 * fc[f][k] + 0.25 * est[c][k]);
      sum_v[c] += v;
    }
  }
  centres.resize(nc);
  for (size_t c = 0; c < nc; ++c)
    for (int k = 0; k < 3; ++k) centres[c][k] = sum_vc[c][k] / sum_v[c];
}

}  // namespace synth_test

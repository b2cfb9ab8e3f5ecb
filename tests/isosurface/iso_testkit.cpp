#include "iso_testkit.hpp"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "cfdtiles/tiler/build_pipeline.hpp"
#include "cfdtiles/isosurface/tile_store.hpp"
#include "subprocess.hpp"

namespace cfdtiles::iso::testing {
namespace fs = std::filesystem;
namespace {

const std::vector<build::QuantitySpec> kQuantities = {
    {"p", 1, {0, 2, -2, 0, 0, 0, 0}, "m^2 s^-2"}, {"q", 1, {0, 0, 0, 0, 0, 0, 0}, ""}, {"U", 3, {0, 1, -1, 0, 0, 0, 0}, "m s^-1"}};

// The cells of one z slab of the finest voxels, values computed as they are read.
class SlabReader : public build::PieceReader {
 public:
  SlabReader(const FieldCase& c, int64_t k0, int64_t k1) : c_(c), k_(k0), k1_(k1) {
    const RegionGrid g = RegionGrid::make(c.area, c.region_size);
    const int64_t n = int64_t{1} << c.max_lod;
    for (int d = 0; d < 3; ++d) {
      cells_[d] = g.dims[d] * n;
      h_[d] = (c.area.max[d] - c.area.min[d]) / static_cast<double>(cells_[d]);
    }
  }
  bool next(build::CellChunk& chunk, size_t) override {
    chunk.centres.clear();
    chunk.values.assign(3, {});
    if (k_ >= k1_) return false;
    for (int64_t j = 0; j < cells_[1]; ++j)
      for (int64_t i = 0; i < cells_[0]; ++i) {
        const glm::dvec3 x(c_.area.min[0] + (static_cast<double>(i) + 0.5) * h_[0],
                           c_.area.min[1] + (static_cast<double>(j) + 0.5) * h_[1],
                           c_.area.min[2] + (static_cast<double>(k_) + 0.5) * h_[2]);
        if (c_.skip && c_.skip(x)) continue;
        const double q = c_.q ? c_.q(x) : 0.0;
        chunk.centres.push_back(x);
        chunk.values[0].push_back(c_.p(x));
        chunk.values[1].push_back(q);
        for (double v : {q, 0.0, 0.0}) chunk.values[2].push_back(v);
      }
    ++k_;
    return true;
  }

 private:
  const FieldCase& c_;
  int64_t k_, k1_;
  std::array<int64_t, 3> cells_{};
  std::array<double, 3> h_{};
};

class FieldSource : public build::CellSource {
 public:
  explicit FieldSource(const FieldCase& c) : c_(c) {
    const RegionGrid g = RegionGrid::make(c.area, c.region_size);
    slabs_ = g.dims[2] << c.max_lod;
    for (int d = 0; d < 3; ++d) cells_ *= g.dims[d] << c.max_lod;
  }
  const std::vector<build::QuantitySpec>& quantities() const override { return kQuantities; }
  int64_t cell_count() const override { return cells_; }
  size_t piece_count() const override { return 2; }
  std::unique_ptr<build::PieceReader> open_piece(size_t piece, uint64_t, unsigned) const override {
    const int64_t half = slabs_ / 2;
    return piece == 0 ? std::make_unique<SlabReader>(c_, 0, half) : std::make_unique<SlabReader>(c_, half, slabs_);
  }

 private:
  const FieldCase& c_;
  int64_t slabs_ = 0, cells_ = 1;
};

}  // namespace

void build_field(const FieldCase& c, const fs::path& out) {
  const FieldSource src(c);
  build::SourceInfo info{.path = std::string("/memory/field"), .times = {"0"}, .input_bytes = 1, .point_bounds = c.area};
  build::BuildOptions o;
  o.out = out;
  o.region_size = c.region_size;
  o.max_lod = c.max_lod;
  o.halo = c.halo;
  o.encoding = c.encoding;
  o.threads = 2;
  o.progress = false;
  o.memory_budget = 256ull << 20;
  o.bounds = c.area;
  const build::BuildResult r = build::run_build(src, nullptr, info, o);
  if (r.cancelled) throw std::runtime_error("build cancelled");
}

Dataset open_dataset(const fs::path& dir) {
  std::string error;
  auto m = read_manifest_file((dir / "manifest.json").string(), error);
  if (!m) throw std::runtime_error(error);
  auto pack = PackReader::open(dir, error);
  if (!pack) throw std::runtime_error(error);
  return Dataset{std::move(*m), std::move(*pack)};
}

ResolvedIso resolved(const Manifest& m, const std::string& quantity, double value, int lod,
                     std::optional<std::string> color_by) {
  IsoRequest req;
  req.quantity = quantity;
  req.value = value;
  req.lod = lod;
  req.color_by = std::move(color_by);
  IsoError e;
  auto r = resolve(m, req, e);
  if (!r) throw std::runtime_error("resolve: " + e.message);
  return *r;
}

Topology topology(const IsoMesh& mesh) {
  Topology t;
  const auto& p = mesh.positions;
  t.bounds = {INFINITY, INFINITY, INFINITY, -INFINITY, -INFINITY, -INFINITY};
  for (size_t v = 0; v < mesh.vertex_count(); ++v)
    for (size_t d = 0; d < 3; ++d) {
      t.bounds[d] = std::min(t.bounds[d], static_cast<double>(p[3 * v + d]));
      t.bounds[3 + d] = std::max(t.bounds[3 + d], static_cast<double>(p[3 * v + d]));
    }
  std::map<std::array<float, 3>, int> at;
  for (size_t v = 0; v < mesh.vertex_count(); ++v)
    if (++at[{p[3 * v], p[3 * v + 1], p[3 * v + 2]}] == 2) ++t.duplicate_positions;
  // Directed uses of each undirected edge: +1 for (lo, hi), +1000 for (hi, lo).
  std::map<std::pair<uint32_t, uint32_t>, int> edges;
  for (size_t f = 0; f < mesh.triangle_count(); ++f) {
    const uint32_t* tri = &mesh.indices[3 * f];
    if (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2]) ++t.repeated_vertex;
    double e1[3], e2[3];
    for (int d = 0; d < 3; ++d) {
      e1[d] = static_cast<double>(p[3 * tri[1] + d]) - p[3 * tri[0] + d];
      e2[d] = static_cast<double>(p[3 * tri[2] + d]) - p[3 * tri[0] + d];
    }
    const double cx = e1[1] * e2[2] - e1[2] * e2[1], cy = e1[2] * e2[0] - e1[0] * e2[2],
                 cz = e1[0] * e2[1] - e1[1] * e2[0];
    const double a = 0.5 * std::sqrt(cx * cx + cy * cy + cz * cz);
    if (a == 0) ++t.zero_area;
    t.area += a;
    for (int e = 0; e < 3; ++e) {
      const uint32_t u = tri[e], w = tri[(e + 1) % 3];
      edges[{std::min(u, w), std::max(u, w)}] += u < w ? 1 : 1000;
    }
  }
  for (const auto& [e, uses] : edges) {
    const int fwd = uses % 1000, back = uses / 1000;
    if (fwd + back == 1) {
      ++t.open_edges;
      t.open.push_back({p[3 * e.first], p[3 * e.first + 1], p[3 * e.first + 2], p[3 * e.second],
                        p[3 * e.second + 1], p[3 * e.second + 2]});
    } else if (fwd + back > 2) {
      ++t.overused_edges;
    } else if (fwd != 1) {
      ++t.misoriented_edges;
    }
  }
  t.euler = static_cast<int64_t>(mesh.vertex_count()) - static_cast<int64_t>(edges.size()) +
            static_cast<int64_t>(mesh.triangle_count());
  return t;
}

Dense dense_samples(const Dataset& d, const std::string& quantity, int lod) {
  const Manifest& m = d.manifest;
  const int q = m.quantity_index(quantity);
  if (q < 0) throw std::runtime_error("no quantity " + quantity);
  TileStore tiles(m, d.pack, q, lod, 0);
  const int64_t n = int64_t{1} << lod;
  Dense out;
  const glm::dvec3 origin = m.grid.bounds.centre();
  for (int dim = 0; dim < 3; ++dim) {
    out.samples[dim] = m.grid.dims[dim] * n;
    out.spacing[dim] = (m.grid.bounds.max[dim] - m.grid.bounds.min[dim]) / static_cast<double>(out.samples[dim]);
    out.first[dim] = m.grid.bounds.min[dim] + 0.5 * out.spacing[dim] - origin[dim];
  }
  const auto [nx, ny, nz] = out.samples;
  out.values.assign(static_cast<size_t>(nx * ny * nz), NAN);
  for (const Region& r : m.regions) {
    tiles.want(r.id);
    std::string error;
    if (!tiles.fill(r.id, error)) throw std::runtime_error(error);
    const float* v = tiles.voxels(r.id);
    for (int64_t k = 0; k < n; ++k)
      for (int64_t j = 0; j < n; ++j)
        for (int64_t i = 0; i < n; ++i) {
          const int64_t gi = r.index[0] * n + i, gj = r.index[1] * n + j, gk = r.index[2] * n + k;
          out.values[static_cast<size_t>((gk * ny + gj) * nx + gi)] = v[(k * n + j) * n + i];
        }
    tiles.drop_if([](int64_t) { return true; });
  }
  return out;
}

int run_program(const std::vector<std::string>& argv_in, std::string& err) {
  const cfdtiles::testing::Outcome r = cfdtiles::testing::run(argv_in);
  err = r.err;
  return r.status;
}

VtkSurface vtk_surface(const Dense& g, double value, const fs::path& scratch) {
  const fs::path raw = scratch / "samples.f32";
  {
    std::ofstream f(raw, std::ios::binary);
    f.write(reinterpret_cast<const char*>(g.values.data()), static_cast<std::streamsize>(g.values.size() * 4));
  }
  std::ostringstream cmd;
  cmd.precision(17);
  cmd << "/usr/bin/python3 " << CFDTILES_SOURCE_DIR << "/tests/isosurface/vtk_reference.py " << raw.string();
  for (int64_t s : g.samples) cmd << ' ' << s;
  for (double v : g.first) cmd << ' ' << v;
  for (double v : g.spacing) cmd << ' ' << v;
  cmd << ' ' << value;
  const cfdtiles::testing::Outcome r = cfdtiles::testing::run_shell(cmd.str());
  const std::string& text = r.out;
  if (r.status != 0 || text.empty())
    throw std::runtime_error("vtk_reference.py failed: " + cmd.str() + "\n" + text + r.err);
  const auto j = nlohmann::json::parse(text);
  VtkSurface s;
  s.triangles = j.at("triangles").get<int64_t>();
  s.area = j.at("area").get<double>();
  for (size_t i = 0; i < 6; ++i) s.bounds[i] = j.at("bounds").at(i).get<double>();
  // VTK's bounds are x0 x1 y0 y1 z0 z1.
  s.bounds = {s.bounds[0], s.bounds[2], s.bounds[4], s.bounds[1], s.bounds[3], s.bounds[5]};
  return s;
}

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TempDir::TempDir() {
  std::string tmpl = (fs::temp_directory_path() / "cfdtiles-iso-test-XXXXXX").string();
  path_ = ::mkdtemp(tmpl.data());
}

TempDir::~TempDir() {
  std::error_code ec;
  fs::remove_all(path_, ec);
}

}  // namespace cfdtiles::iso::testing

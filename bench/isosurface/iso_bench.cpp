// Benchmark of the iso-surface extraction (isosurface/).
//
//   iso_bench make DIR [--cells-lod L] [--threads N]
//       builds a dataset over the thesis' study area (4757.16 x 720.02 x 7048.26 m, regions of
//       200 m: 24 x 4 x 35 = 3,360) with one cell at every voxel centre of LoD L (default 5:
//       110 M cells) of a smooth analytic p, LoDs 0-5, halo 1, f32.
//   iso_bench run DIR --quantity Q --value V --lod D [--threads N] [--repeat R] [--color-by C]
//       extracts the surface R times (default 3) in this process, writes the GLB to memory and
//       prints per run: wall s, triangles, vertices, GLB MiB, peak decoded tiles MiB; then the
//       process' peak RSS (getrusage) once.
#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "cfdtiles/tiler/build_pipeline.hpp"
#include "cfdtiles/isosurface/extract.hpp"
#include "cfdtiles/isosurface/iso_glb.hpp"

namespace {
namespace fs = std::filesystem;
using namespace cfdtiles;

const Box kArea{{0, 0, 0}, {4757.16, 720.02, 7048.26}};
constexpr double kRegion = 200;

// Hills of pressure over the area: surfaces that cross many regions at every LoD.
double field(const glm::dvec3& x) {
  return 40 * std::sin(x.x / 310.0) * std::cos(x.z / 270.0) + 25 * std::sin(x.y / 95.0 + x.x / 800.0) -
         0.01 * x.z;
}

class Cells : public build::CellSource {
 public:
  Cells(int lod, size_t pieces) : pieces_(pieces) {
    const RegionGrid g = RegionGrid::make(kArea, kRegion);
    for (int d = 0; d < 3; ++d) {
      n_[d] = g.dims[d] << lod;
      h_[d] = (kArea.max[d] - kArea.min[d]) / static_cast<double>(n_[d]);
    }
  }
  const std::vector<build::QuantitySpec>& quantities() const override { return q_; }
  int64_t cell_count() const override { return n_[0] * n_[1] * n_[2]; }
  size_t piece_count() const override { return pieces_; }
  std::unique_ptr<build::PieceReader> open_piece(size_t piece, uint64_t, unsigned) const override {
    const int64_t k0 = n_[2] * static_cast<int64_t>(piece) / static_cast<int64_t>(pieces_);
    const int64_t k1 = n_[2] * static_cast<int64_t>(piece + 1) / static_cast<int64_t>(pieces_);
    return std::make_unique<Reader>(*this, k0, k1);
  }

 private:
  struct Reader : build::PieceReader {
    Reader(const Cells& c, int64_t k0, int64_t k1) : c(c), k(k0), k1(k1) {}
    bool next(build::CellChunk& chunk, size_t max_cells) override {
      chunk.centres.clear();
      chunk.values.assign(1, {});
      if (k >= k1) return false;
      // Whole rows of x, as many as fit.
      const size_t rows = std::max<size_t>(1, max_cells / static_cast<size_t>(c.n_[0]));
      for (size_t r = 0; r < rows && k < k1; ++r) {
        for (int64_t i = 0; i < c.n_[0]; ++i) {
          const glm::dvec3 x((static_cast<double>(i) + 0.5) * c.h_[0], (static_cast<double>(j) + 0.5) * c.h_[1],
                             (static_cast<double>(k) + 0.5) * c.h_[2]);
          chunk.centres.push_back(x);
          chunk.values[0].push_back(field(x));
        }
        if (++j == c.n_[1]) {
          j = 0;
          ++k;
        }
      }
      return true;
    }
    const Cells& c;
    int64_t j = 0, k, k1;
  };
  size_t pieces_;
  std::array<int64_t, 3> n_{};
  std::array<double, 3> h_{};
  std::vector<build::QuantitySpec> q_ = {{"p", 1, {0, 2, -2, 0, 0, 0, 0}, "m^2 s^-2"}};
};

const char* arg(int argc, char** argv, const char* name, const char* fallback) {
  for (int i = 0; i + 1 < argc; ++i)
    if (std::strcmp(argv[i], name) == 0) return argv[i + 1];
  return fallback;
}

int make(const fs::path& dir, int cells_lod, int threads) {
  const Cells cells(cells_lod, 8);
  build::SourceInfo info{.path = std::string("/generated/hills"), .times = {"0"}, .input_bytes = 1, .point_bounds = kArea};
  build::BuildOptions o;
  o.out = dir;
  o.region_size = kRegion;
  o.max_lod = 5;
  o.threads = threads;
  o.bounds = kArea;
  o.force = true;
  const auto t0 = std::chrono::steady_clock::now();
  const build::BuildResult r = build::run_build(cells, nullptr, info, o);
  std::printf("built %s: %lld cells, %lld regions, %.1f s\n", dir.c_str(), static_cast<long long>(r.cells_binned),
              static_cast<long long>(r.regions), std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  return r.cancelled ? 1 : 0;
}

int run(const fs::path& dir, int argc, char** argv) {
  std::string error;
  auto m = read_manifest_file((dir / "manifest.json").string(), error);
  auto pack = m ? PackReader::open(dir, error) : std::nullopt;
  if (!m || !pack) {
    std::fprintf(stderr, "iso_bench: %s\n", error.c_str());
    return 1;
  }
  iso::IsoRequest req;
  req.quantity = arg(argc, argv, "--quantity", "p");
  req.value = std::atof(arg(argc, argv, "--value", "0"));
  req.lod = std::atoi(arg(argc, argv, "--lod", "0"));
  if (const char* c = arg(argc, argv, "--color-by", nullptr)) req.color_by = c;
  iso::IsoError why;
  const auto r = iso::resolve(*m, req, why);
  if (!r) {
    std::fprintf(stderr, "iso_bench: %s\n", why.message.c_str());
    return 2;
  }
  iso::ExtractOptions o;
  o.threads = std::atoi(arg(argc, argv, "--threads", "1"));
  const int repeat = std::atoi(arg(argc, argv, "--repeat", "3"));
  std::printf("%s: %zu regions, %s = %g at LoD %d, %d thread(s), estimate %llu triangles\n", dir.c_str(),
              m->regions.size(), req.quantity.c_str(), req.value, req.lod, o.threads,
              static_cast<unsigned long long>(iso::estimate_triangles(*m, *r)));
  for (int i = 0; i < repeat; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const iso::ExtractResult x = iso::extract(*m, *pack, *r, o);
    if (x.status != iso::ExtractStatus::ok) {
      std::fprintf(stderr, "iso_bench: extraction failed: %s\n", x.error.c_str());
      return 1;
    }
    const std::string glb = iso::iso_glb(*m, *r, x);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("  run %d: %.3f s, %zu triangles, %zu vertices, GLB %.1f MiB, %lld regions meshed, %lld tiles decoded, "
                "peak decoded tiles %.1f MiB\n",
                i + 1, s, x.mesh.triangle_count(), x.mesh.vertex_count(), static_cast<double>(glb.size()) / (1 << 20),
                static_cast<long long>(x.regions_meshed), static_cast<long long>(x.tiles_decoded),
                static_cast<double>(x.peak_tile_bytes) / (1 << 20));
  }
  rusage ru{};
  ::getrusage(RUSAGE_SELF, &ru);
  std::printf("  peak RSS %.1f MiB\n", static_cast<double>(ru.ru_maxrss) / 1024);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr,
                 "usage: iso_bench make DIR [--cells-lod L] [--threads N]\n"
                 "       iso_bench run DIR --quantity Q --value V --lod D [--threads N] [--repeat R] [--color-by C]\n");
    return 2;
  }
  const std::string cmd = argv[1];
  if (cmd == "make") return make(argv[2], std::atoi(arg(argc, argv, "--cells-lod", "5")), std::atoi(arg(argc, argv, "--threads", "2")));
  if (cmd == "run") return run(argv[2], argc, argv);
  std::fprintf(stderr, "iso_bench: unknown command '%s'\n", cmd.c_str());
  return 2;
}

// The voxel means of a built Q against reference voxel means: OpenFOAM's own Q per cell
// (postProcess -func Q), binned by OpenFOAM's own cell centres (writeCellCentres) with the
// builder's voxel rule (cfdtiles::PointBinner, what region_of() and voxel_of() decide) and
// averaged with count weights (the cells of a voxel alike) and with volume weights (OpenFOAM's
// writeCellVolumes), then compared with every voxel of every LoD of the tiles the CLI built.
// Skipped without Debian's OpenFOAM.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "../shared/temp_dir.hpp"
#include "cfdtiles/accuracy/sampler.hpp"
#include "cfdtiles/accuracy/tile_cache.hpp"
#include "cfdtiles/grid.hpp"
#include "cfdtiles/manifest.hpp"
#include "cfdtiles/pack.hpp"
#include "openfoam_reference.hpp"

namespace cfdtiles::test {
namespace {
namespace fs = std::filesystem;

std::string slurp(const fs::path& f) {
  std::ifstream in(f);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

struct VoxelSum {
  double weighted = 0, weight = 0;
  int cells = 0;
  glm::dvec3 centre{0.0};  // one of its cells' centres: where the tile is sampled
};
using VoxelKey = std::tuple<int64_t, int64_t, int64_t, int64_t>;  // region, voxel x, y, z

// The reference means of one LoD: Q binned by the centres, weighted by `weights` (empty: count).
std::map<VoxelKey, VoxelSum> reference_means(const RegionGrid& grid, int lod, const std::vector<double>& q,
                                             const std::vector<double>& centres, const std::vector<double>& weights) {
  std::map<VoxelKey, VoxelSum> voxels;
  PointBinner binner(grid, lod);
  for (size_t i = 0; i < q.size(); ++i) {
    const glm::dvec3 c(centres[3 * i], centres[3 * i + 1], centres[3 * i + 2]);
    const PointBinner::Bin b = binner.bin(c);
    VoxelSum& v = voxels[{b.region, b.voxel[0], b.voxel[1], b.voxel[2]}];
    const double w = weights.empty() ? 1.0 : weights[i];
    v.weighted += w * q[i];
    v.weight += w;
    if (v.cells++ == 0) v.centre = c;
  }
  return voxels;
}

TEST(DeriveVoxelMeans, BuiltQEqualsTheMeansOfOpenFoamsQ) {
  if (!have_postprocess()) GTEST_SKIP() << "Debian's OpenFOAM (postProcess) is not installed";
  TempDir t("derive-voxels");
  const fs::path dir = t.path() / "case";
  // Graded, with buildings and split cells (polyhedra): voxels of unequal cells, where count and
  // volume weights differ.
  const std::string synth = std::string(CFDTILES_BIN_DIR) + "/cfdtiles-synth '" + dir.string() +
                            "' --cells 14,12,8 --buildings 2 --refine-box auto --grading 2,1.5,3 --format binary";
  ASSERT_EQ(shell(synth, t.path() / "synth.log"), 0) << slurp(t.path() / "synth.log");
  const auto ref = openfoam_fields(dir, t.path(), "1", {"Q", "writeCellCentres", "writeCellVolumes"}, {"Q", "C", "V"});
  const std::vector<double>&q = ref[0], &centres = ref[1], &volumes = ref[2];
  ASSERT_EQ(centres.size(), 3 * q.size());
  ASSERT_EQ(volumes.size(), q.size());
  const double scale = max_abs(q);
  ASSERT_GT(scale, 0.0);

  constexpr int kMaxLod = 3;
  for (const std::string weights : {"count", "volume"}) {
    SCOPED_TRACE(weights);
    const fs::path out = t.path() / ("ds-" + weights);
    const std::string build = std::string(CFDTILES_BIN_DIR) + "/cfdtiles-preprocess build '" + dir.string() + "' '" +
                              out.string() + "' --fields Q --region-size 60 --max-lod " + std::to_string(kMaxLod) +
                              " --encoding f32 --weights " + weights + " --quiet";
    ASSERT_EQ(shell(build, t.path() / "build.log"), 0) << slurp(t.path() / "build.log");
    std::string err;
    const auto m = read_manifest_file((out / "manifest.json").string(), err);
    ASSERT_TRUE(m) << err;
    auto pack = PackReader::open(out, err);
    ASSERT_TRUE(pack) << err;
    accuracy::TileCache tiles(*pack, *m, 64ull << 20);
    const int qi = m->quantity_index("Q");
    ASSERT_GE(qi, 0);

    int64_t compared = 0, averaged = 0;
    for (int lod = 0; lod <= kMaxLod; ++lod) {
      const auto means = reference_means(m->grid, lod, q, centres, weights == "volume" ? volumes : std::vector<double>{});
      const accuracy::TileGeometry g{lod, m->halo, 1};
      double worst = 0;
      for (const auto& [key, v] : means) {
        const int64_t region = std::get<0>(key);
        auto tile = tiles.get(TileKey{0, static_cast<uint32_t>(region), static_cast<uint16_t>(qi),
                                      static_cast<uint8_t>(lod)});
        ASSERT_TRUE(tile) << "region " << region << " LoD " << lod << " has no Q tile";
        const accuracy::SamplePoint sp = accuracy::locate_sample(m->grid, m->grid.region_box(region), region, g, v.centre);
        ASSERT_EQ(sp.nearest[0] - m->halo, std::get<1>(key));  // the sampler bins as the reference does
        ASSERT_EQ(sp.nearest[1] - m->halo, std::get<2>(key));
        ASSERT_EQ(sp.nearest[2] - m->halo, std::get<3>(key));
        double stored = 0;
        accuracy::sample_nearest(*tile, g, sp, std::span<double>(&stored, 1));
        const double mean = v.weighted / v.weight;
        // The tiles hold float32: half an ulp of the mean; the rest is the derivation's 1e-9 of
        // max|Q| and the order of the sums.
        const double tolerance = std::ldexp(std::abs(mean), -24) + 1e-9 * scale;
        EXPECT_NEAR(stored, mean, tolerance) << "LoD " << lod << " region " << region << " voxel " << std::get<1>(key)
                                             << "," << std::get<2>(key) << "," << std::get<3>(key) << ", "
                                             << v.cells << " cells";
        worst = std::max(worst, std::abs(stored - mean) / scale);
        ++compared;
        if (v.cells > 1) ++averaged;
      }
      std::cout << weights << " LoD " << lod << ": " << means.size() << " voxels, largest difference " << worst
                << " of max|Q|\n";
    }
    EXPECT_GT(averaged, 100) << "too few voxels hold several cells for the means to be tested";
    EXPECT_GT(compared, 1000);
  }
}

}  // namespace
}  // namespace cfdtiles::test

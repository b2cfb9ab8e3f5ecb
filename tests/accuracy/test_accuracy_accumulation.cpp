// Accumulation error of voxel means (one voxel averaging 10^7 values).
//
// 10^7 values go straight into the builder's own accumulator (cfdtiles::build::
// RegionAccumulator + build_pyramid, the code `build` runs per region), which takes about a
// second; a 10^7-cell case through cfdtiles-synth and the reader would take minutes here.
// The values are multiples of 2^-30, so their exact sum is an integer count of 2^-30 held in
// __int128, with no rounding at all. A second test runs the whole pipeline (synth -> build ->
// tile) on 2*10^5 cells to show `build` uses that accumulator for what it stores.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "analytic.hpp"
#include "cfdtiles/tiler/lod_builder.hpp"
#include "cfdtiles/codec.hpp"
#include "cfdtiles/manifest.hpp"
#include "cfdtiles/pack.hpp"
#include "run_tool.hpp"

using namespace cfdtiles;
using namespace cfdtiles::testing;

namespace {

constexpr int64_t kValues = 10'000'000;
constexpr double kUnit = 0x1p-30;  // every value is k * 2^-30, |k| < 2^51: exact in a double

// 1000 + k * 2^-30 with k uniform in [-2^50, 2^50]: values within +-1e6 of 1000, so partial
// sums swing far from the mean (~1e3) and a plain double sum is ~200 ulps off the mean.
struct ValueStream {
  std::mt19937_64 rng{20261213};
  std::uniform_int_distribution<int64_t> k{-(int64_t{1} << 50), int64_t{1} << 50};
  int64_t next_units() { return (int64_t{1000} << 30) + k(rng); }
};

long double exact_mean(__int128 units, int64_t count) {
  // units / count in long double (64-bit mantissa): relative error ~1e-19, exact enough.
  const __int128 q = units / count, r = units % count;
  return (static_cast<long double>(q) + static_cast<long double>(r) / count) * static_cast<long double>(kUnit);
}

// The stored float is the exact mean rounded once: within half a float ulp of it.
void expect_float_of(float stored, long double exact, const std::string& what) {
  const auto f = static_cast<float>(exact);
  const double half_ulp = 0.5 * (std::nextafter(std::fabs(f), INFINITY) - std::fabs(f));
  EXPECT_LE(std::fabs(static_cast<long double>(stored) - exact), half_ulp * (1 + 1e-9)) << what;
}

}  // namespace

TEST(Accumulation, OneVoxelAveragesTenMillionValues) {
  build::RegionAccumulator acc(0, 1);
  ValueStream values;
  __int128 units = 0;
  double naive = 0;
  for (int64_t i = 0; i < kValues; ++i) {
    const int64_t u = values.next_units();
    const double v = static_cast<double>(u) * kUnit;  // exact
    units += u;
    naive += v;
    acc.add({0, 0, 0}, &v);
  }
  ASSERT_EQ(acc.cells(), kValues);
  const long double exact = exact_mean(units, kValues);

  // The accumulator's double mean: within 4 double ulps of the exact mean (Neumaier bound
  // 2 eps |S| + n eps^2 sum|x|, the second term ~1e-18 here).
  const double mean = (acc.sum()[0] + acc.comp()[0]) / static_cast<double>(kValues);
  const double bound = 4 * std::numeric_limits<double>::epsilon() * std::fabs(static_cast<double>(exact));
  EXPECT_LE(std::fabs(static_cast<long double>(mean) - exact), bound) << "exact " << static_cast<double>(exact);
  // The bound is tight enough to fail for a plain double sum (the test can fail).
  EXPECT_GT(std::fabs(static_cast<long double>(naive / kValues) - exact), 10 * bound);

  const build::RegionPyramid pyr = build::build_pyramid(std::move(acc), build::ValueLayout({1}));
  ASSERT_EQ(pyr.levels.size(), 1u);
  EXPECT_EQ(pyr.levels[0].flags[0], 0);
  expect_float_of(pyr.levels[0].values[0][0], exact, "LoD 0 voxel");
}

TEST(Accumulation, PyramidMeansOfTenMillionValuesAreExactPerLevel) {
  // 10^7 values scattered over the 64 voxels of LoD 2 (two left empty: inferred); every LoD's
  // voxels must hold the exact mean of the values below them, LoD 0 all 10^7.
  constexpr int kLod = 2, n = 1 << kLod;
  build::RegionAccumulator acc(kLod, 1);
  ValueStream values;
  std::mt19937 pick(7);
  std::uniform_int_distribution<int> voxel(0, n * n * n - 3);  // voxels 62 and 63 stay empty
  std::vector<__int128> units(n * n * n, 0);
  std::vector<int64_t> count(n * n * n, 0);
  for (int64_t i = 0; i < kValues; ++i) {
    const int64_t u = values.next_units();
    const double v = static_cast<double>(u) * kUnit;
    const int w = voxel(pick);
    units[w] += u;
    ++count[w];
    acc.add({static_cast<uint16_t>(w % n), static_cast<uint16_t>(w / n % n), static_cast<uint16_t>(w / (n * n))}, &v);
  }
  const build::RegionPyramid pyr = build::build_pyramid(std::move(acc), build::ValueLayout({1}));
  for (int lod = kLod; lod >= 0; --lod) {
    const int m = 1 << lod, shift = kLod - lod;
    std::vector<__int128> u(m * m * m, 0);
    std::vector<int64_t> c(m * m * m, 0);
    for (int w = 0; w < n * n * n; ++w) {
      const int x = (w % n) >> shift, y = (w / n % n) >> shift, z = (w / (n * n)) >> shift;
      u[x + m * (y + m * z)] += units[w];
      c[x + m * (y + m * z)] += count[w];
    }
    const build::LodLevel& lv = pyr.levels[lod];
    for (int v = 0; v < m * m * m; ++v) {
      if (c[v] == 0) {
        EXPECT_EQ(lv.flags[v], build::kFlagInferred) << "LoD " << lod << " voxel " << v;
        continue;
      }
      expect_float_of(lv.values[0][v], exact_mean(u[v], c[v]),
                      "LoD " + std::to_string(lod) + " voxel " + std::to_string(v));
    }
  }
  EXPECT_EQ(pyr.cells, kValues);
}

TEST(Accumulation, BuiltTileHoldsTheExactMeanOfTwoHundredThousandCells) {
  constexpr int nx = 160, ny = 125, nz = 10;
  const synth::analytic::Domain domain{{0, 0, 0}, {200, 160, 100}};
  TempDir tmp("accumulate");
  synth_case(tmp / "case", "--cells 160,125,10 --size 200,160,100 --format binary");
  const ToolResult b = build_dataset(tmp / "case", tmp / "ds", "--region-size 1e6 --max-lod 0");
  ASSERT_EQ(b.exit_code, 0) << b.output;

  // Exact mean of p over the cell centres (compensated long double).
  long double sum = 0, comp = 0;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const double x = (i + 0.5) * 200.0 / nx, y = (j + 0.5) * 160.0 / ny, z = (k + 0.5) * 100.0 / nz;
        const long double v = synth::analytic::pressure(domain, x, y, z);
        const long double t = sum + v;
        comp += std::fabs(sum) >= std::fabs(v) ? (sum - t) + v : (v - t) + sum;
        sum = t;
      }
  const long double exact = (sum + comp) / (static_cast<long double>(nx) * ny * nz);

  std::string err;
  auto manifest = read_manifest_file((tmp / "ds" / "manifest.json").string(), err);
  ASSERT_TRUE(manifest) << err;
  ASSERT_EQ(manifest->regions.size(), 1u);
  auto pack = PackReader::open(tmp / "ds", err);
  ASSERT_TRUE(pack) << err;
  const int q = manifest->quantity_index("p");
  ASSERT_GE(q, 0);
  const IndexEntry* e =
      pack->find(TileKey{0, static_cast<uint32_t>(manifest->regions[0].id), static_cast<uint16_t>(q), 0});
  ASSERT_NE(e, nullptr);
  std::vector<uint8_t> frame;
  ASSERT_EQ(pack->read(*e, frame), std::errc());
  std::vector<float> values;
  ASSERT_EQ(decode_tile(frame, e->raw_size, static_cast<Encoding>(e->encoding), e->flags & kEntryShuffled, e->min,
                        e->max, values),
            std::errc());
  ASSERT_FALSE(values.empty());
  // Every voxel of the LoD-0 tile (halo included: clamped copies) holds the one mean. The
  // centres the reader computes differ from the exact box centres by float rounding only,
  // far below the float ulp of the mean (~6e-8 here is the ulp of 0.5).
  for (float v : values) expect_float_of(v, exact, "built LoD 0 voxel");
}

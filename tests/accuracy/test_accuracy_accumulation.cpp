// One voxel averaging 2*10^6 cell values: the builder's LoD-0 voxel of a one-region case must
// equal the exact mean (long double, compensated) rounded once to float32. A float
// accumulator would be off by ~1e-5 here, hundreds of float ulps; double accumulation keeps
// the error below one ulp. 10^7 cells would take minutes to generate and read on the test
// machine, so the count is 2*10^6 (the accumulation error of a double mean grows only as
// sqrt(n) * 1e-16, far below a float ulp either way).
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "analytic.hpp"
#include "cfdtiles/codec.hpp"
#include "cfdtiles/manifest.hpp"
#include "cfdtiles/pack.hpp"
#include "run_tool.hpp"

using namespace cfdtiles;
using namespace cfdtiles::testing;

TEST(Accumulation, OneVoxelAveragesTwoMillionCells) {
  constexpr int nx = 160, ny = 125, nz = 100;
  const synth::analytic::Domain domain{{0, 0, 0}, {200, 160, 100}};
  TempDir tmp("accumulate");
  synth_case(tmp / "case", "--cells 160,125,100 --size 200,160,100 --format binary");
  const ToolResult b = build_dataset(tmp / "case", tmp / "ds", "--region-size 1e6 --max-lod 0");
  ASSERT_EQ(b.exit_code, 0) << b.output;

  // Exact mean of p over the cell centres.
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
  const double exact = static_cast<double>((sum + comp) / (static_cast<long double>(nx) * ny * nz));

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
  // Every voxel of the LoD-0 tile (halo included: clamped copies) holds the one mean.
  const double ulp = std::nextafter(static_cast<float>(exact), INFINITY) - static_cast<float>(exact);
  for (float v : values) EXPECT_LE(std::fabs(v - exact), 0.5 * ulp + 1e-12) << "exact " << exact << " got " << v;
}

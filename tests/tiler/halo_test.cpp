// Halo tiles against a reference built from global voxel coordinates: every tile voxel is
// looked up in the region that owns that global voxel at the same LoD (faces, edges and
// corners alike); an empty or outside owner means clamping to the tile's own edge voxel.
// The parts go through the real PartStore file.
#include "cfdtiles/tiler/halo.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>

#include "cfdtiles/tiler/part_store.hpp"
#include "cfdtiles/grid.hpp"
#include "test_cells.hpp"

namespace cfdtiles::build {
namespace {
using testing::Cell;

class HaloTest : public ::testing::Test {
 protected:
  void SetUp() override {
    grid = RegionGrid::make(Box{{0, 0, 0}, {30, 30, 20}}, 10);  // 3 x 3 x 2
    auto cells = testing::random_cells(4000, {0, 0, 0}, {30, 30, 20}, 11);
    // Empty regions: a corner (0), an edge-middle (4 = centre of the bottom layer) and 14.
    const std::set<int64_t> empty{0, 4, 14};
    std::map<int64_t, RegionAccumulator> acc;
    for (const Cell& c : cells) {
      const int64_t r = grid.region_of(c.c);
      if (empty.count(r)) continue;
      auto it = acc.try_emplace(r, kMaxLodHere, 4).first;
      const auto v = voxel_of(grid, r, kMaxLodHere, c.c);
      it->second.add({uint16_t(v[0]), uint16_t(v[1]), uint16_t(v[2])}, c.v.data());
    }
    for (auto& [r, a] : acc) pyramids.emplace(r, build_pyramid(std::move(a), layout));
    ASSERT_EQ(pyramids.size(), 15u);
  }

  // Reference value of tile voxel (i, j, k) of region r at lod d, quantity q component k.
  std::pair<float, uint8_t> expected(int64_t r, int d, size_t q, int comp, int64_t i, int64_t j, int64_t k) const {
    const int64_t n = int64_t{1} << d;
    const auto idx = grid.index(r);
    const int64_t g[3] = {idx[0] * n + i - 1, idx[1] * n + j - 1, idx[2] * n + k - 1};
    std::array<int64_t, 3> owner{};
    bool inside = true;
    for (int a = 0; a < 3; ++a) {
      owner[static_cast<size_t>(a)] = g[a] < 0 ? -1 : g[a] / n;
      inside &= g[a] >= 0 && owner[static_cast<size_t>(a)] < grid.dims[static_cast<size_t>(a)];
    }
    const auto c = static_cast<size_t>(layout.components[q]);
    if (inside) {
      const int64_t o = grid.id(owner[0], owner[1], owner[2]);
      auto it = pyramids.find(o);
      if (it != pyramids.end()) {
        const LodLevel& lv = it->second.levels[static_cast<size_t>(d)];
        const auto v =
            static_cast<size_t>((g[0] - owner[0] * n) + n * ((g[1] - owner[1] * n) + n * (g[2] - owner[2] * n)));
        return {lv.values[q][v * c + static_cast<size_t>(comp)], lv.flags[v]};
      }
    }
    const LodLevel& lv = pyramids.at(r).levels[static_cast<size_t>(d)];
    auto cl = [&](int64_t x) { return std::clamp<int64_t>(x - 1, 0, n - 1); };
    const auto v = static_cast<size_t>(cl(i) + n * (cl(j) + n * cl(k)));
    const bool own = i >= 1 && i <= n && j >= 1 && j <= n && k >= 1 && k <= n;
    return {lv.values[q][v * c + static_cast<size_t>(comp)],
            static_cast<uint8_t>(lv.flags[v] | (own ? 0 : kFlagClamped))};
  }

  NeighbourParts neighbours(const PartStore& store, const std::map<int64_t, int64_t>& slot, int64_t r) const {
    NeighbourParts nb;
    const auto idx = grid.index(r);
    for (int t = 0; t < kDirections; ++t) {
      if (t == 13) continue;
      const auto d = direction_offset(t);
      const int64_t x = idx[0] + d[0], y = idx[1] + d[1], z = idx[2] + d[2];
      if (x < 0 || y < 0 || z < 0 || x >= grid.dims[0] || y >= grid.dims[1] || z >= grid.dims[2]) continue;
      auto it = slot.find(grid.id(x, y, z));
      if (it != slot.end()) store.get_facing(it->second, t, nb.part[static_cast<size_t>(t)]);
    }
    return nb;
  }

  static constexpr int kMaxLodHere = 3;
  RegionGrid grid;
  ValueLayout layout{{1, 3}};
  std::map<int64_t, RegionPyramid> pyramids;
};

TEST_F(HaloTest, EveryTileVoxelMatchesTheGlobalReference) {
  testing::TempDir tmp;
  PartStore store(tmp.path() / "parts.bin", kMaxLodHere, layout.slots);
  std::map<int64_t, int64_t> slot;
  // Slots in reverse order, to show that records are addressed, not appended.
  int64_t s = static_cast<int64_t>(pyramids.size());
  for (const auto& [r, pyr] : pyramids) {
    slot[r] = --s;
    store.put(slot[r], extract_parts(pyr, layout));
  }
  int64_t clamped_seen = 0, copied_seen = 0;
  for (const auto& [r, pyr] : pyramids) {
    const NeighbourParts nb = neighbours(store, slot, r);
    for (int d = 0; d <= kMaxLodHere; ++d) {
      const int64_t N = (int64_t{1} << d) + 2;
      std::vector<uint8_t> flags;
      assemble_flags(pyr, layout, nb, d, 1, flags);
      ASSERT_EQ(flags.size(), static_cast<size_t>(N * N * N));
      for (size_t q = 0; q < 2; ++q) {
        std::vector<float> vals;
        assemble_values(pyr, layout, nb, d, q, 1, vals);
        const auto c = static_cast<size_t>(layout.components[q]);
        ASSERT_EQ(vals.size(), static_cast<size_t>(N * N * N) * c);
        for (int64_t k = 0; k < N; ++k)
          for (int64_t j = 0; j < N; ++j)
            for (int64_t i = 0; i < N; ++i) {
              const auto v = static_cast<size_t>(i + N * (j + N * k));
              for (size_t comp = 0; comp < c; ++comp) {
                const auto [want, want_flag] = expected(r, d, q, static_cast<int>(comp), i, j, k);
                ASSERT_EQ(vals[v * c + comp], want)
                    << "region " << r << " lod " << d << " q " << q << " (" << i << "," << j << "," << k << ")";
                if (q == 0 && comp == 0) {
                  ASSERT_EQ(flags[v], want_flag) << "flags region " << r << " lod " << d;
                  (want_flag & kFlagClamped) ? ++clamped_seen : ++copied_seen;
                }
              }
            }
      }
    }
  }
  EXPECT_GT(clamped_seen, 0);
  EXPECT_GT(copied_seen, 0);
}

TEST_F(HaloTest, NoHaloIsTheRegionsOwnVoxels) {
  const NeighbourParts none;
  for (const auto& [r, pyr] : pyramids)
    for (int d = 0; d <= kMaxLodHere; ++d) {
      std::vector<float> vals;
      assemble_values(pyr, layout, none, d, 1, 0, vals);
      EXPECT_EQ(vals, pyr.levels[static_cast<size_t>(d)].values[1]);
      std::vector<uint8_t> flags;
      assemble_flags(pyr, layout, none, d, 0, flags);
      EXPECT_EQ(flags, pyr.levels[static_cast<size_t>(d)].flags);
    }
}

TEST(HaloLayout, PartSizes) {
  // Faces n^2, edges n, corners 1; each voxel 4 bytes per slot + 1 flag byte.
  EXPECT_EQ(part_bytes(2, direction_index(-1, 0, 0), 4), 16u * 17u);
  EXPECT_EQ(part_bytes(2, direction_index(1, 1, 0), 4), 4u * 17u);
  EXPECT_EQ(part_bytes(2, direction_index(1, 1, -1), 4), 17u);
  EXPECT_EQ(region_parts_bytes(0, 1), 26u * 5u);
  for (int t = 0; t < kDirections; ++t) {
    const auto d = direction_offset(t);
    EXPECT_EQ(direction_index(d[0], d[1], d[2]), t);
  }
}

}  // namespace
}  // namespace cfdtiles::build

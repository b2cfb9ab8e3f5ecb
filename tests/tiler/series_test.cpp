// Several times in one dataset, on cells held in memory: every time's tiles are byte for byte
// those of a build of that time alone, the manifest's figures are the union (bytes: the sum)
// of the single builds', appending times gives the dataset a build of all of them at once
// gives, a time whose cells leave a region empty is refused naming it, and the peak memory
// does not grow with the number of times.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "cfdtiles/tiler/append_base.hpp"
#include "cfdtiles/tiler/build_pipeline.hpp"
#include "cfdtiles/manifest.hpp"
#include "cfdtiles/pack.hpp"
#include "subprocess.hpp"
#include "test_cells.hpp"

namespace cfdtiles::build {
namespace {
using testing::Cell;
namespace fs = std::filesystem;

const Box kArea{{0, 0, 0}, {40, 30, 20}};

// Time t of the cells: the same centres, values moved by t (p) and turned (U).
std::vector<Cell> at_time(std::vector<Cell> cells, int t) {
  for (Cell& c : cells) {
    c.v[0] = c.v[0] * (1 + 0.25 * t) + std::cos(c.c.y + t);
    const double a = 0.3 * t;
    const double ux = c.v[1] * std::cos(a) - c.v[2] * std::sin(a), uy = c.v[1] * std::sin(a) + c.v[2] * std::cos(a);
    c.v[1] = ux;
    c.v[2] = uy;
    c.v[3] += t;
  }
  return cells;
}

// Region 0 (x, y, z < 10) is left without cells, so the grid has an empty region.
std::vector<Cell> area_cells(size_t n) {
  std::vector<Cell> out;
  for (auto& c : testing::random_cells(n, kArea.min, kArea.max, 7))
    if (!(c.c.x < 10 && c.c.y < 10 && c.c.z < 10)) out.push_back(std::move(c));
  return out;
}

// times[t][piece]: the cells split over `pieces`, the same split at every time.
std::vector<std::vector<std::vector<Cell>>> series(const std::vector<Cell>& cells, int times, size_t pieces) {
  std::vector<std::vector<std::vector<Cell>>> out(static_cast<size_t>(times));
  for (int t = 0; t < times; ++t) {
    const auto moved = at_time(cells, t);
    auto& split = out[static_cast<size_t>(t)];
    split.resize(pieces);
    for (size_t i = 0; i < moved.size(); ++i) split[i % pieces].push_back(moved[i]);
  }
  return out;
}

SourceInfo info(std::vector<std::string> times) {
  return SourceInfo{.path = std::string("/memory/series"), .times = std::move(times), .point_bounds = kArea};
}

BuildOptions options(const fs::path& out) {
  BuildOptions o;
  o.out = out;
  o.region_size = 10;
  o.max_lod = 3;
  o.threads = 2;
  o.progress = false;
  o.memory_budget = 64ull << 20;
  return o;
}

Manifest manifest_of(const fs::path& dir) {
  std::string error;
  auto m = read_manifest_file((dir / "manifest.json").string(), error);
  EXPECT_TRUE(m) << error;
  return m ? *m : Manifest{};
}

std::vector<uint8_t> frame(const PackReader& p, const IndexEntry& e) {
  std::vector<uint8_t> out;
  EXPECT_EQ(p.read(e, out), std::errc());
  return out;
}

const std::vector<std::string> kNames{"0", "0.25", "0.5", "1e+01"};

TEST(Series, EveryTimeIsItsOwnBuildAndTheManifestIsTheUnion) {
  testing::TempDir tmp;
  const auto cells = area_cells(4000);
  const auto times = series(cells, 4, 2);
  const testing::SeriesSource all(testing::p_and_u(), times);
  const BuildResult r = run_build(all, nullptr, info(kNames), options(tmp.path() / "all"));
  EXPECT_EQ(r.times_built, kNames);
  ASSERT_EQ(r.seconds_per_time.size(), 4u);
  const Manifest m = manifest_of(tmp.path() / "all");
  EXPECT_EQ(m.times, kNames);
  EXPECT_EQ(m.source_time, "0");
  std::string error;
  auto pack = PackReader::open(tmp.path() / "all", error);
  ASSERT_TRUE(pack) << error;
  const size_t per_time = m.regions.size() * m.quantities.size() * 4;
  ASSERT_EQ(pack->entries().size(), 4 * per_time);

  std::vector<Manifest> singles;
  for (uint32_t t = 0; t < 4; ++t) {
    SCOPED_TRACE("time " + kNames[t]);
    const fs::path dir = tmp.path() / ("t" + std::to_string(t));
    const testing::MemorySource one(testing::p_and_u(), times[t]);
    run_build(one, nullptr, info({kNames[t]}), options(dir));
    singles.push_back(manifest_of(dir));
    auto single = PackReader::open(dir, error);
    ASSERT_TRUE(single) << error;
    ASSERT_EQ(single->entries().size(), per_time);
    // Entries of time t are the (t+1)-th block of the index: the same tiles, byte for byte.
    for (size_t i = 0; i < per_time; ++i) {
      const IndexEntry& a = pack->entries()[t * per_time + i];
      const IndexEntry& b = single->entries()[i];
      ASSERT_EQ(a.time, t);
      ASSERT_EQ(a.region, b.region);
      ASSERT_EQ(a.quantity, b.quantity);
      ASSERT_EQ(a.lod, b.lod);
      ASSERT_EQ(a.hash, b.hash);
      ASSERT_EQ(a.raw_size, b.raw_size);
      ASSERT_EQ(a.min, b.min);
      ASSERT_EQ(a.max, b.max);
      ASSERT_EQ(frame(*pack, a), frame(*single, b));
    }
    for (size_t q = 0; q < 2; ++q) {
      EXPECT_EQ(m.quantities[q].time_ranges[t].min, singles[t].quantities[q].min);
      EXPECT_EQ(m.quantities[q].time_ranges[t].max, singles[t].quantities[q].max);
    }
  }
  // Regions' figures: bytes summed, min/max the widest of any time, cells from the first time.
  ASSERT_EQ(m.regions.size(), singles[0].regions.size());
  for (size_t i = 0; i < m.regions.size(); ++i) {
    const Region& reg = m.regions[i];
    EXPECT_EQ(reg.cells, singles[0].regions[i].cells);
    for (size_t q = 0; q < m.quantities.size(); ++q)
      for (size_t l = 0; l <= 3; ++l) {
        uint64_t bytes = 0;
        double lo = std::numeric_limits<double>::infinity(), hi = -lo;
        for (const Manifest& s : singles) {
          bytes += s.regions[i].tiles[q].bytes[l];
          if (q < 2) {
            lo = std::min(lo, s.regions[i].tiles[q].min[l][0]);
            hi = std::max(hi, s.regions[i].tiles[q].max[l][0]);
          }
        }
        EXPECT_EQ(reg.tiles[q].bytes[l], bytes);
        if (q < 2) {
          EXPECT_EQ(reg.tiles[q].min[l][0], lo);
          EXPECT_EQ(reg.tiles[q].max[l][0], hi);
        }
      }
  }
  EXPECT_EQ(m.empty_regions, std::vector<int64_t>{0});
}

TEST(Series, AppendingTimesGivesTheDatasetOfOneBuildAndKeepsTheOldBytes) {
  testing::TempDir tmp;
  const auto times = series(area_cells(3000), 4, 3);
  const testing::SeriesSource all(testing::p_and_u(), times);
  run_build(all, nullptr, info(kNames), options(tmp.path() / "all"));

  const fs::path out = tmp.path() / "grown";
  const testing::SeriesSource first(testing::p_and_u(), {times[0], times[1]});
  run_build(first, nullptr, info({kNames[0], kNames[1]}), options(out));
  const std::string old_pack = testing::read_file(out / "tiles.pack");
  const testing::SeriesSource later(testing::p_and_u(), {times[2], times[3]});
  BuildOptions o = options(out);
  o.append = read_dataset_manifest(out);
  const BuildResult r = run_build(later, nullptr, info({kNames[2], kNames[3]}), o);
  EXPECT_EQ(r.times_kept, 2u);
  EXPECT_EQ(r.times_built, (std::vector<std::string>{kNames[2], kNames[3]}));
  EXPECT_EQ(testing::count_prefixed(tmp.path(), "grown.tmp"), 0);

  // The old frames are where they were (byte for byte after the header), and the whole pack
  // and index are those of one build of the four times.
  const std::string grown = testing::read_file(out / "tiles.pack");
  EXPECT_EQ(grown.compare(64, old_pack.size() - 64, old_pack, 64, old_pack.size() - 64), 0);
  EXPECT_EQ(grown, testing::read_file(tmp.path() / "all" / "tiles.pack"));
  EXPECT_EQ(testing::read_file(out / "tiles.idx"), testing::read_file(tmp.path() / "all" / "tiles.idx"));
  auto strip = [](Manifest m) {
    m.build = nlohmann::json::object();
    m.input_bytes = 0;
    return to_json(m);
  };
  EXPECT_EQ(strip(manifest_of(out)), strip(manifest_of(tmp.path() / "all")));

  // Another quantity set, or other settings, are refused before anything is written.
  BuildOptions lod = options(out);
  lod.append = read_dataset_manifest(out);
  lod.max_lod = 2;
  EXPECT_THROW(run_build(later, nullptr, info({"20", "30"}), lod), std::invalid_argument);
  EXPECT_EQ(grown, testing::read_file(out / "tiles.pack"));
}

TEST(Series, ATimeThatEmptiesARegionOrHasNanIsRefusedNamingIt) {
  testing::TempDir tmp;
  auto times = series(area_cells(3000), 3, 1);
  // At time 0.5 every cell of region 5 (x 10-20, y 10-20, z 0-10) is NaN.
  RegionGrid grid = RegionGrid::make(kArea, 10);
  for (Cell& c : times[2][0])
    if (grid.region_of(c.c) == 5) c.v[0] = std::numeric_limits<double>::quiet_NaN();
  const testing::SeriesSource src(testing::p_and_u(), times);
  const fs::path out = tmp.path() / "ds";
  try {
    run_build(src, nullptr, info({"0", "0.25", "0.5"}), options(out));
    ADD_FAILURE() << "NaN accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("time 0.5: NaN or Inf values (field p:"), std::string::npos) << e.what();
  }
  BuildOptions o = options(out);
  o.skip_invalid = true;
  try {
    run_build(src, nullptr, info({"0", "0.25", "0.5"}), o);
    ADD_FAILURE() << "a region emptied at one time was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("time 0.5 has cells in other regions than time 0; no valid cell at 0.5 in "
                                         "region(s) 5"),
              std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(testing::count_prefixed(tmp.path(), "ds.tmp"), 0);
  // Times the source does not name are a caller's mistake.
  EXPECT_THROW(run_build(src, nullptr, info({"0", "1"}), options(out)), std::invalid_argument);
}

#if defined(__SANITIZE_ADDRESS__)
#define CFDTILES_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define CFDTILES_ASAN 1
#endif
#endif

// Peak RSS (bytes) of a child building `times` times of 600 k generated cells in 64 MiB.
long peak_rss_of(const fs::path& out, size_t times) {
  const cfdtiles::testing::Outcome r = cfdtiles::testing::run_in_child([&] {
    testing::GeneratedCells gen(600000, times);
    BuildOptions o = options(out);
    o.region_size = 25;  // 4 x 4 x 2 regions
    o.max_lod = 5;
    std::vector<std::string> names;
    for (size_t t = 0; t < times; ++t) names.push_back(std::to_string(t));
    SourceInfo si = info(names);
    si.point_bounds = Box{{0, 0, 0}, {100, 100, 50}};
    const BuildResult built = run_build(gen, nullptr, si, o);
    return built.times_built.size() == times ? 0 : 1;
  });
  EXPECT_EQ(r.status, 0);
  return r.peak_rss;
}

TEST(Series, PeakMemoryDoesNotGrowWithTheNumberOfTimes) {
#ifdef CFDTILES_ASAN
  GTEST_SKIP() << "peak RSS is not meaningful under AddressSanitizer (the Release suite checks it)";
#endif
  testing::TempDir tmp;
  const long few = peak_rss_of(tmp.path() / "few", 3);
  const long many = peak_rss_of(tmp.path() / "many", 24);
  RecordProperty("peak_rss_mib_3_times", std::to_string(few >> 20));
  RecordProperty("peak_rss_mib_24_times", std::to_string(many >> 20));
  EXPECT_LE(many, 64L << 20) << "peak RSS " << (many >> 20) << " MiB";
  // From the second time on the allocator holds the heap the earlier times freed, a steady
  // amount, which moves by up to about 9 MiB from run to run with the threads' timing: 24 times
  // are no higher than 3 but for that (a leak of 1 MiB per time, +21 MiB, fails).
  EXPECT_LE(many, few + std::max(few / 5, 10L << 20))
      << "3 times: " << (few >> 20) << " MiB, 24 times: " << (many >> 20) << " MiB";
  EXPECT_EQ(manifest_of(tmp.path() / "many").times.size(), 24u);
}

}  // namespace
}  // namespace cfdtiles::build

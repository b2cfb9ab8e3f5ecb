// PointStore (preprocess/foam/src/point_store.hpp): points past a quarter of the budget stay in
// a mapped temp file, and the map's resident pages are bounded by the touch() accounting
// whatever the access pattern. Measured from /proc/self/smaps, the kernel's own figure: a fault
// may map a whole large folio (up to 2 MiB) of the page cache, and with the accounting in
// 64 KiB blocks the map of 1.5 M points reached several times its cap on Linux 6.18.
#include "point_store.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "test_files.hpp"

namespace cfdtiles::foam {
namespace {

using testing::TempDir;

// A binary points file (OpenFOAM vectorField, LSB, scalar=64) of n points, p_i = (i, 2i, 3i).
void write_points(const std::filesystem::path& path, size_t n) {
  std::ofstream f(path, std::ios::binary);
  f << "FoamFile\n{\n    version 2.0;\n    format binary;\n    class vectorField;\n"
       "    arch \"LSB;label=32;scalar=64\";\n    object points;\n}\n\n"
    << n << "\n(";
  std::vector<double> xyz(3 * 65536);
  for (size_t done = 0; done < n;) {
    const size_t m = std::min<size_t>(65536, n - done);
    for (size_t k = 0; k < m; ++k)
      for (int c = 0; c < 3; ++c) xyz[3 * k + c] = static_cast<double>((done + k) * (c + 1));
    f.write(reinterpret_cast<const char*>(xyz.data()), static_cast<std::streamsize>(m * 24));
    done += m;
  }
  f << ")\n";
}

// Resident bytes of the mapping that holds `p` (Rss in /proc/self/smaps), -1 if not found.
int64_t mapping_rss(const void* p) {
  std::ifstream smaps("/proc/self/smaps");
  const auto addr = reinterpret_cast<uintptr_t>(p);
  std::string line;
  bool inside = false;
  while (std::getline(smaps, line)) {
    uintptr_t lo = 0, hi = 0;
    char dash = 0;
    std::istringstream head(line);
    if (head >> std::hex >> lo >> dash >> hi && dash == '-') {
      inside = addr >= lo && addr < hi;
      continue;
    }
    if (inside && line.rfind("Rss:", 0) == 0) return std::stoll(line.substr(4)) * 1024;
  }
  return -1;
}

TEST(PointStore, MappedPointsStayWithinTheirResidentBoundForAnyAccessPattern) {
  if (!std::ifstream("/proc/self/smaps")) GTEST_SKIP() << "no /proc/self/smaps to measure the map with";
  TempDir dir;
  constexpr size_t n = 1500000;  // 36 MB: mapped under a 64 MiB budget (more than budget/4)
  write_points(dir / "points", n);
  constexpr uint64_t budget = 64ull << 20;
  PointStore store(dir / "points", budget, dir.path());
  ASSERT_TRUE(store.mapped());
  ASSERT_EQ(store.size(), n);
  const auto bound = static_cast<int64_t>(store.resident_bytes());
  ASSERT_GT(bound, 0);
  ASSERT_LT(bound, static_cast<int64_t>(n * 24));  // the bound is below the file: dropping must happen
  std::mt19937_64 rng(5);
  std::uniform_int_distribution<int64_t> any(0, static_cast<int64_t>(n) - 1);
  int64_t worst = 0;
  double sum = 0;
  // A sweep (internal faces of a banded mesh), then points all over the file (boundary faces).
  // Each label is touched before it is read, as the contract asks (the wall-face stream does
  // exactly this; the centre streams touch a chunk's labels at once and go face by face when
  // a chunk alone passes the cap).
  for (int pattern = 0; pattern < 2; ++pattern) {
    const size_t chunks = pattern == 0 ? n / 4096 : 48;
    for (size_t chunk = 0; chunk < chunks; ++chunk) {
      for (size_t k = 0; k < 4096; ++k) {
        const int64_t l = pattern == 0 ? static_cast<int64_t>(chunk * 4096 + k) : any(rng);
        store.touch(&l, 1);
        sum += store.data()[l].y;
      }
      if (pattern == 0 && chunk % 8 != 7) continue;
      const int64_t rss = mapping_rss(store.data());
      ASSERT_GE(rss, 0) << "the points map is not in /proc/self/smaps";
      worst = std::max(worst, rss);
    }
  }
  EXPECT_GT(sum, 0);
  EXPECT_GT(store.releases(), 0u);
  EXPECT_LE(worst, bound) << "the map held " << worst / (1 << 20) << " MiB, its bound is " << bound / (1 << 20)
                          << " MiB";
  RecordProperty("worst_map_rss_mib", std::to_string(worst >> 20));
}

TEST(PointStore, PointsThatFitAreInMemoryAndExact) {
  TempDir dir;
  write_points(dir / "points", 1000);
  PointStore store(dir / "points", 64ull << 20, dir.path());
  EXPECT_FALSE(store.mapped());
  ASSERT_EQ(store.size(), 1000u);
  EXPECT_EQ(store.data()[999].z, 2997.0);
}

}  // namespace
}  // namespace cfdtiles::foam

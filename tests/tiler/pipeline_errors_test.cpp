// Bad parameters and bad data: a clear error and no dataset, no temporary directory left.
// Also cancellation, --force replacement, a full disk (RLIMIT_FSIZE in a child) and the
// memory budget (peak RSS of a child building from generated cells, measured by wait4).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <csignal>
#include <functional>
#include <limits>

#include "cfdtiles/tiler/build_pipeline.hpp"
#include "cfdtiles/tiler/cancel.hpp"
#include "cfdtiles/manifest.hpp"
#include "subprocess.hpp"
#include "test_cells.hpp"

namespace cfdtiles::build {
namespace {
using testing::Cell;
namespace fs = std::filesystem;

const Box kBox{{0, 0, 0}, {20, 20, 10}};

SourceInfo info() {
  // Designated initialisers: gcc 12 warns falsely (-Wrestrict) on assigning short literals.
  return SourceInfo{.path = std::string("/memory"), .times = {"1"}, .point_bounds = kBox};
}

BuildOptions opts(const fs::path& out) {
  BuildOptions o;
  o.out = out;
  o.region_size = 10;
  o.max_lod = 2;
  o.threads = 2;
  o.progress = false;
  o.memory_budget = 64ull << 20;
  return o;
}

// Runs a build that must fail with E whose message contains `needle`; checks that nothing
// was left behind in the parent directory.
template <class E>
void expect_failure(const CellSource& src, const BuildOptions& o, const std::string& needle) {
  try {
    run_build(src, nullptr, info(), o);
    ADD_FAILURE() << "no error; expected one containing '" << needle << "'";
  } catch (const E& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
  if (fs::is_directory(o.out.parent_path())) {
    EXPECT_EQ(testing::count_prefixed(o.out.parent_path(), o.out.filename().string() + ".tmp"), 0);
  }
}

class Errors : public ::testing::Test {
 protected:
  testing::TempDir tmp;
  testing::MemorySource src{testing::p_and_u(), {testing::random_cells(500, kBox.min, kBox.max, 1)}};
  fs::path out = tmp.path() / "ds";
};

TEST_F(Errors, BadRegionSizeAndLod) {
  auto o = opts(out);
  o.region_size = 0;
  expect_failure<std::invalid_argument>(src, o, "region size");
  o.region_size = -3;
  expect_failure<std::invalid_argument>(src, o, "region size");
  o.region_size = std::numeric_limits<double>::quiet_NaN();
  expect_failure<std::invalid_argument>(src, o, "region size");
  o.region_size = 1e-5;  // 2e6 x 2e6 x 1e6 regions
  expect_failure<std::invalid_argument>(src, o, "cap");
  o = opts(out);
  o.max_lod = 10;
  expect_failure<std::invalid_argument>(src, o, "cap");
  o.max_lod = 8;  // 256^3 voxels x 4 components does not fit 64 MiB
  expect_failure<std::invalid_argument>(src, o, "--memory-budget");
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(Errors, NanIsAnErrorUnlessSkipped) {
  auto cells = testing::random_cells(500, kBox.min, kBox.max, 2);
  cells[10].v[0] = std::numeric_limits<double>::quiet_NaN();
  cells[20].v[0] = std::numeric_limits<double>::infinity();
  cells[30].v[2] = -std::numeric_limits<double>::infinity();
  const testing::MemorySource bad(testing::p_and_u(), {cells});
  expect_failure<std::runtime_error>(bad, opts(out), "field p: 2 cells, field U: 1 cells");
  EXPECT_FALSE(fs::exists(out));
  auto o = opts(out);
  o.skip_invalid = true;
  const BuildResult r = run_build(bad, nullptr, info(), o);
  EXPECT_EQ(r.cells_skipped, 3);
  EXPECT_EQ(r.cells_binned, 497);
  std::string error;
  auto m = read_manifest_file((out / "manifest.json").string(), error);
  ASSERT_TRUE(m) << error;
  EXPECT_EQ(m->quantities[0].invalid_cells, 2);
  EXPECT_EQ(m->quantities[1].invalid_cells, 1);
  EXPECT_TRUE(std::isfinite(m->quantities[0].max[0]));
}

TEST_F(Errors, ExistingOutNeedsForceAndOnlyDatasetsAreReplaced) {
  run_build(src, nullptr, info(), opts(out));
  const std::string first = testing::read_file(out / "manifest.json");
  expect_failure<std::runtime_error>(src, opts(out), "--force");
  EXPECT_EQ(testing::read_file(out / "manifest.json"), first);
  auto o = opts(out);
  o.force = true;
  o.max_lod = 1;
  run_build(src, nullptr, info(), o);
  EXPECT_NE(testing::read_file(out / "manifest.json"), first);
  EXPECT_EQ(testing::count_prefixed(tmp.path(), "ds.old"), 0);
  // A directory that is not a dataset is never removed, even with --force.
  const fs::path other = tmp.path() / "photos";
  fs::create_directory(other);
  std::ofstream(other / "holiday.jpg") << "x";
  o.out = other;
  expect_failure<std::runtime_error>(src, o, "not a cfdtiles dataset");
  EXPECT_TRUE(fs::exists(other / "holiday.jpg"));
}

// While one build is to replace OUT (it holds a flock on it), another is refused: two
// --append runs would otherwise each publish the old times plus only their own.
TEST_F(Errors, ASecondBuildReplacingTheSameOutIsRefused) {
  run_build(src, nullptr, info(), opts(out));
  const std::string first = testing::read_file(out / "manifest.json");
  const int fd = ::open(out.c_str(), O_RDONLY | O_DIRECTORY);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
  auto o = opts(out);
  o.force = true;
  expect_failure<std::runtime_error>(src, o, "is being replaced by another build");
  EXPECT_EQ(testing::read_file(out / "manifest.json"), first);
  ::close(fd);
  run_build(src, nullptr, info(), o);  // free again
  EXPECT_TRUE(fs::exists(out / "manifest.json"));
}

TEST_F(Errors, UnwritableOut) {
  std::ofstream(tmp.path() / "file") << "x";
  auto o = opts(tmp.path() / "file" / "ds");  // parent is a regular file
  expect_failure<std::runtime_error>(src, o, "cannot create the output directory");
  EXPECT_EQ(testing::count_prefixed(tmp.path(), "file"), 1);  // nothing next to it either
}

TEST_F(Errors, CancelLeavesNothing) {
  request_cancel();
  const BuildResult r = run_build(src, nullptr, info(), opts(out));
  reset_cancel();
  EXPECT_TRUE(r.cancelled);
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(testing::count_prefixed(tmp.path(), "ds.tmp"), 0);
}

SourceInfo generated_info() {
  SourceInfo s = info();
  s.point_bounds = Box{{0, 0, 0}, {100, 100, 50}};
  return s;
}

// Runs `body` in a forked child: its exit status and peak RSS (bytes).
std::pair<int, long> in_child(const std::function<int()>& body) {
  const cfdtiles::testing::Outcome r = cfdtiles::testing::run_in_child(body);
  return {r.status, r.peak_rss};
}

TEST_F(Errors, FullDiskIsAClearErrorAndLeavesNothing) {
  const auto [status, rss] = in_child([&] {
    ::signal(SIGXFSZ, SIG_IGN);  // a write past the limit fails with EFBIG instead of a signal
    struct rlimit lim {
      256 << 10, 256 << 10
    };
    ::setrlimit(RLIMIT_FSIZE, &lim);
    testing::GeneratedCells gen(200000);  // 8.4 MB of buckets
    try {
      run_build(gen, nullptr, generated_info(), opts(out));
      return 1;
    } catch (const std::system_error& e) {
      const bool named = std::string(e.what()).find(out.string() + ".tmp-") != std::string::npos;
      return e.code().value() == EFBIG && named ? 0 : 2;
    } catch (...) {
      return 3;
    }
  });
  (void)rss;
  EXPECT_EQ(status, 0);
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(testing::count_prefixed(tmp.path(), "ds.tmp"), 0);
}

// AddressSanitizer's shadow memory and quarantine inflate RSS several times over, so a peak-RSS
// bound says nothing about the build's own buffers in a sanitizer build.
#if defined(__SANITIZE_ADDRESS__)
#define CFDTILES_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define CFDTILES_ASAN 1
#endif
#endif

TEST_F(Errors, PeakMemoryStaysInsideTheBudgetWhenBucketsAreLarger) {
#ifdef CFDTILES_ASAN
  GTEST_SKIP() << "peak RSS is not meaningful under AddressSanitizer (the Release suite checks it)";
#endif
  // 1.8 M cells x 42-byte records = 76 MB of buckets through a 64 MiB budget.
  const auto [status, rss] = in_child([&] {
    testing::GeneratedCells gen(1800000);
    auto o = opts(out);
    o.region_size = 25;  // 4 x 4 x 2 regions
    o.max_lod = 5;
    const BuildResult r = run_build(gen, nullptr, generated_info(), o);
    return r.bucket_bytes > (64ull << 20) ? 0 : 1;
  });
  EXPECT_EQ(status, 0);
  EXPECT_LE(rss, 64L << 20) << "peak RSS " << rss / (1 << 20) << " MiB";
  RecordProperty("peak_rss_mib", std::to_string(rss >> 20));
  EXPECT_TRUE(fs::exists(out / "manifest.json"));
}

}  // namespace
}  // namespace cfdtiles::build

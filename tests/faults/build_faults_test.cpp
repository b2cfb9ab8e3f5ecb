// kill -9 of `cfdtiles-preprocess build` at several points of a build leaves nothing that
// cfdtiles-serve would load (OUT absent, or a previous dataset intact) and a rerun succeeds;
// a full disk gives a clear error, a non-zero exit and no dataset.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/mount.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <iostream>
#include <thread>

#include "cfdtiles/server/catalog.hpp"
#include "process.hpp"
#include "temp_dir.hpp"

namespace {

using namespace cfdtiles;
using namespace cfdtiles::faults;
namespace fs = std::filesystem;

// What `cfdtiles-serve --data DIR` does with the directory: load and cross-check it.
bool serve_would_load(const fs::path& dir, std::string& error) {
  return server::Catalog::load_dataset({"ds", dir}, error) != nullptr;
}

class BuildFaults : public ::testing::Test {
 protected:
  void SetUp() override {
    // ~60k cells with buildings and a refinement box: long enough (~1 s) to be killed
    // while reading, binning, building LoDs or writing.
    ASSERT_EQ(run({bin("cfdtiles-synth").string(), (dir_.path() / "case").string(), "--cells", "48,40,24",
                   "--buildings", "4", "--refine-box", "auto", "-q"},
                  dir_.path() / "synth"),
              0)
        << read_text(dir_.path() / "synth.err");
  }
  fs::path case_dir() const { return dir_.path() / "case"; }
  test::TempDir dir_{"faults-build"};
};

// Microseconds a complete build takes here (the kill points are fractions of it).
int64_t timed_build(const fs::path& case_dir, const fs::path& out, const fs::path& log) {
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(run(build_argv(case_dir, out), log), 0) << read_text(log.string() + ".err");
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - t0).count();
}

TEST_F(BuildFaults, KillNineAtAnyPointLeavesNothingLoadable) {
  const fs::path ref = dir_.path() / "ref";
  const int64_t full_us = timed_build(case_dir(), ref, dir_.path() / "ref");
  std::string error;
  ASSERT_TRUE(serve_would_load(ref, error)) << error;

  int killed_mid_build = 0;
  for (double frac : {0.1, 0.35, 0.6, 0.9}) {
    SCOPED_TRACE("kill at " + std::to_string(frac));
    const fs::path out = dir_.path() / ("out" + std::to_string(static_cast<int>(frac * 100)));
    Child c(build_argv(case_dir(), out), out.string() + "-log");
    std::this_thread::sleep_for(std::chrono::microseconds(static_cast<int64_t>(full_us * frac)));
    const bool was_running = c.running();
    c.kill(SIGKILL);
    const int st = c.wait(10000);
    if (was_running && st == 128 + SIGKILL) {
      ++killed_mid_build;
      EXPECT_FALSE(fs::exists(out / "manifest.json") && !serve_would_load(out, error))
          << "a killed build left a dataset the server refuses: " << error;
      if (fs::exists(out)) {
        // Only a complete dataset may exist under the final name (the rename is the commit).
        EXPECT_TRUE(serve_would_load(out, error)) << error;
      }
    }
    // The rerun succeeds (with --force in case the kill came after the rename) and its tiles
    // equal the reference build's byte for byte.
    ASSERT_EQ(run(build_argv(case_dir(), out, {"--force"}), out.string() + "-rerun"), 0)
        << read_text(out.string() + "-rerun.err");
    EXPECT_TRUE(serve_would_load(out, error)) << error;
    // A kill -9 cannot clean up its OUT.tmp-<pid> scratch itself; the rerun removes it (its
    // process is gone), so no gigabytes of scratch are left behind.
    for (const auto& e : fs::directory_iterator(dir_.path()))
      EXPECT_NE(e.path().filename().string().rfind(out.filename().string() + ".tmp", 0), 0u)
          << "left by the killed build and not reclaimed by the rerun: " << e.path().filename();
    EXPECT_EQ(read_text(out / "tiles.pack"), read_text(ref / "tiles.pack"));
  }
  EXPECT_GE(killed_mid_build, 2) << "builds finished before the kills; the case is too small for this machine";
}

TEST_F(BuildFaults, KillNineOfForcedRebuildKeepsOldDatasetIntact) {
  const fs::path out = dir_.path() / "out";
  const int64_t full_us = timed_build(case_dir(), out, dir_.path() / "first");
  const std::string pack = read_text(out / "tiles.pack");
  const std::string idx = read_text(out / "tiles.idx");
  const std::string manifest = read_text(out / "manifest.json");
  int killed_mid_build = 0;
  for (double frac : {0.1, 0.5, 0.9}) {
    SCOPED_TRACE("kill at " + std::to_string(frac));
    // A different encoding: a half-replaced dataset would show as a mix.
    Child c(build_argv(case_dir(), out, {"--force", "--encoding", "q8"}), dir_.path() / "force");
    std::this_thread::sleep_for(std::chrono::microseconds(static_cast<int64_t>(full_us * frac)));
    const bool was_running = c.running();
    c.kill(SIGKILL);
    if (was_running && c.wait(10000) == 128 + SIGKILL) ++killed_mid_build;
    std::string error;
    ASSERT_TRUE(serve_would_load(out, error)) << "old dataset damaged by a killed --force build: " << error;
    if (read_text(out / "manifest.json") != manifest) {
      // The replacement had already been committed (or the build finished before the kill,
      // which a slow sanitizer build can make happen): then it must be complete on its own.
      EXPECT_NE(read_text(out / "manifest.json").find("\"q8\""), std::string::npos);
    } else {
      EXPECT_EQ(read_text(out / "tiles.pack"), pack);
      EXPECT_EQ(read_text(out / "tiles.idx"), idx);
    }
    // Leave the original in place for the next round.
    if (read_text(out / "manifest.json") != manifest) {
      ASSERT_EQ(run(build_argv(case_dir(), out, {"--force"}), dir_.path() / "restore"), 0);
    }
  }
  EXPECT_GE(killed_mid_build, 2) << "the rebuilds finished before the kills";
}

// A --force swap killed between its two renames (file systems without RENAME_EXCHANGE) leaves
// only OUT.old-<pid>: the next build of OUT puts the old dataset back before anything else.
TEST_F(BuildFaults, OldDatasetOfAHalfDoneSwapIsRestored) {
  const fs::path out = dir_.path() / "out";
  ASSERT_EQ(run(build_argv(case_dir(), out), dir_.path() / "first"), 0);
  const std::string manifest = read_text(out / "manifest.json");
  const fs::path old = dir_.path() / "out.old-99999999";  // above any pid_max: no such process
  fs::rename(out, old);
  EXPECT_NE(run(build_argv(case_dir(), out), dir_.path() / "second"), 0);  // OUT is back: needs --force
  EXPECT_EQ(read_text(out / "manifest.json"), manifest);
  EXPECT_FALSE(fs::exists(old));
  std::string error;
  EXPECT_TRUE(serve_would_load(out, error)) << error;
}

// A 2 MiB tmpfs as the output: the build runs out of space while writing.
TEST_F(BuildFaults, FullDiskGivesClearErrorAndNoDataset) {
  const fs::path mnt = dir_.path() / "small";
  fs::create_directories(mnt);
  if (::mount("tmpfs", mnt.c_str(), "tmpfs", 0, "size=2m") != 0)
    GTEST_SKIP() << "cannot mount a tmpfs here (" << std::strerror(errno) << "); needs root / CAP_SYS_ADMIN";
  struct Unmount {
    fs::path p;
    ~Unmount() { ::umount2(p.c_str(), MNT_DETACH); }
  } unmount{mnt};
  // Big enough to need more than 2 MiB: f32, no compression gains from shuffle.
  const fs::path out = mnt / "out";
  const auto log = dir_.path() / "full";
  const int st =
      run(build_argv(case_dir(), out,
                     {"--no-shuffle", "--zstd-level", "1", "--temp-dir", (dir_.path() / "scratch").string()}, 5),
          log);
  const std::string err = read_text(log.string() + ".err");
  EXPECT_NE(st, 0) << "the build fit in 2 MiB; make the case bigger";
  EXPECT_LT(st, 128) << "crashed instead of failing: " << err;
  EXPECT_NE(err.find("No space left on device"), std::string::npos) << err;
  EXPECT_NE(err.find(mnt.string()), std::string::npos) << "the message should name the file: " << err;
  EXPECT_FALSE(fs::exists(out));
  // Nothing left behind either: the temporary output is removed on failure.
  std::vector<fs::path> left;
  for (const auto& e : fs::directory_iterator(mnt)) left.push_back(e.path());
  EXPECT_TRUE(left.empty()) << "left behind: " << (left.empty() ? "" : left[0].string());
}

}  // namespace

// cfdtiles-preprocess build/dump end to end on cases written by cfdtiles-synth (and the real
// windAroundBuildings when the test data is present): golden tile, values against synth's
// analytic fields, serial == parallel, decomposed == reconstructed, command-line errors
// with no partial dataset, SIGINT, GLB of the wall patches.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstring>
#include <nlohmann/json.hpp>
#include <numbers>
#include <thread>

#include "cfdtiles/tiler/tile_text.hpp"
#include "cfdtiles/manifest.hpp"
#include "run_program.hpp"
#include "test_cells.hpp"

namespace cfdtiles::build {
namespace {
namespace fs = std::filesystem;

// Byte equality of two files without dumping binary content into the failure message.
::testing::AssertionResult same_file(const fs::path& a, const fs::path& b) {
  const std::string x = testing::read_file(a), y = testing::read_file(b);
  if (x == y) return ::testing::AssertionSuccess();
  size_t i = 0;
  while (i < x.size() && i < y.size() && x[i] == y[i]) ++i;
  return ::testing::AssertionFailure() << a << " (" << x.size() << " B) and " << b << " (" << y.size()
                                       << " B) differ from byte " << i;
}

class Cli : public ::testing::Test {
 protected:
  fs::path synth(const std::string& name, std::vector<std::string> args) {
    const fs::path dir = tmp.path() / name;
    args.insert(args.begin(), {"cfdtiles-synth", dir.string(), "--quiet"});
    const Outcome r = run(args, tmp.path());
    EXPECT_EQ(r.status, 0) << r.err;
    return dir;
  }
  Outcome build(const fs::path& c, const fs::path& out, std::vector<std::string> extra) {
    std::vector<std::string> args{"cfdtiles-preprocess", "build", c.string(), out.string(), "--quiet"};
    args.insert(args.end(), extra.begin(), extra.end());
    return run(args, tmp.path());
  }
  static std::string without_build(const fs::path& dir) {
    auto j = nlohmann::json::parse(testing::read_file(dir / "manifest.json"));
    j.erase("build");
    return j.dump();
  }
  void expect_nothing_left(const fs::path& out) {
    EXPECT_FALSE(fs::exists(out));
    EXPECT_EQ(testing::count_prefixed(out.parent_path(), out.filename().string() + ".tmp"), 0);
  }
  testing::TempDir tmp;
};

TEST_F(Cli, GoldenTileAndAnalyticValues) {
  // 4 x 4 x 2 cells of 1 m, regions of 2 m: each LoD-1 voxel holds exactly one cell centre.
  const fs::path c = synth("tiny", {"--cells", "4,4,2", "--size", "4,4,2", "--format", "ascii"});
  const fs::path out = tmp.path() / "ds";
  const Outcome b = build(c, out, {"--region-size", "2", "--max-lod", "1", "--fields", "p,U"});
  ASSERT_EQ(b.status, 0) << b.err;
  EXPECT_NE(b.out.find("reduction"), std::string::npos) << b.out;
  const Outcome d =
      run({"cfdtiles-preprocess", "dump", out.string(), "--region", "0", "--quantity", "p", "--lod", "1"}, tmp.path());
  ASSERT_EQ(d.status, 0) << d.err;
  EXPECT_EQ(d.out, testing::read_file(std::string(CFDTILES_SOURCE_DIR) + "/tests/tiler/golden/synth_tiny_p_lod1.txt"));
  // Interior voxels are the analytic p of tools/synth at the cell centres.
  std::string text, error;
  ASSERT_TRUE(dump_tile(out, 0, "p", 1, text, error)) << error;
  std::string error2;
  auto m = read_manifest_file((out / "manifest.json").string(), error2);
  ASSERT_TRUE(m) << error2;
  EXPECT_EQ(m->grid.dims, (std::array<int64_t, 3>{2, 2, 1}));
  EXPECT_EQ(m->quantities[1].units, "m s^-1");
  ASSERT_EQ(m->geometry.size(), 1u);  // the ground patch (type wall)
  EXPECT_EQ(m->geometry[0].triangles, 32);
  EXPECT_TRUE(fs::exists(out / "geometry.glb"));
  for (const auto& reg : m->regions) {
    EXPECT_EQ(reg.cells, 8);
    EXPECT_EQ(reg.tiles[2].inferred[1], 0);
  }
  // Region 0 covers [0,2]^2 x [0,2]; voxel (1,1,1) of the tile = cell centred at (0.5,0.5,0.5).
  std::istringstream in(text);
  std::string line;
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line[0] == 'z') continue;
    std::istringstream ls(line);
    rows.emplace_back();
    for (double v; ls >> v;) rows.back().push_back(v);
  }
  ASSERT_EQ(rows.size(), 16u);
  const double pi = std::numbers::pi;
  for (int z = 0; z < 2; ++z)
    for (int y = 0; y < 2; ++y)
      for (int x = 0; x < 2; ++x) {
        const double cx = x + 0.5, cy = y + 0.5, cz = z + 0.5;
        const double p = std::sin(2 * pi * cx / 4) * std::cos(2 * pi * cy / 4) + cz / 2;
        EXPECT_NEAR(rows[static_cast<size_t>((z + 1) * 4 + y + 1)][static_cast<size_t>(x + 1)], p, 1e-6)
            << x << "," << y << "," << z;
      }
}

TEST_F(Cli, SerialEqualsParallelAndDecomposedEqualsReconstructed) {
  const std::vector<std::string> mesh{"--cells", "24,20,10", "--buildings", "3", "--refine-box", "auto"};
  const fs::path whole = synth("whole", mesh);
  auto dec_args = mesh;
  dec_args.insert(dec_args.end(), {"--decompose", "3"});
  const fs::path dec = synth("dec", dec_args);
  // Study area off the mesh's round numbers: with the point bounds, many synth cell centres
  // lie exactly on voxel boundaries, and the reader's centres of a processor piece may differ
  // from the reconstructed ones in the last bit, which moves such a cell to the next voxel.
  const std::vector<std::string> opts{
      "--region-size", "40", "--max-lod", "3", "--bounds", "-0.37,-0.29,-0.13,200.41,160.23,100.17"};
  std::vector<fs::path> outs;
  for (const char* t : {"1", "2", "4"}) {
    outs.push_back(tmp.path() / std::string("t").append(t));
    auto o = opts;
    o.insert(o.end(), {"--threads", t});
    const Outcome b = build(whole, outs.back(), o);
    ASSERT_EQ(b.status, 0) << b.err;
  }
  for (size_t i = 1; i < outs.size(); ++i) {
    EXPECT_TRUE(same_file(outs[0] / "tiles.pack", outs[i] / "tiles.pack"));
    EXPECT_TRUE(same_file(outs[0] / "tiles.idx", outs[i] / "tiles.idx"));
    EXPECT_TRUE(same_file(outs[0] / "geometry.glb", outs[i] / "geometry.glb"));
    EXPECT_EQ(without_build(outs[0]), without_build(outs[i]));
  }
  const fs::path dout = tmp.path() / "dec-out";
  const Outcome b = build(dec, dout, opts);
  ASSERT_EQ(b.status, 0) << b.err;
  auto j = nlohmann::json::parse(testing::read_file(dout / "manifest.json"));
  EXPECT_TRUE(j["source"]["decomposed"].get<bool>());
  EXPECT_TRUE(same_file(outs[0] / "tiles.pack", dout / "tiles.pack"));
  EXPECT_TRUE(same_file(outs[0] / "tiles.idx", dout / "tiles.idx"));
  auto jw = nlohmann::json::parse(testing::read_file(outs[0] / "manifest.json"));
  EXPECT_EQ(jw["regions"], j["regions"]);
  EXPECT_EQ(jw["quantities"], j["quantities"]);
  // The wall faces come in another order (per processor), so only the totals agree.
  EXPECT_EQ(jw["geometry"][0]["triangles"], j["geometry"][0]["triangles"]);
}

TEST_F(Cli, BadArgumentsAndDataLeaveNoDataset) {
  const fs::path c = synth("case", {"--cells", "8,8,4", "--nan-cells", "3"});
  const fs::path out = tmp.path() / "ds";
  Outcome r = build(c, out, {"--region-size", "0", "--max-lod", "1"});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--region-size"), std::string::npos) << r.err;
  r = build(c, out, {"--region-size", "abc", "--max-lod", "1"});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("not a finite number"), std::string::npos) << r.err;
  r = build(c, out, {"--region-size", "50", "--max-lod", "12"});
  EXPECT_EQ(r.status, 2);
  r = build(c, out, {"--region-size", "50", "--max-lod", "1", "--fields", "p,T"});
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("unknown field 'T'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("available: "), std::string::npos) << r.err;
  r = build(c, out, {"--region-size", "50", "--max-lod", "1"});
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("field p: 3 cells"), std::string::npos) << r.err;
  expect_nothing_left(out);
  std::ofstream(tmp.path() / "file") << "x";
  r = build(c, tmp.path() / "file" / "ds", {"--region-size", "50", "--max-lod", "1", "--skip-invalid"});
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("cannot create"), std::string::npos) << r.err;
  r = build(c, out, {"--region-size", "50", "--max-lod", "1", "--skip-invalid"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("3 skipped"), std::string::npos) << r.out;
  r = build(c, out, {"--region-size", "50", "--max-lod", "1", "--skip-invalid"});
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("--force"), std::string::npos) << r.err;
  r = build(c, out, {"--region-size", "50", "--max-lod", "2", "--skip-invalid", "--force"});
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(testing::read_file(out / "manifest.json"))["max_lod"], 2);
}

TEST_F(Cli, SigintRemovesTheTemporaryDataset) {
  const fs::path c = synth("big", {"--target-cells", "400000"});
  const fs::path out = tmp.path() / "ds";
  const Outcome r = run(
      {"cfdtiles-preprocess", "build", c.string(), out.string(), "--region-size", "20", "--max-lod", "5", "--quiet"},
      tmp.path(), [&](pid_t pid) {
        // Wait until the build has created its temporary dataset, then interrupt.
        for (int i = 0; i < 20000; ++i) {
          if (testing::count_prefixed(tmp.path(), "ds.tmp-") > 0) break;
          std::this_thread::sleep_for(std::chrono::milliseconds(1));
        }
        ::kill(pid, SIGINT);
      });
  EXPECT_EQ(r.status, 130) << r.err;
  EXPECT_NE(r.err.find("interrupted"), std::string::npos) << r.err;
  expect_nothing_left(out);
}

TEST_F(Cli, RealWindAroundBuildings) {
  const fs::path tar = fs::path(CFDTILES_TESTDATA) / "windAroundBuildings.tar.zst";
  if (!fs::exists(tar)) GTEST_SKIP() << "no test data at " << tar;
  const Outcome x = run({"/usr/bin/tar", "--zstd", "-xf", tar.string(), "-C", tmp.path().string()}, tmp.path());
  ASSERT_EQ(x.status, 0) << x.err;
  const fs::path out = tmp.path() / "wind";
  const Outcome b =
      build(tmp.path() / "windAroundBuildings", out, {"--region-size", "50", "--max-lod", "4", "--fields", "p,U"});
  ASSERT_EQ(b.status, 0) << b.err;
  std::string error;
  auto m = read_manifest_file((out / "manifest.json").string(), error);
  ASSERT_TRUE(m) << error;
  EXPECT_EQ(m->source_cells, 185237);
  EXPECT_EQ(m->source_time, "400");
  int64_t cells = 0;
  for (const auto& r : m->regions) cells += r.cells;
  EXPECT_EQ(cells, 185237);
  ASSERT_EQ(m->geometry.size(), 1u);
  EXPECT_NE(std::find(m->geometry[0].patches.begin(), m->geometry[0].patches.end(), "buildings"),
            m->geometry[0].patches.end());
  EXPECT_GT(m->geometry[0].triangles, 1000);
}

}  // namespace
}  // namespace cfdtiles::build

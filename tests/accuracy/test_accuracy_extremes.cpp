// Extreme geometry, run through the real binaries (cfdtiles-synth / a written ASCII case ->
// cfdtiles-preprocess build -> cfdtiles-preprocess accuracy): huge offsets, tiny cells,
// 64-bit labels, a single cell, empty regions, a 2D case, and the region/LoD caps.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "case_writer.hpp"
#include "run_tool.hpp"
#include "subprocess.hpp"

using namespace cfdtiles::testing;
using nlohmann::json;

namespace {

// The reference analytic case: 20x16x10 cells in a 2:1.6:1 box, 2x2x1 regions, LoD 0..3.
// The scaled variants below have the same topology, so their NRMSE must match it.
constexpr int kMaxLod = 3;

json analytic_accuracy(const TempDir& tmp, const std::string& name, const std::string& synth_args, double m) {
  const auto c = tmp / (name + "-case");
  const auto out = tmp / (name + "-ds");
  synth_case(c, "--cells 20,16,10 " + synth_args);
  char region[32];
  std::snprintf(region, sizeof region, "%.17g", m);  // std::to_string(1e-8) would give "0.000000"
  const ToolResult b =
      build_dataset(c, out, std::string("--region-size ") + region + " --max-lod " + std::to_string(kMaxLod));
  if (b.exit_code != 0) throw std::runtime_error(name + ": build failed:\n" + b.output);
  return run_accuracy(c, shell_quote(out), tmp / (name + ".json"));
}

void expect_complete(const json& r, int64_t cells) {
  EXPECT_EQ(r.at("cells").get<int64_t>(), cells);
  EXPECT_EQ(r["datasets"][0]["cells_without_tiles"].get<int64_t>(), 0);
}

// NRMSE of `metric` per LoD must be within 10 % (+1e-4) of the reference: a position error
// from lost precision would move cells between voxels and blow this up.
void expect_same_accuracy(const json& got, const json& ref, const std::string& metric) {
  for (int lod = 0; lod <= kMaxLod; ++lod)
    for (const char* method : {"nearest", "trilinear"}) {
      const double a = accuracy_entry(got, metric, lod, method)["nrmse"].get<double>();
      const double b = accuracy_entry(ref, metric, lod, method)["nrmse"].get<double>();
      EXPECT_NEAR(a, b, 0.1 * b + 1e-4) << metric << " LoD " << lod << " " << method;
      EXPECT_EQ(accuracy_entry(got, metric, lod, method)["non_finite"].get<int64_t>(), 0);
    }
}

void expect_non_increasing(const json& r, const std::string& metric, const std::string& method) {
  for (int lod = 1; lod <= kMaxLod; ++lod) {
    const double prev = accuracy_entry(r, metric, lod - 1, method)["nrmse"].get<double>();
    const double cur = accuracy_entry(r, metric, lod, method)["nrmse"].get<double>();
    EXPECT_LE(cur, prev * (1 + 1e-9) + 1e-12) << metric << " " << method << " LoD " << lod;
  }
}

class Extremes : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    tmp_ = new TempDir("extremes");
    ref_ = new json(analytic_accuracy(*tmp_, "ref", "--size 200,160,100", 100));
  }
  static void TearDownTestSuite() {
    delete ref_;
    delete tmp_;
  }
  static TempDir* tmp_;
  static json* ref_;
};
TempDir* Extremes::tmp_ = nullptr;
json* Extremes::ref_ = nullptr;

}  // namespace

TEST_F(Extremes, AnalyticReferenceConvergesWithLod) {
  expect_complete(*ref_, 20 * 16 * 10);
  for (const char* metric : {"p", "|U|"}) {
    expect_non_increasing(*ref_, metric, "nearest");
    expect_non_increasing(*ref_, metric, "trilinear");
    // Trilinear no worse than nearest (1 % slack) while voxels are coarser than the 10 m
    // cells (LoD <= 2: 25 m); at LoD 3 (12.5 m) a voxel holds about one cell, the nearest
    // voxel is that cell's own value and interpolation can only blur it (docs/accuracy.md).
    for (int lod = 0; lod <= 2; ++lod)
      EXPECT_LE(accuracy_entry(*ref_, metric, lod, "trilinear")["nrmse"].get<double>(),
                1.01 * accuracy_entry(*ref_, metric, lod, "nearest")["nrmse"].get<double>())
          << metric << " LoD " << lod;
  }
}

TEST_F(Extremes, OffsetOf1e7MetresWithMillimetreCells) {
  const json r = analytic_accuracy(*tmp_, "offset", "--size 0.02,0.016,0.01 --offset 1e7,1e7,0", 0.01);
  expect_complete(r, 20 * 16 * 10);
  expect_same_accuracy(r, *ref_, "p");
  expect_same_accuracy(r, *ref_, "|U|");
}

TEST_F(Extremes, NanometreCells) {
  const json r = analytic_accuracy(*tmp_, "nano", "--size 2e-8,1.6e-8,1e-8", 1e-8);
  expect_complete(r, 20 * 16 * 10);
  expect_same_accuracy(r, *ref_, "p");
  expect_same_accuracy(r, *ref_, "|U|");
}

TEST_F(Extremes, SixtyFourBitLabelsAndFloatScalars) {
  const json r = analytic_accuracy(*tmp_, "l64s32", "--size 200,160,100 --label-bits 64 --scalar-bits 32", 100);
  expect_complete(r, 20 * 16 * 10);
  expect_same_accuracy(r, *ref_, "p");
  expect_same_accuracy(r, *ref_, "U");
}

TEST_F(Extremes, DecomposedCaseMatchesTheReference) {
  // Three processor pieces, each streamed in its own cell order: every cell still compared once.
  const json r = analytic_accuracy(*tmp_, "decomposed", "--size 200,160,100 --decompose 3", 100);
  expect_complete(r, 20 * 16 * 10);
  expect_same_accuracy(r, *ref_, "p");
  expect_same_accuracy(r, *ref_, "U");
}

TEST_F(Extremes, RegionLargerThanTheDomainGivesOneRegion) {
  const auto c = *tmp_ / "big-m-case";
  const auto out = *tmp_ / "big-m-ds";
  synth_case(c, "--cells 8,8,8 --size 200,160,100");
  const ToolResult b = build_dataset(c, out, "--region-size 1e6 --max-lod 2");
  ASSERT_EQ(b.exit_code, 0) << b.output;
  const json manifest = read_json(out / "manifest.json");
  EXPECT_EQ(manifest["grid"]["dims"], json::array({1, 1, 1}));
  EXPECT_EQ(manifest["regions"].size(), 1u);
  const json r = run_accuracy(c, shell_quote(out), *tmp_ / "big-m.json");
  expect_complete(r, 512);
  EXPECT_LT(accuracy_entry(r, "p", 2, "nearest")["nrmse"].get<double>(),
            accuracy_entry(r, "p", 0, "nearest")["nrmse"].get<double>());
}

TEST_F(Extremes, TooManyRegionsIsAClearError) {
  const auto c = *tmp_ / "ref-case";  // 200 x 160 x 100 m
  const ToolResult b = build_dataset(c, *tmp_ / "tiny-m-ds", "--region-size 0.01 --max-lod 1");
  EXPECT_EQ(b.exit_code, 1) << b.output;  // an error in the input, not a crash (>= 128)
  EXPECT_NE(b.output.find("cap"), std::string::npos) << b.output;
  EXPECT_FALSE(std::filesystem::exists(*tmp_ / "tiny-m-ds" / "manifest.json"));
}

TEST_F(Extremes, MaxLodPastTheCapIsAClearError) {
  const auto c = *tmp_ / "ref-case";
  const ToolResult b = build_dataset(c, *tmp_ / "deep-ds", "--region-size 100 --max-lod 12");
  EXPECT_NE(b.exit_code, 0);
  EXPECT_LT(b.exit_code, 128) << b.output;  // refused, not a crash
  EXPECT_NE(b.output.find("--max-lod"), std::string::npos) << b.output;
  EXPECT_NE(b.output.find("9"), std::string::npos) << b.output;  // states the cap
  EXPECT_FALSE(std::filesystem::exists(*tmp_ / "deep-ds" / "manifest.json"));
}

TEST(ExtremeCases, SingleCellIsReproducedExactlyAtEveryLod) {
  TempDir tmp("single");
  BlockCase bc;
  bc.cells = {1, 1, 1};
  bc.size = {2, 3, 4};
  write_block_case(tmp / "case", bc, {{"p", [](int, int, int) { return 7.5; }}});
  const ToolResult b = build_dataset(tmp / "case", tmp / "ds", "--region-size 1 --max-lod 2");
  ASSERT_EQ(b.exit_code, 0) << b.output;
  const json r = run_accuracy(tmp / "case", shell_quote(tmp / "ds"), tmp / "a.json");
  expect_complete(r, 1);
  for (int lod = 0; lod <= 2; ++lod)
    for (const char* method : {"nearest", "trilinear"}) {
      const json& e = accuracy_entry(r, "p", lod, method);
      EXPECT_EQ(e["count"].get<int64_t>(), 1);
      EXPECT_LE(e["max"].get<double>(), 1e-12) << lod << method;
      EXPECT_EQ(e["nrmse"].get<double>(), 0.0);  // range 0: reported as 0, nothing divided
    }
}

TEST(ExtremeCases, RegionsWithNoCells) {
  // An L-shaped block: the (x >= 0.5, y >= 0.5) quarter has no cells, so of the 2x2x1 regions
  // one is empty; its neighbours' halos are clamped there.
  TempDir tmp("holes");
  BlockCase bc;
  bc.cells = {8, 8, 2};
  bc.size = {1, 1, 0.25};  // cubic 0.125 cells; z: round(0.25 / 0.5) = 1 region (half away from zero)
  bc.keep = [](int i, int j, int) { return i < 4 || j < 4; };
  const int64_t cells = write_block_case(tmp / "case", bc, {{"p", [&](int i, int j, int k) {
                                                               const auto c = block_cell_centre(bc, i, j, k);
                                                               return 1 + c[0] + 2 * c[1] + 0.5 * c[2];
                                                             }}});
  ASSERT_EQ(cells, 8 * 8 * 2 - 4 * 4 * 2);
  const ToolResult b = build_dataset(tmp / "case", tmp / "ds", "--region-size 0.5 --max-lod 3");
  ASSERT_EQ(b.exit_code, 0) << b.output;
  const json manifest = read_json(tmp / "ds" / "manifest.json");
  EXPECT_EQ(manifest["grid"]["dims"], json::array({2, 2, 1}));
  EXPECT_EQ(manifest["regions"].size(), 3u);
  EXPECT_EQ(manifest["empty_regions"], json::array({3}));
  const json r = run_accuracy(tmp / "case", shell_quote(tmp / "ds"), tmp / "a.json");
  expect_complete(r, cells);
  // LoD 2 of a 0.5 region has 0.125 voxels, the cells are 0.125 wide: one cell per voxel,
  // so the nearest voxel is the cell's own value.
  EXPECT_LE(accuracy_entry(r, "p", 2, "nearest")["max"].get<double>(), 1e-6);
  // Trilinear of a linear field is exact away from clamped halos; near the hole it is not,
  // but it stays within the range of the data.
  EXPECT_LE(accuracy_entry(r, "p", 2, "trilinear")["nrmse"].get<double>(), 0.05);
}

TEST(ExtremeCases, TwoDimensionalCaseOneCellThick) {
  TempDir tmp("2d");
  synth_case(tmp / "case", "--cells 40,32,1 --size 200,160,5");
  const ToolResult b = build_dataset(tmp / "case", tmp / "ds", "--region-size 100 --max-lod 3");
  ASSERT_EQ(b.exit_code, 0) << b.output;
  const json r = run_accuracy(tmp / "case", shell_quote(tmp / "ds"), tmp / "a.json");
  expect_complete(r, 40 * 32);
  expect_non_increasing(r, "p", "nearest");
  EXPECT_LT(accuracy_entry(r, "p", kMaxLod, "nearest")["nrmse"].get<double>(), 0.05);
}

TEST(ExtremeCases, PitzDailyFromTestdata) {
  const std::filesystem::path archive = std::filesystem::path(CFDTILES_TESTDATA) / "pitzDaily.tar.zst";
  if (!std::filesystem::exists(archive)) GTEST_SKIP() << "no " << archive;
  TempDir tmp("pitz");
  const std::string untar = "tar --zstd -xf " + shell_quote(archive) + " -C " + shell_quote(tmp.path());
  ASSERT_EQ(run_shell(untar).status, 0);
  std::filesystem::path c;
  for (const auto& e : std::filesystem::recursive_directory_iterator(tmp.path()))
    if (e.path().filename() == "polyMesh") c = e.path().parent_path().parent_path();
  ASSERT_FALSE(c.empty());
  const ToolResult b = build_dataset(c, tmp / "ds", "--region-size 0.05 --max-lod 4");
  ASSERT_EQ(b.exit_code, 0) << b.output;
  const json r = run_accuracy(c, shell_quote(tmp / "ds"), tmp / "a.json");
  EXPECT_EQ(r["datasets"][0]["cells_without_tiles"].get<int64_t>(), 0);
  for (int lod = 1; lod <= 4; ++lod)
    EXPECT_LE(accuracy_entry(r, "p", lod, "nearest")["nrmse"].get<double>(),
              accuracy_entry(r, "p", lod - 1, "nearest")["nrmse"].get<double>() * (1 + 1e-9))
        << "LoD " << lod;
}

TEST(AccuracyTool, BadDatasetIsAClearError) {
  TempDir tmp("bad");
  BlockCase bc;
  bc.cells = {2, 2, 2};
  write_block_case(tmp / "case", bc, {{"p", [](int i, int, int) { return 1.0 * i; }}});
  std::filesystem::create_directories(tmp / "empty");
  ToolResult r =
      run_tool("cfdtiles-preprocess", "accuracy " + shell_quote(tmp / "case") + " " + shell_quote(tmp / "empty"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("manifest.json"), std::string::npos) << r.output;

  // A dataset whose quantity the case does not have.
  const ToolResult b = build_dataset(tmp / "case", tmp / "ds", "--region-size 1 --max-lod 1");
  ASSERT_EQ(b.exit_code, 0) << b.output;
  BlockCase other = bc;
  write_block_case(tmp / "other", other, {{"T", [](int, int, int) { return 300.0; }}});
  r = run_tool("cfdtiles-preprocess", "accuracy " + shell_quote(tmp / "other") + " " + shell_quote(tmp / "ds"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("'p'"), std::string::npos) << r.output;

  // A dataset without the `_flags` quantity: the format requires it, so the manifest reader
  // refuses it (the tool's plain-trilinear fallback only serves callers of the library).
  json manifest = read_json(tmp / "ds" / "manifest.json");
  manifest["quantities"].erase(manifest["quantities"].size() - 1);
  std::ofstream(tmp / "ds" / "manifest.json") << manifest.dump();
  r = run_tool("cfdtiles-preprocess", "accuracy " + shell_quote(tmp / "case") + " " + shell_quote(tmp / "ds"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("manifest.json"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("_flags"), std::string::npos) << r.output;

  r = run_tool("cfdtiles-preprocess", "accuracy " + shell_quote(tmp / "case"));
  EXPECT_EQ(r.exit_code, 2) << r.output;  // usage
}

// Extreme values through the real binaries: ±1e30 and float subnormals (f32 fine, f16
// refused), NaN and Inf cells (refused by default, skipped with --skip-invalid), a constant
// field (range 0) and a field all equal but one outlier.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <string>

#include "case_writer.hpp"
#include "run_tool.hpp"

using namespace cfdtiles::testing;
using nlohmann::json;

namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

// A 4x4x4 block, one region (m = 1), LoD 2: one cell per voxel at the finest LoD.
BlockCase block4() {
  BlockCase bc;
  bc.cells = {4, 4, 4};
  return bc;
}

json build_and_measure(const TempDir& tmp, const std::string& name, const std::string& build_args) {
  const auto out = tmp / (name + "-ds");
  const ToolResult b = build_dataset(tmp / "case", out, build_args);
  if (b.exit_code != 0) throw std::runtime_error(name + ": build failed:\n" + b.output);
  return run_accuracy(tmp / "case", shell_quote(out), tmp / (name + ".json"));
}

}  // namespace

TEST(ExtremeValues, PlusMinus1e30InFloat32) {
  TempDir tmp("huge");
  write_block_case(tmp / "case", block4(),
                   {{"p", [](int i, int j, int k) { return ((i + j + k) % 2 ? 1.0 : -1.0) * 1e30 * (1 + 0.1 * i); }}});
  const json r = build_and_measure(tmp, "f32", "--region-size 1 --max-lod 2 --encoding f32");
  for (int lod = 0; lod <= 2; ++lod)
    for (const char* method : {"nearest", "trilinear"}) {
      const json& e = accuracy_entry(r, "p", lod, method);
      EXPECT_EQ(e["non_finite"].get<int64_t>(), 0);
      EXPECT_TRUE(e["rmse"].is_number()) << e;  // finite: "inf"/"nan" would be strings
      EXPECT_LE(e["nrmse"].get<double>(), 1.0);
    }
  // One cell per voxel: only float rounding (2^-24 relative) remains.
  EXPECT_LE(accuracy_entry(r, "p", 2, "nearest")["nrmse"].get<double>(), 1e-7);
  EXPECT_LE(accuracy_entry(r, "p", 2, "nearest")["max"].get<double>(), 1.3e30 * 6e-8);
}

TEST(ExtremeValues, Float16RefusesValuesBeyondItsRange) {
  TempDir tmp("huge16");
  write_block_case(tmp / "case", block4(), {{"p", [](int i, int, int) { return i == 2 ? 1e30 : 1.0; }}});
  const ToolResult b = build_dataset(tmp / "case", tmp / "ds", "--region-size 1 --max-lod 1 --encoding f16");
  EXPECT_EQ(b.exit_code, 1) << b.output;
  const std::string msg = lower(b.output);
  EXPECT_NE(msg.find("f16"), std::string::npos) << b.output;
  EXPECT_NE(msg.find("65504"), std::string::npos) << b.output;
  EXPECT_FALSE(std::filesystem::exists(tmp / "ds" / "manifest.json"));
}

TEST(ExtremeValues, FloatSubnormals) {
  TempDir tmp("subnormal");
  // 1e-40 .. 6.4e-39: below FLT_MIN (1.18e-38), so stored as float subnormals (ulp 1.4e-45).
  write_block_case(tmp / "case", block4(),
                   {{"p", [](int i, int j, int k) { return 1e-40 * (1 + i + 4 * j + 16 * k); }}});
  const json r = build_and_measure(tmp, "f32", "--region-size 1 --max-lod 2 --encoding f32");
  const json& fine = accuracy_entry(r, "p", 2, "nearest");
  EXPECT_EQ(fine["non_finite"].get<int64_t>(), 0);
  EXPECT_LE(fine["nrmse"].get<double>(), 1e-5);  // half an ulp of 1.4e-45 over a range of 6.3e-39
  EXPECT_GT(accuracy_entry(r, "p", 0, "nearest")["nrmse"].get<double>(), 0.1);  // LoD 0 is one mean
}

TEST(ExtremeValues, NanCellsAreRefusedUnlessSkipped) {
  TempDir tmp("nan");
  synth_case(tmp / "case", "--cells 10,8,6 --size 200,160,100 --nan-cells 3");
  const ToolResult refused = build_dataset(tmp / "case", tmp / "ds", "--region-size 100 --max-lod 2");
  EXPECT_EQ(refused.exit_code, 1) << refused.output;
  EXPECT_NE(lower(refused.output).find("nan"), std::string::npos) << refused.output;
  EXPECT_NE(refused.output.find("skip-invalid"), std::string::npos) << refused.output;  // says the way out
  const json r = build_and_measure(tmp, "skip", "--region-size 100 --max-lod 2 --skip-invalid");
  EXPECT_EQ(r["invalid_cells"]["p"].get<int64_t>(), 3);
  EXPECT_EQ(r["invalid_cells"]["U"].get<int64_t>(), 0);
  for (int lod = 0; lod <= 2; ++lod) {
    const json& e = accuracy_entry(r, "p", lod, "trilinear");
    EXPECT_EQ(e["count"].get<int64_t>(), 10 * 8 * 6 - 3);
    EXPECT_EQ(e["non_finite"].get<int64_t>(), 0);
    EXPECT_LT(e["nrmse"].get<double>(), 1.0);
  }
}

TEST(ExtremeValues, InfCellIsRefusedUnlessSkipped) {
  TempDir tmp("inf");
  write_block_case(tmp / "case", block4(),
                   {{"p", [](int i, int j, int k) { return i == 1 && j == 2 && k == 3 ? -INFINITY : 0.25 * i; }}});
  const ToolResult refused = build_dataset(tmp / "case", tmp / "ds", "--region-size 1 --max-lod 2");
  EXPECT_EQ(refused.exit_code, 1) << refused.output;
  EXPECT_NE(lower(refused.output).find("inf"), std::string::npos) << refused.output;
  const json r = build_and_measure(tmp, "skip", "--region-size 1 --max-lod 2 --skip-invalid");
  EXPECT_EQ(r["invalid_cells"]["p"].get<int64_t>(), 1);
  EXPECT_LE(accuracy_entry(r, "p", 2, "nearest")["max"].get<double>(), 1e-7);  // the other 63 cells exact
}

TEST(ExtremeValues, ConstantFieldIsExactInEveryEncoding) {
  TempDir tmp("const");
  write_block_case(tmp / "case", block4(), {{"p", [](int, int, int) { return 3.25; }}});
  for (const char* enc : {"f32", "f16", "q16", "q8"}) {
    const json r = build_and_measure(tmp, enc, std::string("--region-size 1 --max-lod 2 --encoding ") + enc);
    for (int lod = 0; lod <= 2; ++lod)
      for (const char* method : {"nearest", "trilinear"}) {
        const json& e = accuracy_entry(r, "p", lod, method);
        EXPECT_EQ(e["max"].get<double>(), 0.0) << enc << " LoD " << lod << " " << method;
        EXPECT_EQ(e["nrmse"].get<double>(), 0.0);  // range 0, nothing divided by it
        EXPECT_TRUE(e["nrmse_defined"].get<bool>());
        EXPECT_EQ(e["mean_rel"].get<double>(), 0.0);
      }
  }
}

TEST(ExtremeValues, AllEqualButOneOutlier) {
  TempDir tmp("outlier");
  BlockCase bc;
  bc.cells = {8, 8, 8};
  write_block_case(tmp / "case", bc,
                   {{"p", [](int i, int j, int k) { return i == 3 && j == 4 && k == 5 ? 1000.0 : 1.0; }}});
  for (const char* enc : {"f32", "q8"}) {
    const json r = build_and_measure(tmp, enc, std::string("--region-size 1 --max-lod 3 --encoding ") + enc);
    // LoD 0 is the mean (511 + 1000) / 512 = 2.951171875 (exact in float): the outlier is off
    // by 997.048828125, the others by 1.951171875.
    const json& coarse = accuracy_entry(r, "p", 0, "nearest");
    EXPECT_NEAR(coarse["max"].get<double>(), 997.048828125, 1e-3) << enc;
    EXPECT_NEAR(coarse["mae"].get<double>(), (511 * 1.951171875 + 997.048828125) / 512, 1e-3) << enc;
    // LoD 3: one cell per voxel; q8's two levels are the tile's min and max, both exact.
    const json& fine = accuracy_entry(r, "p", 3, "nearest");
    EXPECT_LE(fine["max"].get<double>(), 1e-3) << enc;
    // The outlier cell is 1 in 512 cells, so p99 of the coarse error is the others' error.
    EXPECT_NEAR(coarse["p99"].get<double>(), 1.951171875, 1.951171875 * 0.05) << enc;
  }
}

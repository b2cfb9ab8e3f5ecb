// Flag-aware trilinear ("trilinear") against nearest and plain trilinear ("trilinear_plain")
// on generated cases whose finest LoDs are finer than the cells (real binaries:
// cfdtiles-synth -> build -> accuracy).
//
// Uniform 10 m cells; along an axis, with voxel edge v, the 8 texels around a cell centre
// are its own voxel and neighbours within 3v/2 of it. For v < 2c/3 no other cell centre
// can lie in them, so the only measured texel is the cell's own voxel, which holds exactly
// that cell: flag-aware trilinear then equals nearest (both exact up to float rounding),
// while plain trilinear mixes in inferred (parent) values. For 2c/3 < v <= c a neighbour
// voxel can hold the next cell and flag-aware trilinear blends two exact values, which is
// worse than nearest (exact) though still better than plain.
#include <gtest/gtest.h>

#include <string>

#include "run_tool.hpp"

using namespace cfdtiles::testing;
using nlohmann::json;

namespace {

constexpr int kMaxLod = 5;

class FlagAware : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    tmp_ = new TempDir("flag-aware");
    synth_case(*tmp_ / "case", "--cells 30,30,30 --size 300,300,300");
    // m = 100: voxels 100, 50, 25, 12.5, 6.25, 3.125 m: none in (6.67, 10].
    // m = 75:  voxels 75, 37.5, 18.75, 9.375, 4.69, 2.34 m: LoD 3 in (6.67, 10].
    for (const char* m : {"100", "75"}) {
      const auto ds = *tmp_ / (std::string("ds-") + m);
      const ToolResult b = build_dataset(*tmp_ / "case", ds,
                                         std::string("--region-size ") + m + " --max-lod " + std::to_string(kMaxLod));
      if (b.exit_code != 0) throw std::runtime_error("build failed:\n" + b.output);
    }
    const json r = run_accuracy(*tmp_ / "case", shell_quote(*tmp_ / "ds-100") + " " + shell_quote(*tmp_ / "ds-75"),
                                *tmp_ / "acc.json");
    report_ = new json(r);
  }
  static void TearDownTestSuite() {
    delete report_;
    delete tmp_;
  }
  static double nrmse(const std::string& metric, int lod, const std::string& method, size_t dataset) {
    return accuracy_entry(*report_, metric, lod, method, "all", dataset)["nrmse"].get<double>();
  }
  static TempDir* tmp_;
  static json* report_;
};
TempDir* FlagAware::tmp_ = nullptr;
json* FlagAware::report_ = nullptr;

}  // namespace

TEST_F(FlagAware, ReportsBothTrilinearSamplers) {
  EXPECT_EQ(report_->at("cells").get<int64_t>(), 27000);
  for (size_t d = 0; d < 2; ++d) {
    EXPECT_TRUE(report_->at("datasets")[d]["flags"].get<bool>());
    EXPECT_EQ(accuracy_entry(*report_, "p", 0, "trilinear_plain", "all", d)["count"].get<int64_t>(), 27000);
  }
}

TEST_F(FlagAware, NoWorseThanNearestAtEveryLodWhenNoVoxelIsNearTheCellSize) {
  for (const char* metric : {"p", "|U|", "U"})
    for (int lod = 0; lod <= kMaxLod; ++lod) {
      const double tri = nrmse(metric, lod, "trilinear", 0), near = nrmse(metric, lod, "nearest", 0);
      EXPECT_LE(tri, near * (1 + 1e-9) + 1e-12) << metric << " LoD " << lod << " nearest " << near;
    }
}

TEST_F(FlagAware, PlainTrilinearIsWorseThanNearestBelowTheCellSize) {
  // The same comparison fails for GPU-style sampling: this is what the flags fix.
  for (const char* metric : {"p", "|U|"})
    for (int lod = 4; lod <= kMaxLod; ++lod) {
      const double plain = nrmse(metric, lod, "trilinear_plain", 0), near = nrmse(metric, lod, "nearest", 0);
      EXPECT_LT(near, 1e-6) << metric << " LoD " << lod;  // one cell per measured voxel: exact
      EXPECT_GT(plain, 100 * near + 1e-4) << metric << " LoD " << lod;
      EXPECT_LE(nrmse(metric, lod, "trilinear", 0), near * (1 + 1e-9) + 1e-12) << metric << " LoD " << lod;
    }
}

TEST_F(FlagAware, NrmseNonIncreasingWithLod) {
  for (const char* metric : {"p", "|U|"})
    for (const char* method : {"nearest", "trilinear"})
      for (int lod = 1; lod <= kMaxLod; ++lod)
        EXPECT_LE(nrmse(metric, lod, method, 0), nrmse(metric, lod - 1, method, 0) * (1 + 1e-9) + 1e-12)
            << metric << " " << method << " LoD " << lod;
}

TEST_F(FlagAware, VoxelsJustBelowTheCellSizeBlendTwoMeasuredCells) {
  // m = 75, LoD 3 (9.4 m voxels): the stated limit. Nearest is exact, flag-aware trilinear
  // blends neighbouring cells' exact values, plain blends in inferred ones too.
  for (const char* metric : {"p", "|U|"}) {
    const double near = nrmse(metric, 3, "nearest", 1), tri = nrmse(metric, 3, "trilinear", 1),
                 plain = nrmse(metric, 3, "trilinear_plain", 1);
    EXPECT_LT(near, 1e-6) << metric;
    EXPECT_GT(tri, near) << metric;
    EXPECT_LT(tri, plain) << metric;
    // Finer LoDs are below 2c/3 again: flag-aware equals nearest.
    for (int lod = 4; lod <= kMaxLod; ++lod)
      EXPECT_LE(nrmse(metric, lod, "trilinear", 1), nrmse(metric, lod, "nearest", 1) * (1 + 1e-9) + 1e-12)
          << metric << " LoD " << lod;
  }
}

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

// synth 30x30x30 cells of 10 m -> build with region size m, LoD 0..5 -> accuracy. One test
// case per m (ctest runs each case in its own process, so nothing is shared between them).
class Report {
 public:
  // `bounds`: the study area, when it should not be the points' bounding box.
  explicit Report(const std::string& m, const std::string& bounds = "") : tmp_("flag-aware-" + m) {
    synth_case(tmp_ / "case", "--cells 30,30,30 --size 300,300,300");
    const ToolResult b =
        build_dataset(tmp_ / "case", tmp_ / "ds",
                      "--region-size " + m + " --max-lod " + std::to_string(kMaxLod) +
                          (bounds.empty() ? "" : " --bounds=" + bounds));
    if (b.exit_code != 0) throw std::runtime_error("build failed:\n" + b.output);
    json_ = run_accuracy(tmp_ / "case", shell_quote(tmp_ / "ds"), tmp_ / "acc.json");
  }
  double nrmse(const std::string& metric, int lod, const std::string& method) const {
    return accuracy_entry(json_, metric, lod, method)["nrmse"].get<double>();
  }
  const json& raw() const { return json_; }

 private:
  TempDir tmp_;
  json json_;
};

bool no_worse(double a, double b) { return a <= b * (1 + 1e-9) + 1e-12; }

}  // namespace

TEST(FlagAware, NoWorseThanNearestAtEveryLodWhenNoVoxelIsNearTheCellSize) {
  // Study area [-3, 303]^3, m = 100: 3 regions of 102 m, voxels 102, 51, 25.5, 12.75, 6.375,
  // 3.19 m: none in (6.67, 10]. The 3 m margin keeps every cell centre (5 + 10k) off the voxel
  // faces (-3 + 12.75 j, ...): on a face, which voxel gets the centre is a convention (the grid
  // puts it in the upper one), and the sampler, evaluated right on that face, is not a fair test.
  const Report r("100", "-3,-3,-3,303,303,303");
  EXPECT_EQ(r.raw().at("cells").get<int64_t>(), 27000);
  EXPECT_TRUE(r.raw().at("datasets")[0]["flags"].get<bool>());
  EXPECT_EQ(accuracy_entry(r.raw(), "p", 0, "trilinear_plain")["count"].get<int64_t>(), 27000);
  for (const char* metric : {"p", "|U|", "U"})
    for (int lod = 0; lod <= kMaxLod; ++lod)
      EXPECT_TRUE(no_worse(r.nrmse(metric, lod, "trilinear"), r.nrmse(metric, lod, "nearest")))
          << metric << " LoD " << lod << ": " << r.nrmse(metric, lod, "trilinear") << " vs nearest "
          << r.nrmse(metric, lod, "nearest");
  // The same comparison fails for GPU-style sampling: this is what the flags fix.
  for (const char* metric : {"p", "|U|"})
    for (int lod = 4; lod <= kMaxLod; ++lod) {
      const double near = r.nrmse(metric, lod, "nearest");
      EXPECT_LT(near, 1e-6) << metric << " LoD " << lod;  // one cell per measured voxel: exact
      EXPECT_GT(r.nrmse(metric, lod, "trilinear_plain"), 100 * near + 1e-4) << metric << " LoD " << lod;
    }
  for (const char* metric : {"p", "|U|"})
    for (const char* method : {"nearest", "trilinear"})
      for (int lod = 1; lod <= kMaxLod; ++lod)
        EXPECT_TRUE(no_worse(r.nrmse(metric, lod, method), r.nrmse(metric, lod - 1, method)))
            << metric << " " << method << " not non-increasing at LoD " << lod;
}

TEST(FlagAware, VoxelsJustBelowTheCellSizeBlendTwoMeasuredCells) {
  // m = 75: voxels 75, 37.5, 18.75, 9.375, 4.69, 2.34 m: LoD 3 in (6.67, 10], the stated
  // limit. Nearest is exact, flag-aware trilinear blends neighbouring cells' exact values,
  // plain blends in inferred ones too.
  const Report r("75");
  for (const char* metric : {"p", "|U|"}) {
    const double near = r.nrmse(metric, 3, "nearest"), tri = r.nrmse(metric, 3, "trilinear"),
                 plain = r.nrmse(metric, 3, "trilinear_plain");
    EXPECT_LT(near, 1e-6) << metric;
    EXPECT_GT(tri, near) << metric;
    EXPECT_LT(tri, plain) << metric;
    // Finer LoDs are below 2c/3 again: flag-aware equals nearest.
    for (int lod = 4; lod <= kMaxLod; ++lod)
      EXPECT_TRUE(no_worse(r.nrmse(metric, lod, "trilinear"), r.nrmse(metric, lod, "nearest")))
          << metric << " LoD " << lod;
  }
}

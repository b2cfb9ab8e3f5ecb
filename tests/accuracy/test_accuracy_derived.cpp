// The accuracy tool on quantities that are not fields of the case: derived on the mesh (Q, a
// vorticity component) and a magnitude, which it computes from the case as the build did. With
// one cell per voxel at the finest LoD the nearest voxel is the cell's own value (float
// rounding); with count and volume weights alike.
#include <gtest/gtest.h>

#include <string>

#include "run_tool.hpp"

using namespace cfdtiles::testing;
using nlohmann::json;

namespace {

const json& metric(const json& report, const std::string& name) {
  for (const json& m : report["datasets"][0]["metrics"])
    if (m["name"] == name) return m;
  throw std::runtime_error("no metric " + name + " in the report");
}

double nrmse(const json& m, int lod) { return m["lods"][lod]["nearest"]["all"]["nrmse"].get<double>(); }

}  // namespace

TEST(DerivedQuantities, MeasuredAgainstTheirValuesOnTheMesh) {
  TempDir tmp("acc-derived");
  // 20 m cells; m = 100 m, LoD 3: 12.5 m voxels, one cell centre per voxel at most.
  synth_case(tmp / "case", "--cells 10,8,5 --format binary");
  for (const std::string weights : {"count", "volume"}) {
    const auto out = tmp / ("ds-" + weights);
    const ToolResult b = build_dataset(tmp / "case", out,
                                       "--region-size 100 --max-lod 3 --fields 'p,Q,vorticity.z,mag(U)' --weights " +
                                           weights);
    ASSERT_EQ(b.exit_code, 0) << b.output;
    const json r = run_accuracy(tmp / "case", shell_quote(out), tmp / ("acc-" + weights + ".json"));
    for (const std::string name : {"Q", "vorticity.z", "mag(U)"}) {
      const json& m = metric(r, name);
      EXPECT_LT(nrmse(m, 3), 1e-6) << name << " " << weights;
      EXPECT_GT(nrmse(m, 0), 1e-3) << name << " " << weights;  // coarse voxels do average
    }
  }
}

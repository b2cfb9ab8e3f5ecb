// `cfdtiles-preprocess isosurface` end to end: the files pass the Khronos glTF validator,
// carry the origin in the node's translation and the colour range in extras, bad arguments
// are refused naming the option, and on windAroundBuildings (when the test data is present)
// the surface matches VTK's on the same voxels and is closed inside the domain.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "iso_testkit.hpp"
#include "subprocess.hpp"

namespace cfdtiles::iso {
namespace {
namespace fs = std::filesystem;

nlohmann::json glb_json(const std::string& glb) {
  uint32_t len = 0;
  std::memcpy(&len, glb.data() + 12, 4);
  return nlohmann::json::parse(glb.substr(20, len));
}

int validate(const std::vector<fs::path>& files, std::string& report) {
  std::ostringstream cmd;
  cmd << "node " << CFDTILES_SOURCE_DIR << "/tests/isosurface/validate_glb.mjs";
  for (const auto& f : files) cmd << ' ' << f.string();
  cmd << " 2>&1";
  const cfdtiles::testing::Outcome r = cfdtiles::testing::run_shell(cmd.str());
  report += r.out;
  return r.status;
}

class IsoCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    tmp_ = new testing::TempDir;
    testing::FieldCase c;
    c.area = {{1e7, 2e6, 0}, {1e7 + 64, 2e6 + 64, 64}};  // far from 0: float32 needs the translation
    c.max_lod = 3;
    c.p = [](const glm::dvec3& x) { return glm::length(x - glm::dvec3(1e7 + 30, 2e6 + 33, 31)); };
    c.q = [](const glm::dvec3& x) { return x.z; };
    testing::build_field(c, tmp_->path() / "ds");
  }
  static void TearDownTestSuite() { delete tmp_; }
  static fs::path ds() { return tmp_->path() / "ds"; }
  static int iso(std::vector<std::string> args, std::string& err) {
    args.insert(args.begin(), {"cfdtiles-preprocess", "isosurface"});
    return testing::run_program(args, err);
  }
  static inline testing::TempDir* tmp_ = nullptr;
};

TEST_F(IsoCli, WritesValidGltfWithTranslationAndColourRange) {
  std::string err;
  const fs::path out = tmp_->path() / "s.glb", empty = tmp_->path() / "empty.glb", plain = tmp_->path() / "plain.glb";
  ASSERT_EQ(iso({ds().string(), "--quantity", "p", "--value", "18", "--lod", "3", "--color-by", "q", "-o", out.string()}, err), 0) << err;
  ASSERT_EQ(iso({ds().string(), "--quantity", "U", "--value", "1e9", "--lod", "1", "-o", empty.string()}, err), 0) << err;
  ASSERT_EQ(iso({ds().string(), "--quantity=p", "--value=18", "--lod=3", "--threads=1", "--output", plain.string()}, err), 0) << err;
  const std::string glb = testing::read_file(out);
  const auto j = glb_json(glb);
  const auto& node = j["nodes"][0];
  EXPECT_EQ(node["translation"][0].get<double>(), 1e7 + 32);
  EXPECT_EQ(node["translation"][1].get<double>(), 2e6 + 32);
  EXPECT_EQ(node["extras"]["quantity"], "p");
  const auto& prim = j["meshes"][0]["primitives"][0];
  EXPECT_EQ(prim["extras"]["colorBy"], "q");
  const auto range = prim["extras"]["colorRange"];
  EXPECT_NEAR(range[0].get<double>(), 31 - 18, 1.0);
  EXPECT_NEAR(range[1].get<double>(), 31 + 18, 1.0);
  EXPECT_EQ(j["accessors"][prim["attributes"]["_VALUE"].get<int>()]["min"][0], range[0]);
  // Positions are small numbers around the translation.
  const auto& pos = j["accessors"][prim["attributes"]["POSITION"].get<int>()];
  EXPECT_LT(std::abs(pos["min"][0].get<double>()), 25);
  EXPECT_FALSE(glb_json(testing::read_file(empty)).contains("meshes"));
  // Without colours: the same positions, no _VALUE.
  EXPECT_FALSE(glb_json(testing::read_file(plain))["meshes"][0]["primitives"][0]["attributes"].contains("_VALUE"));

  std::string report;
  EXPECT_EQ(validate({out, empty, plain}, report), 0) << report;
  // The validator is not a rubber stamp: a file cut short and one with a wrong bound fail.
  const fs::path cut = tmp_->path() / "cut.glb", wrong = tmp_->path() / "wrong.glb";
  {
    std::ofstream(cut, std::ios::binary) << glb.substr(0, glb.size() - 8);
    std::string w = glb;
    const size_t at = w.find("\"min\":[");
    ASSERT_NE(at, std::string::npos);
    w[at + 7] = w[at + 7] == '-' ? '9' : '-';
    std::ofstream(wrong, std::ios::binary) << w;
  }
  for (const auto& f : {cut, wrong}) {
    report.clear();
    EXPECT_EQ(validate({f}, report), 1) << f << report;
  }
}

TEST_F(IsoCli, BadArgumentsAreRefusedNamingTheOption) {
  const std::string o = (tmp_->path() / "x.glb").string();
  struct Case {
    std::vector<std::string> args;
    int status;
    std::string says;
  };
  const Case cases[] = {
      {{ds().string(), "--value", "1", "--lod", "1", "-o", o}, 2, "--quantity"},
      {{ds().string(), "--quantity", "p", "--lod", "1", "-o", o}, 2, "--value"},
      {{ds().string(), "--quantity", "p", "--value", "x", "--lod", "1", "-o", o}, 2, "--value"},
      {{ds().string(), "--quantity", "p", "--value", "1", "--lod", "9", "-o", o}, 2, "--lod: 9 is outside 0..3"},
      {{ds().string(), "--quantity", "p", "--value", "1", "--lod", "1"}, 2, "-o"},
      {{ds().string(), "--quantity", "zz", "--value", "1", "--lod", "1", "-o", o}, 2, "--quantity: no quantity 'zz'"},
      {{ds().string(), "--quantity", "p", "--value", "1", "--lod", "1", "--time", "5", "-o", o}, 2, "--time: no time '5'"},
      {{ds().string(), "--quantity", "p", "--value", "1", "--lod", "1", "--bounds", "1,2,3", "-o", o}, 2, "--bounds"},
      {{ds().string(), "--quantity", "p", "--value", "1", "--lod", "1", "--color-by", "_flags", "-o", o}, 2, "--color-by"},
      {{ds().string(), "--quantity", "p", "--value", "18", "--lod", "3", "--max-triangles", "10", "-o", o}, 1, "--max-triangles"},
      {{(tmp_->path() / "nothing").string(), "--quantity", "p", "--value", "1", "--lod", "1", "-o", o}, 1, "manifest.json"},
  };
  for (const Case& c : cases) {
    std::string err;
    EXPECT_EQ(iso(c.args, err), c.status) << err;
    EXPECT_NE(err.find(c.says), std::string::npos) << err;
  }
  EXPECT_FALSE(fs::exists(o));
}

TEST(IsoRealData, WindAroundBuildingsMatchesVtkAndIsClosedInsideTheDomain) {
  const fs::path tar = fs::path(CFDTILES_TESTDATA) / "windAroundBuildings.tar.zst";
  if (!fs::exists(tar)) GTEST_SKIP() << "no test data at " << tar;
  testing::TempDir tmp;
  std::string err;
  ASSERT_EQ(testing::run_program({"/usr/bin/tar", "--zstd", "-xf", tar.string(), "-C", tmp.path().string()}, err), 0) << err;
  const fs::path ds = tmp.path() / "wind", glb = tmp.path() / "p.glb";
  ASSERT_EQ(testing::run_program({"cfdtiles-preprocess", "build", (tmp.path() / "windAroundBuildings").string(),
                                  ds.string(), "--region-size", "50", "--max-lod", "4", "--fields", "p,U", "--quiet"},
                                 err),
            0)
      << err;
  const auto d = testing::open_dataset(ds);
  ASSERT_TRUE(d.manifest.empty_regions.empty());
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(testing::run_program({"cfdtiles-preprocess", "isosurface", ds.string(), "--quantity", "p", "--value",
                                  "-25", "--lod", "4", "-o", glb.string()},
                                 err),
            0)
      << err;
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ExtractOptions o;
  o.threads = 2;
  const auto req = testing::resolved(d.manifest, "p", -25, 4);
  const ExtractResult r = extract(d.manifest, d.pack, req, o);
  ASSERT_EQ(r.status, ExtractStatus::ok);
  const testing::Topology t = testing::topology(r.mesh);
  const testing::Dense grid = testing::dense_samples(d, "p", 4);
  const testing::VtkSurface vtk = testing::vtk_surface(grid, -25, tmp.path());
  std::printf("windAroundBuildings p=-25 LoD 4: %zu triangles (VTK %lld), area %.6g m^2, VTK %.6g (%+.4f %%), "
              "%zu open edges, CLI %.3f s\n",
              r.mesh.triangle_count(), static_cast<long long>(vtk.triangles), t.area, vtk.area,
              100 * (t.area / vtk.area - 1), t.open_edges, seconds);
  ASSERT_GT(r.mesh.triangle_count(), 1000u);
  EXPECT_LT(std::abs(t.area / vtk.area - 1), 0.01);
  for (int k = 0; k < 6; ++k) EXPECT_NEAR(t.bounds[k], vtk.bounds[k], grid.spacing[k % 3]) << k;
  EXPECT_EQ(t.overused_edges, 0u);
  EXPECT_EQ(t.misoriented_edges, 0u);
  EXPECT_EQ(t.repeated_vertex, 0u);
  EXPECT_EQ(t.zero_area, 0u);
  for (const auto& e : t.open) {
    bool boundary = false;
    for (int k = 0; k < 2; ++k)
      for (int a = 0; a < 3; ++a) {
        const double x = e[static_cast<size_t>(3 * k + a)];
        const double last = grid.first[a] + static_cast<double>(grid.samples[a] - 1) * grid.spacing[a];
        if (std::abs(x - grid.first[a]) < 1e-3 || std::abs(x - last) < 1e-3) boundary = true;
      }
    EXPECT_TRUE(boundary) << e[0] << " " << e[1] << " " << e[2];
  }
  const fs::path out = glb;
  std::string report;
  EXPECT_EQ(validate({out}, report), 0) << report;
}

}  // namespace
}  // namespace cfdtiles::iso

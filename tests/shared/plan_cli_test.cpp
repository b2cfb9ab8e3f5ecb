// `cfdtiles-preprocess plan`, run as a program (the built binary in CFDTILES_BIN_DIR).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "subprocess.hpp"
#include "temp_dir.hpp"

namespace {

namespace fs = std::filesystem;

struct Result {
  int status = -1;
  std::string out;  // stdout and stderr
};

const fs::path kBinary = fs::path(CFDTILES_BIN_DIR) / "cfdtiles-preprocess";

Result run(const std::string& args, bool merge_stderr = true) {
  const cfdtiles::testing::Outcome o =
      cfdtiles::testing::run_shell(kBinary.string() + " " + args + (merge_stderr ? " 2>&1" : " 2>/dev/null"));
  return Result{o.status, o.out};
}

class PlanCli : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(kBinary)) GTEST_SKIP() << kBinary << " not built";
  }
};

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

TEST_F(PlanCli, ThesisStudyAreaAsJson) {
  const Result r =
      run("plan --bounds 0,0,0,4757.16,720.02,7048.26 --region-size 200 --max-lod 5 --halo 1 "
          "--fields-components 4 --json",
          false);
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["dims"], nlohmann::json::array({24, 4, 35}));
  EXPECT_EQ(j["regions"], 3360);
  EXPECT_NEAR(j["region_size"][0].get<double>(), 198.215, 1e-9);
  ASSERT_EQ(j["lods"].size(), 6u);
  const auto& lod5 = j["lods"][5];
  EXPECT_EQ(lod5["edge"], 34);
  EXPECT_EQ(lod5["voxels"], 34 * 34 * 34);
  EXPECT_EQ(lod5["value_bytes_per_tile"], 34 * 34 * 34 * 4 * 4);
  EXPECT_EQ(lod5["flags_bytes_per_tile"], 34 * 34 * 34);
  EXPECT_EQ(lod5["tiles"], 3360);
  EXPECT_EQ(lod5["total_bytes"], uint64_t{34 * 34 * 34} * 17 * 3360);
  uint64_t total = 0;
  for (const auto& l : j["lods"]) total += l["total_bytes"].get<uint64_t>();
  EXPECT_EQ(j["total_bytes"], total);
}

TEST_F(PlanCli, TextReportWithoutHalo) {
  const Result r = run("plan --bounds=0,0,0,4757.16,720.02,7048.26 --region-size 400 --max-lod 2 --halo 0");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_TRUE(contains(r.out, "12 x 2 x 18 = 432 regions")) << r.out;
  EXPECT_TRUE(contains(r.out, "actual 396.43 x 360.01 x 391.57")) << r.out;
  // LoD 2 without halo: edge 4, 64 voxels, 256 B of float32 per tile.
  EXPECT_TRUE(contains(r.out, "  2      4           64            256")) << r.out;
}

TEST_F(PlanCli, FlatStudyAreaHasOneLayer) {
  const Result r = run("plan --bounds 0,0,0.5,10,4,0.5 --region-size 2 --json", false);
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["dims"], nlohmann::json::array({5, 2, 1}));
  EXPECT_EQ(j["region_size"][2], 0.0);
}

TEST_F(PlanCli, UsageErrorsExitWith2AndSayWhy) {
  struct Case {
    const char* args;
    const char* message;
  } cases[] = {
      {"plan --region-size 5", "give either CASE or --bounds"},
      {"plan --bounds 0,0,0,1,1,1", "--region-size is required"},
      {"plan --bounds 0,0,0,1,1 --region-size 1", "expected 6 numbers"},
      {"plan --bounds 0,0,0,1,x,1 --region-size 1", "'x' is not a finite number"},
      {"plan --bounds 0,0,0,1,1,1 --region-size 0", "positive"},
      {"plan --bounds 0,0,0,1000,1000,1000 --region-size 1", "past the cap of 1000000 regions"},
      {"plan --bounds 0,0,0,1,1,1 --region-size 1 --max-lod 10", "past the cap of 9"},
      {"plan --bounds 0,0,0,1,1,1 --region-size 1 --halo 2", "expected 0 or 1"},
      {"plan --bounds 0,0,0,1,1,1 --region-size 1 --fields-components 0", "--fields-components"},
      {"plan --bounds 5,0,0,1,1,1 --region-size 1", "min > max"},
      {"plan --bounds 0,0,0,1,1,1 --region-size 1 --colour red", "unknown option --colour"},
  };
  for (const auto& c : cases) {
    const Result r = run(c.args);
    EXPECT_EQ(r.status, 2) << c.args << "\n" << r.out;
    EXPECT_TRUE(contains(r.out, c.message)) << c.args << "\n" << r.out;
  }
}

TEST_F(PlanCli, MissingCaseIsAnError) {
  const Result r = run("plan /nonexistent/case --region-size 1");
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_TRUE(contains(r.out, "/nonexistent/case")) << r.out;
}

// The CASE form against a real OpenFOAM case (skipped without the test data).
TEST_F(PlanCli, BoundsFromARealCase) {
  const fs::path archive = fs::path(CFDTILES_TESTDATA) / "pitzDaily.tar.zst";
  if (!fs::exists(archive)) GTEST_SKIP() << archive << " absent";
  cfdtiles::test::TempDir tmp("plan");
  const std::string untar = "tar --zstd -xf " + archive.string() + " -C " + tmp.path().string();
  ASSERT_EQ(cfdtiles::testing::run_shell(untar).status, 0);
  fs::path case_dir;
  for (const auto& e : fs::recursive_directory_iterator(tmp.path()))
    if (e.path().filename() == "polyMesh") case_dir = e.path().parent_path().parent_path();
  ASSERT_FALSE(case_dir.empty()) << "no constant/polyMesh in " << archive;
  const Result r = run("plan " + case_dir.string() + " --region-size 0.02 --max-lod 3 --json", false);
  if (r.status == 1 && contains(run("plan " + case_dir.string() + " --region-size 0.02").out, "without the OpenFOAM"))
    GTEST_SKIP() << "built without cfdtiles_foam";
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  // pitzDaily's blockMeshDict spans x -20.6..290 mm, y -25.4..25.4 mm, z -0.5..0.5 mm.
  EXPECT_NEAR(j["bounds"]["min"][0].get<double>(), -0.0206, 1e-9);
  EXPECT_NEAR(j["bounds"]["max"][0].get<double>(), 0.29, 1e-9);
  EXPECT_NEAR(j["bounds"]["max"][1].get<double>(), 0.0254, 1e-9);
  EXPECT_NEAR(j["bounds"]["max"][2].get<double>(), 0.0005, 1e-9);
  EXPECT_EQ(j["dims"], nlohmann::json::array({16, 3, 1}));
}

}  // namespace

TEST_F(PlanCli, BothOptionSpellingsGiveTheSamePlanAndHelpListsTheOptions) {
  const Result a = run("plan --bounds 0,0,0,10,10,10 --region-size 5 --json", false);
  const Result b = run("plan --bounds=0,0,0,10,10,10 --region-size=5 --json", false);
  ASSERT_EQ(a.status, 0) << a.out;
  EXPECT_EQ(a.out, b.out);
  const Result help = run("plan --help");
  EXPECT_EQ(help.status, 0) << help.out;
  for (const char* option : {"--bounds B", "--region-size M", "--max-lod L", "--halo H", "--json"})
    EXPECT_TRUE(contains(help.out, option)) << option << "\n" << help.out;
}

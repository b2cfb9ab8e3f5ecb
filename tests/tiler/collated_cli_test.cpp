// Collated cases made by Debian's OpenFOAM in the test (skipped when it is not installed): the
// lid-driven cavity run by icoFoam, decomposed by `decomposePar -fileHandler collated` (method
// hierarchical) into processors4/, builds to the same tiles.pack and tiles.idx, byte for byte,
// as the reconstructed case, with binary and with ASCII files, also in the processors4_0-1/ and
// processors4_2-3/ folders of I/O ranks 0 and 2 (-ioRanks); so does the real
// windAroundBuildings (when ../shared/testdata is there); inspect reads it; a damaged container
// fails the build naming the file and leaves no dataset. Derived quantities (gradients across
// the processor patches) equal those of the same decomposition uncollated.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "cavity_case.hpp"
#include "run_program.hpp"

namespace cfdtiles::build {
namespace {
namespace fs = std::filesystem;

const std::vector<std::string> kShape{"--times", "all", "--region-size", "0.05", "--max-lod", "3"};

class Collated : public ::testing::Test {
 protected:
  // The cavity run to 0.02 s in `format`, and a copy of it decomposed into processors4/.
  void make(const std::string& format) {
    whole = tmp.path() / ("whole-" + format);
    collated = tmp.path() / ("collated-" + format);
    ASSERT_EQ(testing::run_cavity(whole, "0.02", format), "");
    fs::copy(whole, collated, fs::copy_options::recursive);
    ASSERT_EQ(testing::decompose_hierarchical(collated, 4, true), "");
    ASSERT_TRUE(fs::is_regular_file(collated / "processors4" / "constant" / "polyMesh" / "faces"));
    ASSERT_FALSE(fs::exists(collated / "processor0"));
  }
  Outcome build(const fs::path& c, const fs::path& out) {
    std::vector<std::string> args{"cfdtiles-preprocess", "build", c.string(), out.string(), "--quiet"};
    args.insert(args.end(), kShape.begin(), kShape.end());
    return run(args, tmp.path());
  }
  void expect_same_tiles(const std::string& format) { expect_same_tiles(format, collated); }
  void expect_same_tiles(const std::string& format, const fs::path& pieces) {
    const fs::path a = tmp.path() / ("from-whole-" + format), b = tmp.path() / ("from-" + pieces.filename().string());
    fs::remove_all(a);
    Outcome r = build(whole, a);
    ASSERT_EQ(r.status, 0) << r.err;
    r = build(pieces, b);
    ASSERT_EQ(r.status, 0) << r.err;
    for (const char* f : {"tiles.pack", "tiles.idx"}) {
      const std::string x = testing::read_file(a / f), y = testing::read_file(b / f);
      EXPECT_GT(x.size(), 0u);
      EXPECT_TRUE(x == y) << f << " differs: " << x.size() << " B from the reconstructed case, " << y.size()
                          << " B from the collated one";
    }
    const auto m = nlohmann::json::parse(testing::read_file(b / "manifest.json"));
    EXPECT_TRUE(m["source"]["decomposed"].get<bool>()) << m["source"].dump();
  }
  testing::TempDir tmp;
  fs::path whole, collated;
};

#define REQUIRE_OPENFOAM() \
  if (!testing::have_openfoam()) GTEST_SKIP() << "Debian's OpenFOAM is not installed"

TEST_F(Collated, BinaryBuildsTheTilesOfTheReconstructedCase) {
  REQUIRE_OPENFOAM();
  make("binary");
  expect_same_tiles("binary");
  const Outcome i = run({"cfdtiles-preprocess", "inspect", collated.string(), "--json"}, tmp.path());
  ASSERT_EQ(i.status, 0) << i.err;
  const auto j = nlohmann::json::parse(i.out);
  EXPECT_TRUE(j["collated"].get<bool>());
  EXPECT_EQ(j["pieces"].get<int>(), 4);
  EXPECT_EQ(j["cells"].get<int>(), 1000);
  EXPECT_EQ(j["format"].get<std::string>(), "binary");
  const Outcome t = run({"cfdtiles-preprocess", "inspect", collated.string()}, tmp.path());
  ASSERT_EQ(t.status, 0) << t.err;
  EXPECT_NE(t.out.find("collated, 4 processors"), std::string::npos) << t.out;
}

TEST_F(Collated, AsciiBuildsTheTilesOfTheReconstructedCase) {
  REQUIRE_OPENFOAM();
  make("ascii");
  expect_same_tiles("ascii");
  const Outcome i = run({"cfdtiles-preprocess", "inspect", collated.string(), "--json"}, tmp.path());
  ASSERT_EQ(i.status, 0) << i.err;
  EXPECT_EQ(nlohmann::json::parse(i.out)["format"].get<std::string>(), "ascii");
}

TEST_F(Collated, IoRankGroupFoldersBuildTheTilesOfTheReconstructedCase) {
  REQUIRE_OPENFOAM();
  make("binary");
  const fs::path grouped = tmp.path() / "grouped";
  fs::copy(whole, grouped, fs::copy_options::recursive);
  ASSERT_EQ(testing::decompose_hierarchical(grouped, 4, true, "(0 2)"), "");
  ASSERT_TRUE(fs::is_directory(grouped / "processors4_0-1"));
  ASSERT_TRUE(fs::is_directory(grouped / "processors4_2-3"));
  expect_same_tiles("binary", grouped);
}

TEST_F(Collated, DerivedQuantitiesEqualTheUncollatedDecomposition) {
  REQUIRE_OPENFOAM();
  make("binary");
  const fs::path uncollated = tmp.path() / "uncollated";
  fs::copy(whole, uncollated, fs::copy_options::recursive);
  ASSERT_EQ(testing::decompose_hierarchical(uncollated, 4, false), "");
  ASSERT_TRUE(fs::is_directory(uncollated / "processor3"));
  const fs::path a = tmp.path() / "q-uncollated", b = tmp.path() / "q-collated";
  for (const auto& [from, to] : {std::pair{uncollated, a}, std::pair{collated, b}}) {
    std::vector<std::string> args{
        "cfdtiles-preprocess",       "build", from.string(), to.string(), "--quiet", "--fields",
        "Q,vorticity,grad(p),mag(U)"};
    args.insert(args.end(), kShape.begin(), kShape.end());
    const Outcome r = run(args, tmp.path());
    ASSERT_EQ(r.status, 0) << r.err;
  }
  for (const char* f : {"tiles.pack", "tiles.idx"})
    EXPECT_TRUE(testing::read_file(a / f) == testing::read_file(b / f)) << f << " differs";
}

TEST_F(Collated, RealCaseBuildsTheTilesOfTheReconstructedCase) {
  REQUIRE_OPENFOAM();
  const fs::path archive = fs::path(CFDTILES_TESTDATA) / "windAroundBuildings.tar.zst";
  if (!fs::exists(archive)) GTEST_SKIP() << archive << " is not there";
  ASSERT_EQ(run({"/usr/bin/tar", "--zstd", "-xf", archive.string(), "-C", tmp.path().string()}, tmp.path()).status, 0);
  whole = tmp.path() / "windAroundBuildings";
  collated = tmp.path() / "collated";
  fs::copy(whole, collated, fs::copy_options::recursive);
  ASSERT_EQ(testing::decompose_hierarchical(collated, 4, true), "");
  const fs::path a = tmp.path() / "from-whole", b = tmp.path() / "from-collated";
  const std::vector<std::string> shape{"--region-size", "50", "--max-lod", "4", "--fields", "p,U,k", "--quiet"};
  for (const auto& [from, to] : {std::pair{whole, a}, std::pair{collated, b}}) {
    std::vector<std::string> args{"cfdtiles-preprocess", "build", from.string(), to.string()};
    args.insert(args.end(), shape.begin(), shape.end());
    const Outcome r = run(args, tmp.path());
    ASSERT_EQ(r.status, 0) << r.err;
  }
  for (const char* f : {"tiles.pack", "tiles.idx"})
    EXPECT_TRUE(testing::read_file(a / f) == testing::read_file(b / f)) << f << " differs";
}

TEST_F(Collated, DamagedContainerFailsTheBuildNamingTheFile) {
  REQUIRE_OPENFOAM();
  make("binary");
  const fs::path u = collated / "processors4" / "0.02" / "U";
  const std::string good = testing::read_file(u);
  fs::resize_file(u, good.size() * 2 / 3);  // cut inside a later processor's block
  const fs::path out = tmp.path() / "damaged";
  const Outcome r = build(collated, out);
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find(u.string()), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("truncated"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(testing::count_prefixed(tmp.path(), "damaged.tmp"), 0);
}

}  // namespace
}  // namespace cfdtiles::build

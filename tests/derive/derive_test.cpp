// Q, vorticity and grad(NAME) computed on the mesh against OpenFOAM's own postProcess -func,
// cell by cell: generated cases (graded, with buildings and split cells, every boundary kind,
// decomposed, far from the origin) and, when ../shared/testdata is there, the real cases.
// Skipped without Debian's OpenFOAM.
#include <gtest/gtest.h>

#include <fstream>
#include <iostream>
#include <sstream>

#include "../shared/temp_dir.hpp"
#include "cfdtiles/foam/case.hpp"
#include "cfdtiles/foam/quantities.hpp"
#include "openfoam_reference.hpp"

namespace cfdtiles::test {
namespace {
namespace fs = std::filesystem;

constexpr double kTolerance = 1e-9;  // of max|reference|, every cell

std::string slurp(const fs::path& f) {
  std::ifstream in(f);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void synth(const fs::path& dir, const std::string& extra) {
  const std::string cmd = std::string(CFDTILES_BIN_DIR) + "/cfdtiles-synth '" + dir.string() +
                          "' --cells 14,12,8 --buildings 2 --refine-box auto --grading 2,1.5,3 " + extra;
  ASSERT_EQ(shell(cmd, dir.string() + ".log"), 0) << slurp(dir.string() + ".log");
}

// Boundary kinds the derivation reads (a written value, the owner's value, its tangential part,
// zero) on the synthetic case's p and U, which synth writes as zeroGradient everywhere.
void vary_boundaries(const fs::path& dir) {
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if ((name != "U" && name != "p") || e.path().parent_path().filename() != "1") continue;
    std::string text = slurp(e.path());
    auto set = [&](const std::string& patch, const std::string& body) {
      const std::string key = "    " + patch + "\n    {\n        type            zeroGradient;\n    }";
      const size_t at = text.find(key);
      if (at != std::string::npos) text.replace(at, key.size(), "    " + patch + "\n    {\n" + body + "    }");
    };
    if (name == "U") {
      set("inlet", "        type fixedValue;\n        value uniform (10 0.5 -0.25);\n");
      set("ground", "        type noSlip;\n");
      set("sides", "        type slip;\n");
      set("top", "        type inletOutlet;\n        inletValue uniform (0 0 0);\n        value uniform (3 1 2);\n");
    } else {
      set("outlet", "        type fixedValue;\n        value uniform 0.25;\n");
    }
    std::ofstream(e.path()) << text;
  }
}

void set_grad_schemes(const fs::path& dir, const std::string& entries) {
  std::ofstream(dir / "system" / "fvSchemes", std::ios::app) << "\ngradSchemes\n{\n" << entries << "\n}\n";
}

struct Compared {
  double q = 0, w = 0, g = 0;
};

// Q, vorticity and grad(p) against OpenFOAM at time 1.
Compared compare(const fs::path& dir, const fs::path& work, const foam::DeriveOptions& opt = {}) {
  const auto ref = openfoam_fields(dir, work, "1", {"Q", "vorticity", "grad(p)"}, {"Q", "vorticity", "grad(p)"});
  const auto ours = our_fields(dir, "1", {"Q", "vorticity", "grad(p)"}, opt);
  const Compared c{relative_max_error(ours[0], ref[0]), relative_max_error(ours[1], ref[1]),
                   relative_max_error(ours[2], ref[2])};
  std::cout << dir.filename().string() << ": Q " << c.q << " of max|Q|, vorticity " << c.w << " of max|w|, grad(p) "
            << c.g << " of max|grad(p)|\n";
  return c;
}

#define NEED_OPENFOAM() \
  if (!have_postprocess()) GTEST_SKIP() << "Debian's OpenFOAM (postProcess, mpirun) is not installed"

TEST(Derive, GeneratedCaseMatchesPostProcess) {
  NEED_OPENFOAM();
  TempDir t("derive");
  const fs::path dir = t.path() / "case";
  synth(dir, "--format ascii");
  vary_boundaries(dir);
  const Compared c = compare(dir, t.path());
  EXPECT_LT(c.q, kTolerance);
  EXPECT_LT(c.w, kTolerance);
  EXPECT_LT(c.g, kTolerance);
}

TEST(Derive, CellLimitedSchemeMatchesPostProcess) {
  NEED_OPENFOAM();
  TempDir t("derive");
  const fs::path dir = t.path() / "case";
  synth(dir, "--format binary");
  vary_boundaries(dir);
  // As windAroundBuildings writes it: a macro naming the limited scheme.
  set_grad_schemes(dir, "    limited cellLimited Gauss linear 1;\n    default Gauss linear;\n"
                        "    grad(U) $limited;\n    grad(p) cellLimited Gauss linear 0.5;");
  const Compared c = compare(dir, t.path());
  EXPECT_LT(c.q, kTolerance);
  EXPECT_LT(c.w, kTolerance);
  EXPECT_LT(c.g, kTolerance);
  // The limiter changes the result (else this test could not tell).
  const auto plain = our_fields(dir, "1", {"Q"}, {}, "Gauss linear");
  const auto limited = our_fields(dir, "1", {"Q"});
  EXPECT_GT(relative_max_error(plain[0], limited[0]), 1e-3);
}

TEST(Derive, FarFromTheOriginMatchesPostProcess) {
  NEED_OPENFOAM();
  TempDir t("derive");
  const fs::path dir = t.path() / "case";
  synth(dir, "--format binary --offset 1e7,1e7,0");
  vary_boundaries(dir);
  const Compared c = compare(dir, t.path());
  EXPECT_LT(c.q, kTolerance);
  EXPECT_LT(c.w, kTolerance);
  EXPECT_LT(c.g, kTolerance);
}

TEST(Derive, DecomposedCaseMatchesParallelPostProcess) {
  NEED_OPENFOAM();
  TempDir t("derive");
  const fs::path dir = t.path() / "case";
  synth(dir, "--format binary --decompose 3");
  vary_boundaries(dir);
  set_grad_schemes(dir, "    default Gauss linear;\n    grad(U) cellLimited Gauss linear 1;");
  const Compared c = compare(dir, t.path());
  EXPECT_LT(c.q, kTolerance);
  EXPECT_LT(c.w, kTolerance);
  EXPECT_LT(c.g, kTolerance);
}

// Same bits whatever the strategy, the thread count or the memory budget (down to one where
// the rows are spilled to a file).
TEST(Derive, IndependentOfStrategyThreadsAndBudget) {
  TempDir t("derive");
  const fs::path dir = t.path() / "case";
  synth(dir, "--format binary");
  set_grad_schemes(dir, "    default cellLimited Gauss linear 1;");
  const std::vector<std::string> names{"Q", "vorticity", "grad(p)"};
  foam::DeriveOptions base;
  base.threads = 1;
  base.temp_dir = t.path();
  const auto reference = our_fields(dir, "1", names, base);
  using S = foam::DeriveOptions::Strategy;
  // The window needs its span of rows in memory, so it is forced only with room for it.
  const std::pair<S, uint64_t> runs[] = {
      {S::window, uint64_t{256} << 20}, {S::table, uint64_t{256} << 20}, {S::table, uint64_t{1} << 20},
      {S::automatic, uint64_t{1} << 20}};
  for (const auto& [s, budget] : runs)
    for (unsigned threads : {1u, 2u, 5u}) {
        foam::DeriveOptions o = base;
        o.strategy = s;
        o.threads = threads;
        o.memory_budget = budget;
        const auto v = our_fields(dir, "1", names, o);
        for (size_t i = 0; i < names.size(); ++i)
          EXPECT_EQ(v[i], reference[i]) << names[i] << " strategy " << int(s) << " threads " << threads
                                        << " budget " << budget;
      }
}

TEST(Derive, UnsupportedSchemeIsRefusedByNameUnlessReplaced) {
  TempDir t("derive");
  const fs::path dir = t.path() / "case";
  synth(dir, "--format ascii");
  set_grad_schemes(dir, "    default leastSquares;");
  const foam::Case c = foam::Case::open(dir);
  try {
    foam::Quantities q(c, "1", {"Q"}, {});
    FAIL() << "leastSquares accepted";
  } catch (const foam::FoamError& e) {
    EXPECT_NE(std::string(e.what()).find("leastSquares"), std::string::npos) << e.what();
  }
  foam::QuantityOptions qo;
  qo.grad_scheme = "Gauss linear";
  foam::Quantities q(c, "1", {"Q"}, qo);
  EXPECT_EQ(q.defs().at(0).scheme, "Gauss linear");
}

// The real cases (../shared/testdata), unpacked by the test.
fs::path unpack(const std::string& name, const fs::path& into) {
  const fs::path archive = fs::path(CFDTILES_TESTDATA) / (name + ".tar.zst");
  if (!fs::exists(archive)) return {};
  fs::create_directories(into);
  if (shell("tar --zstd -xf '" + archive.string() + "' -C '" + into.string() + "'", into / "tar.log") != 0) return {};
  for (const auto& e : fs::directory_iterator(into))
    if (e.is_directory()) return e.path();
  return {};
}

void real_case(const std::string& name) {
  TempDir t("derive-real");
  const fs::path dir = unpack(name, t.path() / "data");
  if (dir.empty()) GTEST_SKIP() << name << ".tar.zst is not in " << CFDTILES_TESTDATA;
  const foam::Case c = foam::Case::open(dir);
  const std::string time = c.times().back();
  const auto ref = openfoam_fields(dir, t.path(), time, {"Q", "vorticity"}, {"Q", "vorticity"});
  const auto ours = our_fields(dir, time, {"Q", "vorticity"});
  EXPECT_LT(relative_max_error(ours[0], ref[0]), kTolerance) << name;
  EXPECT_LT(relative_max_error(ours[1], ref[1]), kTolerance) << name;
  std::cout << name << " time " << time << ": Q " << relative_max_error(ours[0], ref[0]) << " of max|Q| "
            << max_abs(ref[0]) << ", vorticity " << relative_max_error(ours[1], ref[1]) << " of max|w| "
            << max_abs(ref[1]) << "\n";
}

TEST(DeriveReal, PitzDaily) {
  NEED_OPENFOAM();
  real_case("pitzDaily");
}
TEST(DeriveReal, WindAroundBuildings) {
  NEED_OPENFOAM();
  real_case("windAroundBuildings");
}
TEST(DeriveReal, WindAroundBuildingsDecomposed) {
  NEED_OPENFOAM();
  real_case("windAroundBuildings-decomposed");
}

}  // namespace
}  // namespace cfdtiles::test

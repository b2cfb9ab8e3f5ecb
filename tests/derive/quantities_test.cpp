// Quantity names on every field class: components and magnitudes of vectors and tensors,
// point and surface fields refused naming their class, #codeStream fields listed as not
// readable (and refused only when asked for), macros and #include in field files, and a
// decomposed case inspected as the whole mesh. Cases from cfdtiles-synth, fields written here.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "../shared/temp_dir.hpp"
#include "cfdtiles/foam/case.hpp"
#include "cfdtiles/foam/quantities.hpp"
#include "openfoam_reference.hpp"

namespace cfdtiles::test {
namespace {
namespace fs = std::filesystem;

std::string slurp(const fs::path& f) {
  std::ifstream in(f);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

fs::path synth(const TempDir& t, const std::string& extra = "") {
  const fs::path dir = t.path() / "case";
  const std::string cmd = std::string(CFDTILES_BIN_DIR) + "/cfdtiles-synth '" + dir.string() +
                          "' --cells 6,5,4 --buildings 1 --refine-box auto --format ascii " + extra;
  EXPECT_EQ(shell(cmd, t.path() / "synth.log"), 0) << slurp(t.path() / "synth.log");
  return dir;
}

std::string header(const std::string& cls, const std::string& object) {
  return "FoamFile\n{\n    version 2.0;\n    format ascii;\n    class " + cls + ";\n    object " + object + ";\n}\n";
}

// A uniform field of `cls` on every patch of the synthetic case (a pattern entry).
void write_uniform(const fs::path& dir, const std::string& cls, const std::string& name, const std::string& value) {
  std::ofstream(dir / "1" / name) << header(cls, name) << "dimensions [0 1 -1 0 0 0 0];\ninternalField uniform "
                                  << value << ";\nboundaryField\n{\n    \".*\"\n    {\n        type fixedValue;\n"
                                  << "        value uniform " << value << ";\n    }\n}\n";
}

std::vector<double> values(const fs::path& dir, const std::string& name) {
  return our_fields(dir, "1", {name}).at(0);
}

std::string error_of(const fs::path& dir, const std::string& name) {
  const foam::Case c = foam::Case::open(dir);
  try {
    foam::Quantities q(c, "1", {name}, {});
    return "";
  } catch (const foam::FoamError& e) {
    return e.what();
  }
}

TEST(Quantities, VectorComponentsAndMagnitude) {
  TempDir t("quantities");
  const fs::path dir = synth(t);
  const auto u = values(dir, "U");
  const auto ux = values(dir, "U.x"), uz = values(dir, "U.z"), mag = values(dir, "mag(U)");
  ASSERT_EQ(u.size(), 3 * ux.size());
  ASSERT_EQ(mag.size(), ux.size());
  for (size_t i = 0; i < ux.size(); ++i) {
    EXPECT_EQ(ux[i], u[3 * i]);
    EXPECT_EQ(uz[i], u[3 * i + 2]);
    EXPECT_DOUBLE_EQ(mag[i], std::sqrt(u[3 * i] * u[3 * i] + u[3 * i + 1] * u[3 * i + 1] + u[3 * i + 2] * u[3 * i + 2]));
  }
}

TEST(Quantities, TensorComponentsAndMagnitudes) {
  TempDir t("quantities");
  const fs::path dir = synth(t);
  write_uniform(dir, "volTensorField", "T", "(1 2 3 4 5 6 7 8 9)");
  write_uniform(dir, "volSymmTensorField", "R", "(1 2 3 4 5 6)");
  write_uniform(dir, "volSphericalTensorField", "I", "(7)");
  EXPECT_EQ(values(dir, "T.yx").at(0), 4);
  EXPECT_EQ(values(dir, "T.zy").at(0), 8);
  EXPECT_DOUBLE_EQ(values(dir, "mag(T)").at(0), std::sqrt(285.0));
  EXPECT_EQ(values(dir, "R.xy").at(0), 2);
  EXPECT_EQ(values(dir, "R.zz").at(0), 6);
  // OpenFOAM's mag of a symmTensor counts the off-diagonal components twice.
  EXPECT_DOUBLE_EQ(values(dir, "mag(R)").at(0), std::sqrt(1 + 2 * 4 + 2 * 9 + 16 + 2 * 25 + 36.0));
  EXPECT_EQ(values(dir, "I.ii").at(0), 7);
  // A tensor itself is not a dataset quantity, nor a component a type does not have.
  EXPECT_NE(error_of(dir, "T").find("T"), std::string::npos);
  EXPECT_NE(error_of(dir, "R.yx"), "");
  EXPECT_NE(error_of(dir, "U.w"), "");
}

TEST(Quantities, DerivedComponentsAndMagnitudes) {
  TempDir t("quantities");
  const fs::path dir = synth(t);
  const auto all = our_fields(dir, "1", {"vorticity", "vorticity.z", "mag(vorticity)", "grad(p)", "grad(p).y"});
  ASSERT_EQ(all[0].size(), 3 * all[1].size());
  ASSERT_EQ(all[3].size(), 3 * all[1].size());
  for (size_t i = 0; i < all[1].size(); ++i) {
    EXPECT_EQ(all[1][i], all[0][3 * i + 2]);
    const double* w = &all[0][3 * i];
    EXPECT_DOUBLE_EQ(all[2][i], std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]));
    EXPECT_EQ(all[4][i], all[3][3 * i + 1]);
  }
  // A tensor is built as a component or a magnitude; both are computed.
  EXPECT_NE(error_of(dir, "grad(U)").find("grad(U).xy"), std::string::npos) << error_of(dir, "grad(U)");
  const auto g = our_fields(dir, "1", {"grad(U).xy", "mag(grad(U))"});
  EXPECT_EQ(g[0].size(), all[1].size());
  EXPECT_GT(max_abs(g[1]), 0);
  EXPECT_NE(error_of(dir, "grad(nope)").find("nope"), std::string::npos);
}

TEST(Quantities, PointAndSurfaceFieldsRefusedNamingTheClass) {
  TempDir t("quantities");
  const fs::path dir = synth(t);
  std::ofstream(dir / "1" / "pointP") << header("pointScalarField", "pointP")
                                      << "dimensions [0 0 0 0 0 0 0];\ninternalField uniform 1;\nboundaryField {}\n";
  std::ofstream(dir / "1" / "phi") << header("surfaceScalarField", "phi")
                                   << "dimensions [0 3 -1 0 0 0 0];\ninternalField uniform 0;\nboundaryField {}\n";
  EXPECT_NE(error_of(dir, "pointP").find("pointScalarField"), std::string::npos) << error_of(dir, "pointP");
  EXPECT_NE(error_of(dir, "phi").find("surfaceScalarField"), std::string::npos) << error_of(dir, "phi");
  EXPECT_NE(error_of(dir, "grad(phi)").find("surfaceScalarField"), std::string::npos) << error_of(dir, "grad(phi)");
}

TEST(Quantities, CodeStreamFieldListedAndRefusedOnlyWhenAsked) {
  TempDir t("quantities");
  const fs::path dir = synth(t);
  std::ofstream(dir / "1" / "T") << header("volScalarField", "T")
                                 << "dimensions [0 0 0 1 0 0 0];\ninternalField #codeStream\n{\n"
                                 << "    codeInclude #{ #include \"fvCFD.H\" #};\n"
                                 << "    code #{ const IOdictionary& d = static_cast<const IOdictionary&>(dict);\n"
                                 << "        scalarField T(1, 300.0); T.writeEntry(\"\", os); #};\n};\n"
                                 << "boundaryField\n{\n    \".*\"\n    {\n        type zeroGradient;\n    }\n}\n";
  const foam::Case c = foam::Case::open(dir);
  bool listed = false;
  for (const foam::FieldInfo& f : c.fields("1"))
    if (f.name == "T") {
      listed = true;
      EXPECT_FALSE(f.readable());
      EXPECT_NE(f.unreadable.find("needs OpenFOAM to evaluate"), std::string::npos) << f.unreadable;
    }
  EXPECT_TRUE(listed);
  // The other fields still read, also when every field is asked for.
  EXPECT_FALSE(values(dir, "p").empty());
  foam::Quantities every(c, "1", {}, {});
  EXPECT_EQ(every.defs().size(), 2u);
  EXPECT_NE(error_of(dir, "T").find("needs OpenFOAM to evaluate"), std::string::npos) << error_of(dir, "T");
  // The CLI: inspect lists it, build refuses it by name and builds without it.
  const std::string bin = std::string(CFDTILES_BIN_DIR) + "/cfdtiles-preprocess ";
  EXPECT_EQ(shell(bin + "inspect '" + dir.string() + "'", t.path() / "inspect.log"), 0);
  EXPECT_NE(slurp(t.path() / "inspect.log").find("needs OpenFOAM to evaluate"), std::string::npos)
      << slurp(t.path() / "inspect.log");
  const std::string build = bin + "build '" + dir.string() + "' '" + (t.path() / "out").string() + "' --region-size 100 --max-lod 1 --quiet --fields ";
  EXPECT_NE(shell(build + "p,T", t.path() / "build.log"), 0);
  EXPECT_NE(slurp(t.path() / "build.log").find("T"), std::string::npos);
  EXPECT_EQ(shell(build + "p,Q --force", t.path() / "build.log"), 0) << slurp(t.path() / "build.log");
}

TEST(Quantities, MacrosAndIncludesInFieldFiles) {
  TempDir t("quantities");
  const fs::path dir = synth(t);
  std::ofstream(dir / "1" / "initialConditions") << "level { inner 2.5; }\nflowVelocity (1 2 3);\n";
  std::ofstream(dir / "1" / "s") << header("volScalarField", "s") << "#include \"initialConditions\"\n"
                                 << "dimensions [0 0 0 0 0 0 0];\ninternalField uniform $level.inner;\n"
                                 << "boundaryField\n{\n    \".*\"\n    {\n        type fixedValue;\n"
                                 << "        value $internalField;\n    }\n}\n";
  std::ofstream(dir / "1" / "v") << header("volVectorField", "v") << "#include \"initialConditions\"\n"
                                 << "dimensions [0 1 -1 0 0 0 0];\ninternalField uniform $flowVelocity;\n"
                                 << "boundaryField\n{\n    \".*\"\n    {\n        type zeroGradient;\n    }\n}\n";
  for (double x : values(dir, "s")) ASSERT_EQ(x, 2.5);
  const auto v = values(dir, "v.y");
  ASSERT_FALSE(v.empty());
  for (double x : v) ASSERT_EQ(x, 2);
  // A uniform field's gradient is zero, its boundary values coming from the macro.
  for (double x : values(dir, "grad(s)")) ASSERT_EQ(x, 0);
}

TEST(Quantities, DecomposedInspectCountsTheWholeMeshOnce) {
  TempDir a("quantities"), b("quantities");
  const fs::path whole = synth(a), split = synth(b, "--decompose 3");
  const std::string bin = std::string(CFDTILES_BIN_DIR) + "/cfdtiles-preprocess inspect '";
  ASSERT_EQ(shell(bin + whole.string() + "'", a.path() / "inspect.log"), 0);
  ASSERT_EQ(shell(bin + split.string() + "'", b.path() / "inspect.log"), 0);
  auto mesh_line = [](const std::string& text) {
    const size_t at = text.find("\nmesh ");
    return text.substr(at, text.find('\n', at + 1) - at);
  };
  const std::string x = slurp(a.path() / "inspect.log"), y = slurp(b.path() / "inspect.log");
  EXPECT_EQ(mesh_line(x), mesh_line(y));
  EXPECT_NE(y.find("(processor patches: "), std::string::npos) << y;
  const foam::Case cw = foam::Case::open(whole), cs = foam::Case::open(split);
  const foam::MeshInfo mw = cw.whole_mesh().mesh, ms = cs.whole_mesh().mesh;
  EXPECT_EQ(mw.n_cells, ms.n_cells);
  EXPECT_EQ(mw.n_points, ms.n_points);
  EXPECT_EQ(mw.n_faces, ms.n_faces);
  EXPECT_EQ(mw.n_internal_faces, ms.n_internal_faces);
  EXPECT_GT(cs.whole_mesh().shared_faces, 0);
}

}  // namespace
}  // namespace cfdtiles::test

namespace cfdtiles::test {
namespace {

// A time series of derived quantities: the later times reuse the first one's centres and
// volumes, and must give the tiles a build of that time alone gives.
TEST(Quantities, DerivedTimeSeriesMatchesSingleTimeBuilds) {
  TempDir t("quantities");
  const fs::path dir = synth(t, "--times 3 --format binary");
  const std::string bin = std::string(CFDTILES_BIN_DIR) + "/cfdtiles-preprocess ";
  const std::string common = " --region-size 100 --max-lod 2 --weights volume --quiet --fields p,Q,vorticity";
  const fs::path series = t.path() / "series", single = t.path() / "single";
  ASSERT_EQ(shell(bin + "build '" + dir.string() + "' '" + series.string() + "' --times all" + common,
                  t.path() / "series.log"), 0) << slurp(t.path() / "series.log");
  ASSERT_EQ(shell(bin + "build '" + dir.string() + "' '" + single.string() + "' --time 3" + common,
                  t.path() / "single.log"), 0) << slurp(t.path() / "single.log");
  auto dump = [&](const fs::path& ds, const std::string& q, const std::string& time) {
    const fs::path log = t.path() / "dump.log";
    EXPECT_EQ(shell(bin + "dump '" + ds.string() + "' --region 0 --quantity " + q + " --lod 2 --time " + time, log), 0)
        << slurp(log);
    const std::string text = slurp(log);
    return text.substr(text.find('\n') + 1);  // the values, without the header (which names the time in a series)
  };
  for (const std::string q : {"Q", "vorticity"}) {
    EXPECT_EQ(dump(series, q, "3"), dump(single, q, "3")) << q;
    EXPECT_NE(dump(series, q, "1"), dump(series, q, "3")) << q;  // the times differ
  }
}

}  // namespace
}  // namespace cfdtiles::test

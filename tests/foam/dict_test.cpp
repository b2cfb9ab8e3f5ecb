// Dictionaries: $var, $dict, #include (relative), skipped directives with a warning, and the
// boundary file forms OpenFOAM writes.
#include "dict.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <optional>

#include "cfdtiles/foam/case.hpp"
#include "mesh_files.hpp"
#include "test_files.hpp"

namespace cfdtiles::foam {
namespace {

using testing::TempDir;
using testing::write_file;

TEST(Dict, VariablesAndSubDictionaries) {
  TempDir d;
  write_file(d / "f", "a 5;\nvec (1 2 3);\nsub { b $a; inner { c $vec; } }\ncopy { $sub; extra 1; }\n");
  Scanner sc(d / "f");
  Dict dict;
  ASSERT_EQ(parse_entries(sc, dict), DictEnd::eof);
  const DictEntry* sub = dict.find("sub");
  ASSERT_TRUE(sub && sub->dict);
  EXPECT_EQ(sub->dict->number("b"), 5.0);
  const DictEntry* inner = sub->dict->find("inner");
  ASSERT_TRUE(inner && inner->dict);
  ASSERT_EQ(inner->dict->find("c")->value.size(), 5u);  // ( 1 2 3 )
  const DictEntry* copy = dict.find("copy");
  ASSERT_TRUE(copy && copy->dict);
  EXPECT_EQ(copy->dict->number("b"), 5.0);
  EXPECT_EQ(copy->dict->number("extra"), 1.0);
}

TEST(Dict, UndefinedVariableNamesItAndTheLine) {
  TempDir d;
  write_file(d / "f", "a 1;\n\nb $nope;\n");
  Scanner sc(d / "f");
  Dict dict;
  try {
    parse_entries(sc, dict);
    FAIL();
  } catch (const FoamError& e) {
    std::string m = e.what();
    EXPECT_NE(m.find("$nope"), std::string::npos) << m;
    EXPECT_NE(m.find((d / "f").string() + ":3"), std::string::npos) << m;
  }
}

TEST(Dict, RelativeIncludeAndIncludeIfPresent) {
  TempDir d;
  write_file(d / "sub" / "values", "n 7;\nname \"inc\";\n");
  write_file(d / "main", "#include \"sub/values\"\n#includeIfPresent \"absent\"\nm $n;\n");
  Scanner sc(d / "main");
  Dict dict;
  parse_entries(sc, dict);
  EXPECT_EQ(dict.number("m"), 7.0);
  EXPECT_EQ(dict.word("name"), "inc");
  write_file(d / "bad", "#include \"missing\"\n");
  Scanner bad(d / "bad");
  Dict d2;
  try {
    parse_entries(bad, d2);
    FAIL();
  } catch (const FoamError& e) {
    EXPECT_NE(std::string(e.what()).find("missing"), std::string::npos) << e.what();
  }
}

TEST(Dict, IncludeLoopIsAnError) {
  TempDir d;
  write_file(d / "a", "#include \"a\"\n");
  Scanner sc(d / "a");
  Dict dict;
  EXPECT_THROW(parse_entries(sc, dict), FoamError);
}

TEST(Dict, OtherDirectivesWarnAndAreSkipped) {
  TempDir d;
  write_file(d / "f", "#includeFunc streamlines\n#codeStream { code #{ int a; if (a) { } #}; }\ny 2;\n");
  std::vector<std::string> warnings;
  set_warning_handler([&](const std::string& m) { warnings.push_back(m); });
  Scanner sc(d / "f");
  Dict dict;
  parse_entries(sc, dict);
  set_warning_handler(nullptr);
  EXPECT_EQ(dict.number("y"), 2.0);
  ASSERT_EQ(warnings.size(), 2u);
  EXPECT_NE(warnings[0].find("#includeFunc"), std::string::npos) << warnings[0];
  EXPECT_NE(warnings[0].find((d / "f").string() + ":1"), std::string::npos) << warnings[0];
  EXPECT_NE(warnings[1].find("#codeStream"), std::string::npos) << warnings[1];
}

TEST(Dict, CalcAndCodeStreamValuesAreMarkedNotEvaluated) {
  TempDir d;
  write_file(d / "f",
             "a 3;\nx #calc \"$a*2\";\ny $x;\nz #codeStream { code #{ os << 1; #}; };\nw 4;\n");
  std::vector<std::string> warnings;
  set_warning_handler([&](const std::string& m) { warnings.push_back(m); });
  Scanner sc(d / "f");
  Dict dict;
  parse_entries(sc, dict);
  set_warning_handler(nullptr);
  EXPECT_TRUE(warnings.empty());  // only a use of them fails
  ASSERT_NE(dict.find("x"), nullptr);
  EXPECT_TRUE(dict.find("x")->value.empty());
  EXPECT_NE(dict.find("x")->unevaluated.find("#calc at " + (d / "f").string() + ":2"), std::string::npos);
  EXPECT_NE(dict.find("y")->unevaluated.find("#calc"), std::string::npos);  // carried by $x
  EXPECT_NE(dict.find("z")->unevaluated.find("#codeStream"), std::string::npos);
  EXPECT_TRUE(dict.find("w")->unevaluated.empty());
  EXPECT_EQ(dict.number("w"), 4.0);
}

// The OpenFOAM installation's etc folder: $FOAM_ETC (then $WM_PROJECT_DIR/etc).
class EtcDir {
 public:
  explicit EtcDir(const std::filesystem::path& dir) {
    for (const char* v : {"FOAM_ETC", "WM_PROJECT_DIR", "WM_PROJECT_SITE", "HOME"}) {
      const char* old = std::getenv(v);
      saved_.emplace_back(v, old ? std::optional<std::string>(old) : std::nullopt);
      ::unsetenv(v);
    }
    if (!dir.empty()) ::setenv("FOAM_ETC", dir.c_str(), 1);
  }
  ~EtcDir() {
    for (const auto& [k, v] : saved_) v ? ::setenv(k.c_str(), v->c_str(), 1) : ::unsetenv(k.c_str());
  }

 private:
  std::vector<std::pair<std::string, std::optional<std::string>>> saved_;
};

TEST(Dict, IncludeEtcReadsTheInstallationsFileOrWarns) {
  TempDir d;
  write_file(d / "etc" / "caseDicts" / "setConstraintTypes", "empty { type empty; }\nprocessor { type processor; }\n");
  write_file(d / "f", "#includeEtc \"caseDicts/setConstraintTypes\"\nn 1;\n");
  {
    EtcDir etc(d / "etc");
    Scanner sc(d / "f");
    Dict dict;
    parse_entries(sc, dict);
    ASSERT_NE(dict.find("empty"), nullptr);
    ASSERT_TRUE(dict.find("empty")->dict);
    EXPECT_EQ(dict.find("processor")->dict->word("type"), "processor");
  }
  EtcDir none({});
  std::vector<std::string> warnings;
  set_warning_handler([&](const std::string& m) { warnings.push_back(m); });
  Scanner sc(d / "f");
  Dict dict;
  parse_entries(sc, dict);
  set_warning_handler(nullptr);
  EXPECT_EQ(dict.find("empty"), nullptr);
  EXPECT_EQ(dict.number("n"), 1.0);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("#includeEtc \"caseDicts/setConstraintTypes\" not found"), std::string::npos) << warnings[0];
  EXPECT_NE(warnings[0].find("FOAM_ETC"), std::string::npos) << warnings[0];
}

TEST(Dict, ScopedVariables) {
  TempDir d;
  write_file(d / "f",
             "a { b 1; c { d 2; } }\n"
             "top 7;\n"
             "x $a.b;\n"          // b inside a
             "y $a.c.d;\n"        // two levels
             "z ${a.c.d};\n"      // braces
             "s { t $:a.b; u $..top; v $top; w { q $...top; } }\n"
             "\"k.with.dots\" 5;\nkd $k.with.dots;\n");
  Scanner sc(d / "f");
  Dict dict;
  parse_entries(sc, dict);
  EXPECT_EQ(dict.number("x"), 1.0);
  EXPECT_EQ(dict.number("y"), 2.0);
  EXPECT_EQ(dict.number("z"), 2.0);
  const Dict& sdict = *dict.find("s")->dict;
  EXPECT_EQ(sdict.number("t"), 1.0);  // from the top
  EXPECT_EQ(sdict.number("u"), 7.0);  // one scope up
  EXPECT_EQ(sdict.number("v"), 7.0);  // through the enclosing scopes
  EXPECT_EQ(sdict.find("w")->dict->number("q"), 7.0);
  EXPECT_EQ(dict.number("kd"), 5.0);  // a key written with dots
  write_file(d / "bad", "a { b 1; }\nx $a.nope;\n");
  Scanner bad(d / "bad");
  Dict d2;
  try {
    parse_entries(bad, d2);
    FAIL();
  } catch (const FoamError& e) {
    EXPECT_NE(std::string(e.what()).find("$a.nope"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find((d / "bad").string() + ":2"), std::string::npos) << e.what();
  }
}

TEST(Dict, RemoveAndPatterns) {
  TempDir d;
  write_file(d / "f",
             "a 1; b 2; c 3; dd 4; de 5;\n#remove a\n#remove (b \"d.*\")\n"
             "\"grad\\(.*\\)\" pattern;\ngrad(U) exact;\n");
  Scanner sc(d / "f");
  Dict dict;
  parse_entries(sc, dict);
  EXPECT_EQ(dict.find("a"), nullptr);
  EXPECT_EQ(dict.find("b"), nullptr);
  EXPECT_EQ(dict.find("dd"), nullptr);
  EXPECT_EQ(dict.find("de"), nullptr);
  EXPECT_EQ(dict.number("c"), 3.0);
  // Keywords with parentheses are one word (as OpenFOAM reads grad(U), div(phi,U)).
  EXPECT_EQ(dict.match("grad(U)")->value[0].text, "exact");
  EXPECT_EQ(dict.match("grad(p)")->value[0].text, "pattern");
  EXPECT_EQ(dict.match("curl(U)"), nullptr);
  write_file(d / "g", "div(phi,U) bounded Gauss linear;\n");
  Scanner sg(d / "g");
  Dict dg;
  parse_entries(sg, dg);
  ASSERT_NE(dg.find("div(phi,U)"), nullptr);
  EXPECT_EQ(dg.find("div(phi,U)")->value.size(), 3u);
}

TEST(Boundary, GroupsVariablesAndSeparateLines) {
  TempDir d;
  write_file(d / "boundary",
             "FoamFile { format ascii; class polyBoundaryMesh; object boundary; }\n2\n(\n"
             "    ground\n    {\n        n 4;\n        type wall;\n        inGroups 1(wall);\n        nFaces $n;\n"
             "        startFace 10;\n    }\n    top { type patch; inGroups List<word> 1 ( sky ); nFaces 2; startFace "
             "14; }\n)\n");
  auto patches = read_boundary(d / "boundary");
  ASSERT_EQ(patches.size(), 2u);
  EXPECT_EQ(patches[0].name, "ground");
  EXPECT_EQ(patches[0].type, "wall");
  EXPECT_EQ(patches[0].n_faces, 4);
  EXPECT_EQ(patches[1].start_face, 14);
}

TEST(Boundary, CountMismatchAndMissingKeys) {
  TempDir d;
  write_file(d / "b1", "3 ( a { type wall; nFaces 1; startFace 0; } )");
  EXPECT_THROW(read_boundary(d / "b1"), FoamError);
  write_file(d / "b2", "1 ( a { type wall; startFace 0; } )");
  try {
    read_boundary(d / "b2");
    FAIL();
  } catch (const FoamError& e) {
    EXPECT_NE(std::string(e.what()).find("patch 'a'"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace cfdtiles::foam

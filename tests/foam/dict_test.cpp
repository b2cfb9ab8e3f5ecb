// Dictionaries: $var, $dict, #include (relative), skipped directives with a warning, and the
// boundary file forms OpenFOAM writes.
#include "dict.hpp"

#include <gtest/gtest.h>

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
  write_file(
      d / "f",
      "#includeEtc \"caseDicts/setConstraintTypes\"\nx #calc \"1+2\";\n#codeStream { code #{ int a; #}; }\ny 2;\n");
  std::vector<std::string> warnings;
  set_warning_handler([&](const std::string& m) { warnings.push_back(m); });
  Scanner sc(d / "f");
  Dict dict;
  parse_entries(sc, dict);
  set_warning_handler(nullptr);
  EXPECT_EQ(dict.number("y"), 2.0);
  ASSERT_EQ(warnings.size(), 3u);
  EXPECT_NE(warnings[0].find("#includeEtc"), std::string::npos) << warnings[0];
  EXPECT_NE(warnings[0].find((d / "f").string() + ":1"), std::string::npos) << warnings[0];
  EXPECT_NE(warnings[1].find("#calc"), std::string::npos) << warnings[1];
  EXPECT_NE(warnings[2].find("#codeStream"), std::string::npos) << warnings[2];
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

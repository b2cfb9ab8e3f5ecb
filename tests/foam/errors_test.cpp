// Bad input: every problem is a FoamError that names the file, the line (text) or byte offset
// (binary), and what was expected; nothing crashes or hangs.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "cfdtiles/foam/case.hpp"
#include "lists.hpp"
#include "mesh_files.hpp"
#include "test_files.hpp"

namespace cfdtiles::foam {
namespace {

using testing::TempDir;
using testing::write_file;

// Runs f, expects a FoamError whose message contains every one of `parts`.
template <class F>
void expect_error(F&& f, std::initializer_list<std::string> parts) {
  try {
    f();
    ADD_FAILURE() << "no error";
  } catch (const FoamError& e) {
    std::string m = e.what();
    for (const auto& p : parts) EXPECT_NE(m.find(p), std::string::npos) << "'" << p << "' not in: " << m;
  }
}

void read_all_labels(const std::filesystem::path& p, int64_t hi = INT64_MAX) {
  ListFile f(p, Elem::label, {"labelList"}, "owner");
  std::vector<int64_t> v(static_cast<size_t>(f.list().size()));
  f.list().read_labels(v.data(), v.size(), 0, hi);
  f.list().finish();
}

void read_all_points(const std::filesystem::path& p) {
  ListFile f(p, Elem::vector, {"vectorField"}, "points");
  std::vector<double> v(static_cast<size_t>(f.list().size()) * 3);
  f.list().read_scalars(v.data(), static_cast<size_t>(f.list().size()));
  f.list().finish();
}

TEST(Errors, MissingFile) {
  TempDir d;
  expect_error([&] { find_file(d.path(), "points"); }, {(d / "points").string(), "points.gz", "missing"});
  expect_error([&] { Scanner sc(d / "nope"); }, {(d / "nope").string(), "cannot open"});
}

TEST(Errors, TruncatedAsciiList) {
  TempDir d;
  write_file(d / "owner", "FoamFile { class labelList; }\n5\n(\n1\n2\n");
  expect_error([&] { read_all_labels(d / "owner"); }, {(d / "owner").string() + ":6", "label 2 of 5", "truncated"});
}

TEST(Errors, TruncatedBinaryList) {
  TempDir d;
  std::string h = "FoamFile { format binary; class labelList; arch \"LSB;label=32;scalar=64\"; }\n4\n(";
  write_file(d / "owner", h + std::string(6, '\0'));
  expect_error([&] { read_all_labels(d / "owner"); }, {(d / "owner").string(), "byte offset", "truncated"});
}

TEST(Errors, CountMismatch) {
  TempDir d;
  write_file(d / "more", "2\n(\n1\n2\n3\n)\n");
  expect_error([&] { read_all_labels(d / "more"); }, {(d / "more").string() + ":5", "more elements than its count"});
  write_file(d / "fewer", "3\n(\n1\n2\n)\n");
  expect_error([&] { read_all_labels(d / "fewer"); }, {(d / "fewer").string() + ":5", "shorter than its count"});
}

TEST(Errors, NonNumericToken) {
  TempDir d;
  write_file(d / "points", "FoamFile { class vectorField; }\n2\n(\n(0 0 0)\n(1 abc 0)\n)\n");
  expect_error([&] { read_all_points(d / "points"); }, {(d / "points").string() + ":5", "a number", "word 'abc'"});
}

TEST(Errors, LabelOutOfRange) {
  TempDir d;
  write_file(d / "owner", "3\n(\n0\n7\n1\n)\n");
  expect_error([&] { read_all_labels(d / "owner", 4); }, {(d / "owner").string() + ":4", "entry 1 is 7", "[0, 4)"});
}

TEST(Errors, FacePointingPastThePoints) {
  TempDir d;
  write_file(d / "faces", "FoamFile { class faceList; }\n2\n(\n3(0 1 2)\n3(0 9 2)\n)\n");
  expect_error(
      [&] {
        FaceReader r(d / "faces", 4);
        std::vector<int64_t> o, l;
        while (r.next(10, o, l)) {
        }
      },
      {(d / "faces").string() + ":5", "face 1", "point label 9", "[0, 4)"});
  std::string h = "FoamFile { format binary; class faceCompactList; arch \"LSB;label=32;scalar=64\"; }\n";
  int32_t off[] = {0, 3}, lab[] = {0, 1, 5};
  write_file(d / "bin", h + "2\n(" + std::string(reinterpret_cast<char*>(off), 8) + ")\n3\n(" +
                            std::string(reinterpret_cast<char*>(lab), 12) + ")\n");
  expect_error(
      [&] {
        FaceReader r(d / "bin", 4);
        std::vector<int64_t> o, l;
        while (r.next(10, o, l)) {
        }
      },
      {(d / "bin").string(), "byte offset", "is 5", "[0, 4)"});
}

TEST(Errors, UnknownClassAndFormat) {
  TempDir d;
  write_file(d / "faces", "FoamFile { format ascii; class cellList; }\n0()");
  expect_error([&] { FaceReader r(d / "faces", 4); }, {(d / "faces").string(), "unknown class 'cellList'", "faceList"});
  write_file(d / "owner", "FoamFile { format text; class labelList; }\n0()");
  expect_error([&] { read_all_labels(d / "owner"); },
               {(d / "owner").string() + ":1", "format ascii or binary", "'text'"});
}

TEST(Errors, BrokenCasesThroughTheCaseApi) {
  TempDir d;
  auto mesh = d / "constant" / "polyMesh";
  write_file(mesh / "points", "FoamFile { class vectorField; }\n3((0 0 0) (1 0 0) (0 1 0))");
  write_file(mesh / "faces", "FoamFile { class faceList; }\n1(3(0 1 2))");
  write_file(mesh / "owner", "FoamFile { class labelList; note \"nCells:1\"; }\n2(0 0)");
  write_file(mesh / "neighbour", "0()");
  write_file(mesh / "boundary", "1(w { type wall; nFaces 1; startFace 0; })");
  expect_error([&] { Case::open(d.path()); }, {(mesh / "owner").string(), "one per face"});
  write_file(mesh / "owner", "FoamFile { class labelList; note \"nCells:1\"; }\n1(0)");
  write_file(d / "1" / "p",
             "FoamFile { class volScalarField; }\ndimensions [0 2 -2 0 0 0 0];\n"
             "internalField nonuniform List<scalar> 2(1 2);\n");
  write_file(d / "1" / "T",
             "FoamFile { class volTensorField; }\ndimensions [0 0 0 0 0 0 0];\ninternalField uniform 1;");
  Case c = Case::open(d.path());
  expect_error([&] { c.piece(0).field("1", "p"); }, {(d / "1" / "p").string() + ":3", "1 values", "list of 2"});
  // A tensor field is read as 9 components: `uniform 1` is not one.
  expect_error([&] { c.piece(0).field("1", "T"); }, {(d / "1" / "T").string(), "uniform internalField of 9 component(s)"});
  expect_error([&] { c.piece(0).field("1", "q"); }, {"no field 'q'", "p"});
  // Listed all the same, with what is wrong; the other fields are read.
  ASSERT_EQ(c.fields("1").size(), 2u);
  EXPECT_EQ(c.fields("1")[0].name, "T");
  EXPECT_NE(c.fields("1")[0].unreadable.find("uniform internalField of 9 component(s)"), std::string::npos);
  EXPECT_TRUE(c.fields("1")[1].readable());
  write_file(d / "1" / "T", "FoamFile { class volTensorField; }\ndimensions [0 0 0 0 0 0 0];\ninternalField uniform (1 2 3 4 5 6 7 8 9);");
  ASSERT_EQ(c.fields("1").size(), 2u);  // every field class is listed
  EXPECT_EQ(c.fields("1")[0].cls, "volTensorField");
  EXPECT_EQ(c.fields("1")[0].components, 9);
  EXPECT_TRUE(c.fields("1")[0].readable());
}

}  // namespace
}  // namespace cfdtiles::foam

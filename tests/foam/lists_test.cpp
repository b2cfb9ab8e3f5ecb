// Lists: ascii with the count and '(' on separate lines or inline, uniform N{v}, binary
// labels/scalars/vectors of every width, arch inference, faceList and faceCompactList.
#include "lists.hpp"

#include <gtest/gtest.h>

#include <cstring>

#include "cfdtiles/foam/case.hpp"
#include "mesh_files.hpp"
#include "test_files.hpp"

namespace cfdtiles::foam {
namespace {

using testing::TempDir;
using testing::write_file;

std::vector<int64_t> labels(const std::filesystem::path& p) {
  ListFile f(p, Elem::label, {"labelList"}, "test list");
  std::vector<int64_t> out(static_cast<size_t>(f.list().size()));
  // Two chunks, to exercise the chunked reads.
  size_t half = out.size() / 2;
  f.list().read_labels(out.data(), half, INT64_MIN, INT64_MAX);
  f.list().read_labels(out.data() + half, out.size() - half, INT64_MIN, INT64_MAX);
  f.list().finish();
  return out;
}

std::vector<double> scalars(const std::filesystem::path& p, Elem e) {
  ListFile f(p, e, {"scalarField", "vectorField"}, "test list");
  std::vector<double> out(static_cast<size_t>(f.list().size()) * (e == Elem::vector ? 3 : 1));
  f.list().read_scalars(out.data(), static_cast<size_t>(f.list().size()));
  f.list().finish();
  return out;
}

template <class T>
std::string raw(std::initializer_list<T> v) {
  std::string s;
  for (T x : v) s.append(reinterpret_cast<const char*>(&x), sizeof(T));
  return s;
}

TEST(Lists, AsciiCountAndParenOnSeparateLinesOrInline) {
  TempDir d;
  write_file(d / "a", "FoamFile { format ascii; class labelList; }\n\n4\n(\n3\n// comment\n1\n4\n1\n)\n");
  EXPECT_EQ(labels(d / "a"), (std::vector<int64_t>{3, 1, 4, 1}));
  write_file(d / "b", "3(7 8 9)");
  EXPECT_EQ(labels(d / "b"), (std::vector<int64_t>{7, 8, 9}));
  write_file(d / "c", "0()");
  EXPECT_TRUE(labels(d / "c").empty());
}

TEST(Lists, UniformAsciiAndBinary) {
  TempDir d;
  write_file(d / "a", "5{7}");
  EXPECT_EQ(labels(d / "a"), (std::vector<int64_t>(5, 7)));
  write_file(d / "v", "FoamFile { class vectorField; }\n2{(1 2 3)}");
  EXPECT_EQ(scalars(d / "v", Elem::vector), (std::vector<double>{1, 2, 3, 1, 2, 3}));
  write_file(d / "b", "FoamFile { format binary; arch \"LSB;label=32;scalar=64\"; }\n3{" + raw<int32_t>({-2}) + "}");
  EXPECT_EQ(labels(d / "b"), (std::vector<int64_t>(3, -2)));
}

TEST(Lists, BinaryWidths) {
  TempDir d;
  for (int lb : {32, 64}) {
    std::string h =
        "FoamFile { format binary; class labelList; arch \"LSB;label=" + std::to_string(lb) + ";scalar=64\"; }\n";
    std::string payload = lb == 32 ? raw<int32_t>({5, -1, 2147483647}) : raw<int64_t>({5, -1, 2147483648LL});
    write_file(d / "l", h + "3\n(" + payload + ")\n");
    auto v = labels(d / "l");
    EXPECT_EQ(v[1], -1);
    EXPECT_EQ(v[2], lb == 32 ? 2147483647LL : 2147483648LL);
  }
  write_file(d / "s", "FoamFile { format binary; class scalarField; arch \"LSB;label=32;scalar=32\"; }\n2\n(" +
                          raw<float>({0.5f, -3.25f}) + ")");
  EXPECT_EQ(scalars(d / "s", Elem::scalar), (std::vector<double>{0.5, -3.25}));
  write_file(d / "v",
             "FoamFile { format binary; class vectorField; arch \"LSB;label=32;scalar=64\"; }\n1\n(" +
                 raw<double>({1.0, 2.0, 3.0}) + ")",
             true);
  EXPECT_EQ(scalars(d / "v.gz", Elem::vector), (std::vector<double>{1, 2, 3}));
}

TEST(Lists, BinaryWidthInferredWithoutArch) {
  TempDir d;
  write_file(d / "l", "FoamFile { format binary; class labelList; }\n2\n(" + raw<int64_t>({41, 42}) + ")\n");
  EXPECT_EQ(labels(d / "l"), (std::vector<int64_t>{41, 42}));
  write_file(d / "s", "FoamFile { format binary; class scalarField; }\n3\n(" + raw<float>({1.5f, 2.5f, 3.5f}) + ")\n");
  EXPECT_EQ(scalars(d / "s", Elem::scalar), (std::vector<double>{1.5, 2.5, 3.5}));
}

std::vector<std::vector<int64_t>> faces(const std::filesystem::path& p, int64_t n_points) {
  FaceReader r(p, n_points);
  std::vector<std::vector<int64_t>> out;
  std::vector<int64_t> off, lab;
  while (size_t n = r.next(1, off, lab))
    for (size_t i = 0; i < n; ++i) out.emplace_back(lab.begin() + off[i], lab.begin() + off[i + 1]);
  return out;
}

TEST(Faces, AsciiFaceListAndBothCompactForms) {
  const std::vector<std::vector<int64_t>> want{{0, 1, 2}, {3, 2, 1, 0}};
  TempDir d;
  write_file(d / "a", "FoamFile { format ascii; class faceList; }\n2\n(\n3(0 1 2)\n4\n(3 2 1 0)\n)\n");
  EXPECT_EQ(faces(d / "a", 4), want);
  write_file(d / "c",
             "FoamFile { format ascii; class faceCompactList; }\n3\n(\n0\n3\n7\n)\n\n7\n(\n0 1 2 3 2 1 0\n)\n");
  EXPECT_EQ(faces(d / "c", 4), want);
  std::string h = "FoamFile { format binary; class faceCompactList; arch \"LSB;label=32;scalar=64\"; }\n";
  write_file(d / "b", h + "3\n(" + raw<int32_t>({0, 3, 7}) + ")\n7\n(" + raw<int32_t>({0, 1, 2, 3, 2, 1, 0}) + ")\n",
             true);
  EXPECT_EQ(faces(d / "b.gz", 4), want);
}

}  // namespace
}  // namespace cfdtiles::foam

// Parameter checks and canonical text of iso-surface requests, and the case table.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>

#include "cfdtiles/isosurface/cube_cases.hpp"
#include "cfdtiles/isosurface/request.hpp"
#include "iso_testkit.hpp"

namespace cfdtiles::iso {
namespace {

TEST(IsoBounds, ParsesSixNumbersAndRefusesTheRest) {
  auto b = parse_bounds("0,-1.5,2,3,4e1,+5");
  ASSERT_TRUE(b);
  EXPECT_EQ(b->min, glm::dvec3(0, -1.5, 2));
  EXPECT_EQ(b->max, glm::dvec3(3, 40, 5));
  for (const char* bad : {"", "1,2,3,4,5", "1,2,3,4,5,6,7", "1,2,3,0,5,6", "a,2,3,4,5,6", "1,2,3,4,5,inf",
                          "1,2,3,4,5,nan", "1,,3,4,5,6", "1,2,3,4,5,6 "})
    EXPECT_FALSE(parse_bounds(bad)) << bad;
}

// Every case's triangles use exactly the cube edges that the case cuts and close up inside
// the cube: each side inside the cube is shared by two triangles in opposite directions and
// lies on no face; each other side lies on a face (a contour segment of that face).
TEST(IsoCubeCases, EveryCaseIsAClosedOrientedSurfaceInsideTheCube) {
  const auto& cases = cube_cases();
  for (int bits = 0; bits < 256; ++bits) {
    SCOPED_TRACE(bits);
    const CubeCase& c = cases[static_cast<size_t>(bits)];
    std::map<std::pair<int, int>, int> sides;  // directed (edge, edge) -> uses
    std::set<int> used;
    for (int t = 0; t < c.triangles; ++t)
      for (int k = 0; k < 3; ++k) {
        const int a = c.edges[static_cast<size_t>(t)][static_cast<size_t>(k)],
                  b = c.edges[static_cast<size_t>(t)][static_cast<size_t>((k + 1) % 3)];
        ++sides[{a, b}];
        used.insert(a);
      }
    // Cut edges: the corners differ.
    for (int e = 0; e < 12; ++e) {
      const auto [c0, c1] = edge_corners(e);
      EXPECT_EQ(((bits >> c0) & 1) != ((bits >> c1) & 1), used.count(e) == 1) << "edge " << e;
    }
    auto on_common_face = [](int a, int b) {
      // Two edges lie on one face when all four corners share a coordinate bit.
      const auto ca = edge_corners(a), cb = edge_corners(b);
      for (int axis = 0; axis < 3; ++axis)
        for (int s = 0; s < 2; ++s) {
          bool all = true;
          for (int corner : {ca[0], ca[1], cb[0], cb[1]}) all = all && ((corner >> axis) & 1) == s;
          if (all) return true;
        }
      return false;
    };
    for (const auto& [side, uses] : sides) {
      EXPECT_EQ(uses, 1) << side.first << "-" << side.second;
      const bool back = sides.count({side.second, side.first}) == 1;
      // A side on a face is drawn by the neighbour cube too: only the face's own contour
      // segments may lie there, never a side shared inside this cube.
      EXPECT_NE(back, on_common_face(side.first, side.second)) << side.first << "-" << side.second;
    }
  }
}

class IsoResolve : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    tmp_ = new testing::TempDir;
    testing::FieldCase c;
    c.area = {{0, 0, 0}, {8, 8, 8}};
    c.region_size = 4;
    c.max_lod = 2;
    c.p = [](const glm::dvec3& x) { return x.x; };
    testing::build_field(c, tmp_->path() / "ds");
    ds_ = new testing::Dataset(testing::open_dataset(tmp_->path() / "ds"));
  }
  static void TearDownTestSuite() {
    delete ds_;
    delete tmp_;
  }
  static std::optional<ResolvedIso> check(IsoRequest r, IsoError& e) { return resolve(ds_->manifest, r, e); }
  static inline testing::TempDir* tmp_ = nullptr;
  static inline testing::Dataset* ds_ = nullptr;
};

TEST_F(IsoResolve, NamesTheParameterThatDoesNotFit) {
  IsoError e;
  IsoRequest ok{"p", 1.5, 2, std::nullopt, std::nullopt, std::nullopt};
  auto r = check(ok, e);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->quantity, 0);
  EXPECT_FALSE(r->magnitude);
  IsoRequest u = ok;
  u.quantity = "U";
  r = check(u, e);
  ASSERT_TRUE(r);
  EXPECT_TRUE(r->magnitude);

  struct Bad {
    IsoRequest req;
    IsoParam param;
    std::string says;
  };
  const Bad bad[] = {{{"nope", 1, 1, {}, {}, {}}, IsoParam::quantity, "no quantity 'nope'"},
                     {{"_flags", 1, 1, {}, {}, {}}, IsoParam::quantity, "voxel flags"},
                     {{"p", NAN, 1, {}, {}, {}}, IsoParam::value, "finite"},
                     {{"p", 1, 3, {}, {}, {}}, IsoParam::lod, "outside 0..2"},
                     {{"p", 1, -1, {}, {}, {}}, IsoParam::lod, "outside 0..2"},
                     {{"p", 1, 1, std::string("7"), {}, {}}, IsoParam::time, "times: 0"},
                     {{"p", 1, 1, {}, Box{{0, 0, 0}, {INFINITY, 1, 1}}, {}}, IsoParam::bounds, "finite"},
                     {{"p", 1, 1, {}, Box{{2, 0, 0}, {1, 1, 1}}, {}}, IsoParam::bounds, "min above max on axis x"},
                     {{"p", 1, 1, {}, {}, std::string("zz")}, IsoParam::color_by, "no quantity 'zz'"}};
  for (const Bad& b : bad) {
    e = {};
    EXPECT_FALSE(check(b.req, e));
    EXPECT_EQ(e.param, b.param) << e.message;
    EXPECT_NE(e.message.find(b.says), std::string::npos) << e.message;
  }
}

TEST_F(IsoResolve, CanonicalTextIsEqualExactlyForTheSameSurface) {
  IsoError e;
  auto text = [&](IsoRequest r) { return canonical_text(*check(r, e)); };
  const IsoRequest a{"p", 0.1, 1, {}, {}, {}};
  IsoRequest same = a;
  same.time = "0";  // the first time, named
  EXPECT_EQ(text(a), text(same));
  IsoRequest other = a;
  other.value = std::nextafter(0.1, 1.0);
  EXPECT_NE(text(a), text(other));
  other = a;
  other.lod = 2;
  EXPECT_NE(text(a), text(other));
  other = a;
  other.color_by = "q";
  EXPECT_NE(text(a), text(other));
  other = a;
  other.bounds = Box{{0, 0, 0}, {1, 1, 1}};
  EXPECT_NE(text(a), text(other));
  EXPECT_NE(text(a).find("v" + std::to_string(kIsoFormatVersion)), std::string::npos);
}

}  // namespace
}  // namespace cfdtiles::iso

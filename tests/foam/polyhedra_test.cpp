// A split-hex polyhedron (a 2x2x2 cube whose x=2 face is split in four, with pentagonal side
// faces) against its exact centroid: OpenFOAM's definition is exact for planar-faced cells,
// while the vertex average is pulled towards the split face.
#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include "case_writer.hpp"
#include "cfdtiles/foam/case.hpp"
#include "test_files.hpp"

namespace cfdtiles::foam {
namespace {

std::vector<glm::dvec3> read_centres(const std::filesystem::path& dir, CentreMethod m) {
  Case c = Case::open(dir);
  ReadOptions opt;
  opt.centres = m;
  auto s = c.piece(0).centres(opt);
  std::vector<glm::dvec3> out, chunk;
  while (s->next(chunk, 2)) out.insert(out.end(), chunk.begin(), chunk.end());
  return out;
}

TEST(Polyhedra, SplitHexCentreIsTheExactCentroid) {
  testing::TempDir dir;
  auto mesh = testing::split_hex();
  testing::write_case(dir.path(), mesh, testing::Variant{});
  auto c = read_centres(dir.path(), CentreMethod::openfoam);
  ASSERT_EQ(c.size(), 5u);
  EXPECT_LT(glm::length(c[0] - glm::dvec3(1, 1, 1)), 1e-14);
  EXPECT_LT(glm::length(c[1] - glm::dvec3(3, 0.5, 0.5)), 1e-14);
  EXPECT_LT(glm::length(c[4] - glm::dvec3(3, 1.5, 1.5)), 1e-14);
  auto ref = testing::reference_centres(mesh);
  for (size_t i = 0; i < 5; ++i) EXPECT_LT(glm::length(c[i] - ref[i]), 1e-14);
  // The thesis' vertex average: 8 corners + 5 points on the split face -> x = 18/13.
  auto va = read_centres(dir.path(), CentreMethod::vertex_average);
  EXPECT_NEAR(va[0].x, 18.0 / 13.0, 1e-14);
  EXPECT_NEAR(va[0].y, 1.0, 1e-14);
}

TEST(Polyhedra, DistortedHexesMatchTheIndependentReference) {
  testing::TempDir dir;
  auto mesh = testing::hex_block(4, 3, 3, true);
  testing::Variant v;
  v.binary = true;
  testing::write_case(dir.path(), mesh, v);
  auto c = read_centres(dir.path(), CentreMethod::openfoam);
  auto ref = testing::reference_centres(mesh);
  auto va = testing::reference_vertex_average(mesh);
  ASSERT_EQ(c.size(), ref.size());
  double differs = 0;
  for (size_t i = 0; i < c.size(); ++i) {
    EXPECT_LT(glm::length(c[i] - ref[i]), 1e-13) << "cell " << i;
    differs = std::max(differs, glm::length(c[i] - va[i]));
  }
  EXPECT_GT(differs, 1e-3);  // the distortion makes the two definitions differ
}

}  // namespace
}  // namespace cfdtiles::foam

// Area and bounds against VTK's vtkFlyingEdges3D on the same voxels, and the sphere's area
// against 4 pi r^2 as the LoD refines.
#include <gtest/gtest.h>

#include <cmath>

#include "iso_testkit.hpp"

namespace cfdtiles::iso {
namespace {

TEST(IsoVtk, SphereAreaMatchesVtkAndConvergesTo4PiR2) {
  testing::TempDir tmp;
  const glm::dvec3 centre(32.3, 31.7, 32.1);
  const double radius = 20;
  testing::FieldCase c;
  c.max_lod = 4;
  c.p = [&](const glm::dvec3& x) { return glm::length(x - centre); };
  testing::build_field(c, tmp.path() / "sphere");
  const auto d = testing::open_dataset(tmp.path() / "sphere");
  const double exact = 4 * M_PI * radius * radius;
  double last_error = INFINITY;
  for (int lod = 2; lod <= 4; ++lod) {
    SCOPED_TRACE(lod);
    ExtractOptions o;
    o.threads = 2;
    const ExtractResult r = extract(d.manifest, d.pack, testing::resolved(d.manifest, "p", radius, lod), o);
    ASSERT_EQ(r.status, ExtractStatus::ok);
    const testing::Topology t = testing::topology(r.mesh);
    const testing::Dense grid = testing::dense_samples(d, "p", lod);
    const testing::VtkSurface vtk = testing::vtk_surface(grid, radius, tmp.path());
    const double vs_vtk = t.area / vtk.area - 1, vs_exact = t.area / exact - 1;
    std::printf("sphere r=%g LoD %d: %zu triangles (VTK %lld), area %.6g, VTK %.6g (%+.4f %%), 4 pi r^2 %.6g (%+.3f %%)\n",
                radius, lod, r.mesh.triangle_count(), static_cast<long long>(vtk.triangles), t.area, vtk.area,
                100 * vs_vtk, exact, 100 * vs_exact);
    EXPECT_LT(std::abs(vs_vtk), 0.01);
    for (int k = 0; k < 6; ++k) EXPECT_NEAR(t.bounds[k], vtk.bounds[k], grid.spacing[k % 3]) << k;
    EXPECT_LT(std::abs(vs_exact), last_error);  // converges
    last_error = std::abs(vs_exact);
  }
  EXPECT_LT(last_error, 0.01);  // LoD 4: 1 m voxels, r = 20 m
}

}  // namespace
}  // namespace cfdtiles::iso

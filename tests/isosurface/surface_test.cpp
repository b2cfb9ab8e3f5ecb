// The extracted surface on analytic fields: closed and consistently wound where the data
// goes on, open only at the domain's boundary, the bounds and regions without data; no
// degenerate triangle; the same for any thread count, halo and encoding of the seams;
// colours interpolated; the triangle limit.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "cfdtiles/isosurface/iso_glb.hpp"
#include "iso_testkit.hpp"

namespace cfdtiles::iso {
namespace {
namespace fs = std::filesystem;
using testing::FieldCase;
using testing::Topology;

const glm::dvec3 kCentre(32.3, 31.7, 32.1);
constexpr double kRadius = 20;

FieldCase sphere_case() {
  FieldCase c;  // 64^3 m, 4 x 4 x 4 regions, 16^3 voxels each at LoD 4
  c.p = [](const glm::dvec3& x) { return glm::length(x - kCentre); };
  c.q = [](const glm::dvec3& x) { return x.x; };
  return c;
}

ExtractResult run(const testing::Dataset& d, const ResolvedIso& r, int threads = 2) {
  ExtractOptions o;
  o.threads = threads;
  ExtractResult res = extract(d.manifest, d.pack, r, o);
  EXPECT_EQ(res.status, ExtractStatus::ok) << res.error;
  return res;
}

void expect_clean(const Topology& t) {
  EXPECT_EQ(t.overused_edges, 0u);
  EXPECT_EQ(t.misoriented_edges, 0u);
  EXPECT_EQ(t.repeated_vertex, 0u);
  EXPECT_EQ(t.zero_area, 0u);
  EXPECT_EQ(t.duplicate_positions, 0u);
}

class IsoSurface : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    tmp_ = new testing::TempDir;
    testing::build_field(sphere_case(), tmp_->path() / "sphere");
    sphere_ = new testing::Dataset(testing::open_dataset(tmp_->path() / "sphere"));
  }
  static void TearDownTestSuite() {
    delete sphere_;
    delete tmp_;
  }
  static inline testing::TempDir* tmp_ = nullptr;
  static inline testing::Dataset* sphere_ = nullptr;
};

TEST_F(IsoSurface, SphereIsClosedOrientedOutwardsGenusZeroAtEveryLod) {
  for (int lod = 1; lod <= 4; ++lod) {
    SCOPED_TRACE(lod);
    const ExtractResult r = run(*sphere_, testing::resolved(sphere_->manifest, "p", kRadius, lod));
    ASSERT_GT(r.mesh.triangle_count(), 0u);
    const Topology t = testing::topology(r.mesh);
    EXPECT_EQ(t.open_edges, 0u);
    EXPECT_EQ(t.euler, 2);  // one closed surface of genus 0
    expect_clean(t);
    // Normals point to higher values (outwards) and agree with the winding.
    const glm::dvec3 c = kCentre - sphere_->manifest.grid.bounds.centre();
    for (size_t f = 0; f < r.mesh.triangle_count(); f += 7) {
      const uint32_t* tri = &r.mesh.indices[3 * f];
      auto p = [&](int k) { return glm::dvec3(r.mesh.positions[3 * tri[k]], r.mesh.positions[3 * tri[k] + 1], r.mesh.positions[3 * tri[k] + 2]); };
      const glm::dvec3 face = glm::cross(p(1) - p(0), p(2) - p(0));
      const glm::dvec3 out = p(0) - c;
      const glm::dvec3 n(r.mesh.normals[3 * tri[0]], r.mesh.normals[3 * tri[0] + 1], r.mesh.normals[3 * tri[0] + 2]);
      EXPECT_GT(glm::dot(face, out), 0) << "triangle " << f;
      EXPECT_GT(glm::dot(n, glm::normalize(out)), 0.9) << "vertex " << tri[0];
      EXPECT_NEAR(glm::length(n), 1.0, 1e-6);
    }
  }
}

TEST_F(IsoSurface, SameBytesForAnyThreadCount) {
  const auto req = testing::resolved(sphere_->manifest, "p", kRadius, 4, "q");
  const std::string one = iso_glb(sphere_->manifest, req, run(*sphere_, req, 1));
  for (int threads : {2, 3, 8}) EXPECT_EQ(one, iso_glb(sphere_->manifest, req, run(*sphere_, req, threads))) << threads;
}

TEST_F(IsoSurface, ColourIsTheSecondQuantityInterpolatedWithItsRange) {
  // q = x is linear, so its voxel means and the interpolation along an edge are exact.
  const auto req = testing::resolved(sphere_->manifest, "p", kRadius, 3, "q");
  const ExtractResult r = run(*sphere_, req);
  ASSERT_EQ(r.mesh.colors.size(), r.mesh.vertex_count());
  const double ox = sphere_->manifest.grid.bounds.centre().x;
  float lo = INFINITY, hi = -INFINITY;
  for (size_t v = 0; v < r.mesh.vertex_count(); ++v) {
    EXPECT_NEAR(r.mesh.colors[v], r.mesh.positions[3 * v] + ox, 1e-4) << v;
    lo = std::min(lo, r.mesh.colors[v]);
    hi = std::max(hi, r.mesh.colors[v]);
  }
  EXPECT_EQ(r.color_min, lo);
  EXPECT_EQ(r.color_max, hi);
  EXPECT_NEAR(lo, kCentre.x - kRadius, 0.5);
  EXPECT_NEAR(hi, kCentre.x + kRadius, 0.5);
}

TEST_F(IsoSurface, BoundsCutTheSurfaceOnlyAtTheirFaces) {
  auto req = testing::resolved(sphere_->manifest, "p", kRadius, 4);
  req.request.bounds = Box{{0, 0, 0}, {32, 64, 64}};
  const ExtractResult r = run(*sphere_, req);
  const Topology t = testing::topology(r.mesh);
  expect_clean(t);
  ASSERT_GT(t.open_edges, 0u);
  const double ox = sphere_->manifest.grid.bounds.centre().x;
  // Samples at x = i + 0.5; the last inside the box is 31.5.
  EXPECT_LE(t.bounds[3] + ox, 31.5 + 1e-4);
  for (const auto& e : t.open) {
    EXPECT_NEAR(e[0] + ox, 31.5, 1e-4);
    EXPECT_NEAR(e[3] + ox, 31.5, 1e-4);
  }
}

TEST_F(IsoSurface, TriangleLimitStopsTheExtraction) {
  const auto req = testing::resolved(sphere_->manifest, "p", kRadius, 4);
  const uint64_t all = run(*sphere_, req).mesh.triangle_count();
  ExtractOptions o;
  o.threads = 2;
  o.max_triangles = all / 2;
  const ExtractResult r = extract(sphere_->manifest, sphere_->pack, req, o);
  EXPECT_EQ(r.status, ExtractStatus::too_many_triangles);
  EXPECT_GT(r.triangles_at_least, all / 2);
  EXPECT_TRUE(r.mesh.indices.empty());
  o.max_triangles = all;
  EXPECT_EQ(extract(sphere_->manifest, sphere_->pack, req, o).status, ExtractStatus::ok);
  // The estimate from the manifest alone is an upper guess for a surface that does not fold.
  EXPECT_GE(estimate_triangles(sphere_->manifest, req), all / 2);
}

TEST_F(IsoSurface, NoSurfaceGivesAValidEmptyFile) {
  const auto req = testing::resolved(sphere_->manifest, "p", 1000, 2);
  const ExtractResult r = run(*sphere_, req);
  EXPECT_EQ(r.mesh.triangle_count(), 0u);
  EXPECT_EQ(r.regions_meshed, 0);
  const std::string glb = iso_glb(sphere_->manifest, req, r);
  EXPECT_EQ(glb.substr(0, 4), "glTF");
}

// A plane crossing the whole domain, in a dataset with halo 0, halo 1 and q16 tiles.
TEST(IsoSeams, PlaneIsOpenOnlyOnTheDomainBoundaryAndTheSameForHalo0And1) {
  testing::TempDir tmp;
  FieldCase c;
  c.area = {{0, 0, 0}, {24, 16, 16}};
  c.region_size = 8;
  c.max_lod = 3;
  c.p = [](const glm::dvec3& x) { return x.x + 0.37 * x.y + 0.21 * x.z + 0.3 * std::sin(x.y * 0.7); };
  std::vector<std::string> files;
  for (int halo : {0, 1}) {
    c.halo = halo;
    const fs::path dir = tmp.path() / (halo ? "halo1" : "halo0");
    testing::build_field(c, dir);
    const auto d = testing::open_dataset(dir);
    const auto req = testing::resolved(d.manifest, "p", 12.5, 3);
    const ExtractResult r = run(d, req);
    files.push_back(iso_glb(d.manifest, req, r));
    const Topology t = testing::topology(r.mesh);
    expect_clean(t);
    EXPECT_EQ(t.euler, 1);  // a disc
    const glm::dvec3 o = d.manifest.grid.bounds.centre();
    // Outermost samples: 0.5 and 23.5 / 15.5 (voxels of 1 m at LoD 3).
    for (const auto& e : t.open) {
      bool boundary = false;
      for (int k = 0; k < 2; ++k)
        for (int a = 0; a < 3; ++a) {
          const double x = e[static_cast<size_t>(3 * k + a)] + o[a];
          const double last = c.area.max[a] - 0.5;
          if (std::abs(x - 0.5) < 1e-4 || std::abs(x - last) < 1e-4) boundary = true;
        }
      EXPECT_TRUE(boundary) << e[0] + o.x << " " << e[1] + o.y << " " << e[2] + o.z;
    }
  }
  EXPECT_EQ(files[0], files[1]);
}

// Lossy q16 tiles quantise each tile in its own range: the seams still close, because every
// sample is read from the region that owns it.
TEST(IsoSeams, Q16SphereIsStillClosed) {
  testing::TempDir tmp;
  FieldCase c = sphere_case();
  c.encoding = Encoding::q16;
  c.max_lod = 3;
  testing::build_field(c, tmp.path() / "q16");
  const auto d = testing::open_dataset(tmp.path() / "q16");
  const ExtractResult r = run(d, testing::resolved(d.manifest, "p", kRadius, 3));
  const Topology t = testing::topology(r.mesh);
  EXPECT_EQ(t.open_edges, 0u);
  EXPECT_EQ(t.euler, 2);
  expect_clean(t);
}

// Noise over a coarse sphere: many ambiguous faces and saddles, every one shared by two
// cubes that must cut it alike.
TEST(IsoSeams, NoisyFieldIsClosedInsideTheDomain) {
  testing::TempDir tmp;
  FieldCase c;
  c.area = {{0, 0, 0}, {16, 16, 16}};
  c.region_size = 4;
  c.max_lod = 2;
  c.p = [](const glm::dvec3& x) {
    const double h = std::sin(x.x * 12.9898 + x.y * 78.233 + x.z * 37.719) * 43758.5453;
    return glm::length(x - glm::dvec3(8.1, 7.9, 8.2)) + 2.5 * (h - std::floor(h) - 0.5);
  };
  testing::build_field(c, tmp.path() / "noise");
  const auto d = testing::open_dataset(tmp.path() / "noise");
  for (double value : {4.0, 5.5}) {
    const ExtractResult r = run(d, testing::resolved(d.manifest, "p", value, 2));
    ASSERT_GT(r.mesh.triangle_count(), 100u);
    const Topology t = testing::topology(r.mesh);
    EXPECT_EQ(t.open_edges, 0u) << value;
    EXPECT_EQ(t.overused_edges, 0u);
    EXPECT_EQ(t.misoriented_edges, 0u);
    EXPECT_EQ(t.repeated_vertex, 0u);
    EXPECT_EQ(t.zero_area, 0u);
  }
}

// A region without data: the surface stops in the cubes next to it, and nowhere else.
TEST(IsoSeams, SurfaceIsOpenOnlyNextToARegionWithoutData) {
  testing::TempDir tmp;
  FieldCase c = sphere_case();
  c.max_lod = 3;
  const Box hole{{32, 32, 32}, {48, 48, 48}};  // region (2, 2, 2): the sphere crosses it
  c.skip = [&](const glm::dvec3& x) {
    return x.x >= hole.min.x && x.x < hole.max.x && x.y >= hole.min.y && x.y < hole.max.y && x.z >= hole.min.z &&
           x.z < hole.max.z;
  };
  testing::build_field(c, tmp.path() / "hole");
  const auto d = testing::open_dataset(tmp.path() / "hole");
  ASSERT_EQ(d.manifest.empty_regions.size(), 1u);
  const ExtractResult r = run(d, testing::resolved(d.manifest, "p", kRadius, 3));
  const Topology t = testing::topology(r.mesh);
  expect_clean(t);
  ASSERT_GT(t.open_edges, 0u);
  const glm::dvec3 o = d.manifest.grid.bounds.centre();
  const double h = 2;  // voxel at LoD 3
  for (const auto& e : t.open)
    for (int k = 0; k < 2; ++k)
      for (int a = 0; a < 3; ++a) {
        const double x = e[static_cast<size_t>(3 * k + a)] + o[a];
        EXPECT_GE(x, hole.min[a] - h - 1e-4);
        EXPECT_LE(x, hole.max[a] + h + 1e-4);
      }
}

}  // namespace
}  // namespace cfdtiles::iso

namespace cfdtiles::iso {
namespace {

// A tile whose bytes were changed after the build: the extraction stops and names it.
TEST(IsoDamage, ChangedTileBytesAreReportedNotMeshed) {
  testing::TempDir tmp;
  FieldCase c = sphere_case();
  c.max_lod = 2;
  testing::build_field(c, tmp.path() / "ds");
  {
    std::fstream f(tmp.path() / "ds" / "tiles.pack", std::ios::in | std::ios::out | std::ios::binary);
    f.seekg(0, std::ios::end);
    const auto size = static_cast<std::streamoff>(f.tellg());
    for (std::streamoff at = 100; at < size; at += 997) {
      f.seekp(at);
      f.put('\x5a');
    }
  }
  const auto d = testing::open_dataset(tmp.path() / "ds");
  ExtractOptions o;
  const ExtractResult r = extract(d.manifest, d.pack, testing::resolved(d.manifest, "p", kRadius, 2), o);
  EXPECT_EQ(r.status, ExtractStatus::damaged);
  EXPECT_NE(r.error.find("tile "), std::string::npos) << r.error;
  EXPECT_TRUE(r.mesh.indices.empty());
}

}  // namespace
}  // namespace cfdtiles::iso

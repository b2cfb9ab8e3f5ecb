// cfdtiles-synth: the written mesh is valid OpenFOAM (counts, order, orientation, closedness), its fields
// are the documented analytic functions at OpenFOAM's cell centres, and every format variant holds the
// same mesh.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "analytic.hpp"
#include "foam_case_reader.hpp"

using namespace synth_test;

namespace {

const std::string kShape = "--cells 14,12,8 --buildings 3 --refine-box auto --grading 2,1,3 --seed 7 -q";

void check_mesh_invariants(const Mesh& m) {
  const int64_t n_faces = m.faces();
  const int64_t n_internal = static_cast<int64_t>(m.neighbour.size());
  ASSERT_EQ(static_cast<int64_t>(m.face_offsets.size()), n_faces + 1);
  EXPECT_EQ(m.owner_header.note, "nPoints:" + std::to_string(m.points.size()) +
                                     "  nCells:" + std::to_string(m.n_cells) + "  nFaces:" + std::to_string(n_faces) +
                                     "  nInternalFaces:" + std::to_string(n_internal));
  // Patches tile [nInternal, nFaces) in order.
  int64_t start = n_internal;
  for (const PatchInfo& p : m.patches) {
    EXPECT_EQ(p.start, start) << p.name;
    start += p.n_faces;
  }
  EXPECT_EQ(start, n_faces);
  // Upper-triangular internal faces: owner < neighbour, sorted by owner then neighbour.
  for (int64_t f = 0; f < n_internal; ++f) {
    ASSERT_LT(m.owner[f], m.neighbour[f]) << "face " << f;
    if (f > 0) {
      ASSERT_TRUE(m.owner[f - 1] < m.owner[f] || (m.owner[f - 1] == m.owner[f] && m.neighbour[f - 1] < m.neighbour[f]))
          << "face " << f << " breaks upper-triangular order";
    }
  }
  // Labels in range and every point used.
  std::vector<char> used(m.points.size(), 0);
  for (int64_t l : m.face_labels) {
    ASSERT_GE(l, 0);
    ASSERT_LT(l, static_cast<int64_t>(m.points.size()));
    used[l] = 1;
  }
  EXPECT_EQ(std::count(used.begin(), used.end(), 0), 0) << "unused points";
  // Closed cells with outward-oriented faces: the area vectors of each cell sum to zero, and the
  // owner-to-neighbour normal points from the owner's centre towards the neighbour's.
  std::vector<Vec> centres, area_sum;
  cell_geometry(m, centres, area_sum);
  for (int64_t c = 0; c < m.n_cells; ++c)
    for (int k = 0; k < 3; ++k) ASSERT_NEAR(area_sum[c][k], 0.0, 1e-9 * 1e4) << "cell " << c << " is open";
  for (int64_t f = 0; f < n_internal; ++f) {
    Vec fc, fa;
    face_geometry(m, f, fc, fa);
    ASSERT_GT(dot(fa, sub(centres[m.neighbour[f]], centres[m.owner[f]])), 0.0) << "face " << f << " points backwards";
  }
  for (int64_t f = n_internal; f < n_faces; ++f) {
    Vec fc, fa;
    face_geometry(m, f, fc, fa);
    ASSERT_GT(dot(fa, sub(fc, centres[m.owner[f]])), 0.0) << "boundary face " << f << " points inwards";
  }
}

std::vector<int> faces_per_cell(const Mesh& m) {
  std::vector<int> n(static_cast<size_t>(m.n_cells), 0);
  for (int64_t o : m.owner) ++n[o];
  for (int64_t c : m.neighbour) ++n[c];
  return n;
}

}  // namespace

TEST(SynthMesh, AsciiCaseIsValidOpenFoamWithPolyhedraAndBuildings) {
  TempDir dir("ascii");
  ASSERT_EQ(run_synth(dir.str("case") + " --format ascii " + kShape), 0);
  const Mesh m = read_mesh(dir.path / "case");
  EXPECT_FALSE(m.points_header.binary);
  check_mesh_invariants(m);
  const std::vector<int> nf = faces_per_cell(m);
  EXPECT_GT(std::count(nf.begin(), nf.end(), 6), 0);
  EXPECT_GT(std::count_if(nf.begin(), nf.end(), [](int n) { return n >= 9; }), 0) << "no split-hex polyhedra";
  std::set<std::string> names;
  for (const PatchInfo& p : m.patches) names.insert(p.name + ":" + p.type);
  EXPECT_EQ(names, (std::set<std::string>{"inlet:patch", "outlet:patch", "sides:patch", "top:patch", "ground:wall",
                                          "buildings:wall"}));
  for (const PatchInfo& p : m.patches) EXPECT_GT(p.n_faces, 0) << p.name;
  // Some faces of coarse cells next to split ones carry hanging nodes on their edges.
  int64_t longest = 0;
  for (size_t f = 0; f + 1 < m.face_offsets.size(); ++f)
    longest = std::max(longest, m.face_offsets[f + 1] - m.face_offsets[f]);
  EXPECT_GT(longest, 4);
}

TEST(SynthMesh, FieldsAreTheAnalyticFunctionsAtOpenFoamCellCentres) {
  TempDir dir("fields");
  ASSERT_EQ(run_synth(dir.str("case") + " --format ascii --origin -100,-80,0 --size 200,160,100 " + kShape), 0);
  const Mesh m = read_mesh(dir.path / "case");
  std::vector<Vec> centres, sums;
  cell_geometry(m, centres, sums);
  const std::vector<double> p = read_internal_field(dir.path / "case" / "1" / "p", 1);
  const std::vector<double> u = read_internal_field(dir.path / "case" / "1" / "U", 3);
  ASSERT_EQ(p.size(), centres.size());
  ASSERT_EQ(u.size(), 3 * centres.size());
  cfdtiles::synth::analytic::Domain d{{-100, -80, 0}, {200, 160, 100}};
  for (size_t c = 0; c < centres.size(); ++c) {
    ASSERT_NEAR(p[c], cfdtiles::synth::analytic::pressure(d, centres[c][0], centres[c][1], centres[c][2]), 1e-12);
    const auto e = cfdtiles::synth::analytic::velocity(d, centres[c][0], centres[c][1], centres[c][2]);
    for (int k = 0; k < 3; ++k) ASSERT_NEAR(u[3 * c + k], e[k], 1e-12) << "cell " << c;
  }
}

TEST(SynthMesh, EveryFormatVariantHoldsTheSameMeshAndFields) {
  TempDir dir("variants");
  ASSERT_EQ(run_synth(dir.str("ref") + " --format ascii " + kShape), 0);
  const Mesh ref = read_mesh(dir.path / "ref");
  const std::vector<double> ref_p = read_internal_field(dir.path / "ref" / "1" / "p", 1);
  for (const std::string variant :
       {"--format binary", "--format binary --label-bits 64", "--format binary --gzip", "--format ascii --gzip"}) {
    SCOPED_TRACE(variant);
    fs::remove_all(dir.path / "v");
    ASSERT_EQ(run_synth(dir.str("v") + " " + variant + " " + kShape), 0);
    const bool gz = variant.find("gzip") != std::string::npos;
    EXPECT_EQ(fs::exists(dir.path / "v" / "constant" / "polyMesh" / "faces.gz"), gz);
    const Mesh m = read_mesh(dir.path / "v");
    EXPECT_EQ(m.points_header.binary, variant.find("binary") != std::string::npos);
    EXPECT_EQ(m.points, ref.points);
    EXPECT_EQ(m.face_offsets, ref.face_offsets);
    EXPECT_EQ(m.face_labels, ref.face_labels);
    EXPECT_EQ(m.owner, ref.owner);
    EXPECT_EQ(m.neighbour, ref.neighbour);
    EXPECT_EQ(read_internal_field(dir.path / "v" / "1" / "p", 1), ref_p);
  }
}

TEST(SynthMesh, SinglePrecisionWritesFloatValuedCoordinates) {
  TempDir dir("float");
  ASSERT_EQ(run_synth(dir.str("b") + " --format binary --scalar-bits 32 " + kShape), 0);
  ASSERT_EQ(run_synth(dir.str("a") + " --format ascii --scalar-bits 32 " + kShape), 0);
  const Mesh b = read_mesh(dir.path / "b");
  const Mesh a = read_mesh(dir.path / "a");
  EXPECT_EQ(b.points_header.scalar_bytes, 4);
  EXPECT_EQ(a.points, b.points);
  check_mesh_invariants(b);
}

TEST(SynthMesh, OffsetShiftsPointsButNotFields) {
  TempDir dir("offset");
  ASSERT_EQ(run_synth(dir.str("a") + " " + kShape), 0);
  ASSERT_EQ(run_synth(dir.str("b") + " --offset 500000,5700000,10 " + kShape), 0);
  const Mesh a = read_mesh(dir.path / "a");
  const Mesh b = read_mesh(dir.path / "b");
  ASSERT_EQ(a.points.size(), b.points.size());
  const Vec off{500000, 5700000, 10};
  for (size_t i = 0; i < a.points.size(); ++i)
    for (int k = 0; k < 3; ++k) ASSERT_NEAR(b.points[i][k] - off[k], a.points[i][k], 1e-8);
  const auto pa = read_internal_field(dir.path / "a" / "1" / "p", 1);
  const auto pb = read_internal_field(dir.path / "b" / "1" / "p", 1);
  ASSERT_EQ(pa.size(), pb.size());
  for (size_t i = 0; i < pa.size(); ++i) ASSERT_NEAR(pa[i], pb[i], 1e-9);
}

TEST(SynthMesh, TargetCellsChoosesProportionalResolution) {
  TempDir dir("target");
  std::string log;
  ASSERT_EQ(run_synth(dir.str("c") + " --target-cells 8000 --size 400,200,100", &log), 0);
  // 8000 cells over 400x200x100 -> 40 x 20 x 10.
  EXPECT_NE(log.find(": 8000 cells,"), std::string::npos) << log;
  const Mesh m = read_mesh(dir.path / "c");
  EXPECT_EQ(m.n_cells, 8000);
  EXPECT_EQ(m.points.size(), 41u * 21u * 11u);
}

TEST(SynthMesh, GradingIsGeometricWithTheRequestedLastToFirstRatio) {
  TempDir dir("grading");
  ASSERT_EQ(run_synth(dir.str("c") + " --format ascii --cells 5,1,1 --size 10,1,1 --grading 4,1,1 -q"), 0);
  const Mesh m = read_mesh(dir.path / "c");
  std::set<double> xs;
  for (const Vec& p : m.points) xs.insert(p[0]);
  ASSERT_EQ(xs.size(), 6u);
  const std::vector<double> x(xs.begin(), xs.end());
  EXPECT_DOUBLE_EQ(x.front(), 0.0);
  EXPECT_DOUBLE_EQ(x.back(), 10.0);
  const double r = std::pow(4.0, 0.25);
  for (int i = 1; i < 5; ++i) EXPECT_NEAR((x[i + 1] - x[i]) / (x[i] - x[i - 1]), r, 1e-12);
}

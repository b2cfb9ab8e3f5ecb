// Whole cases written by the test: every format variant gives the same centres and fields,
// the centres equal an independent implementation of OpenFOAM's definition, the spill path
// (tiny memory budget) equals the in-memory one, times sort numerically, decomposed cases
// equal their reconstructed twin, and a collated folder without a mesh is refused.
#include "cfdtiles/foam/case.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <glm/geometric.hpp>
#include <iterator>

#include "case_writer.hpp"
#include "test_files.hpp"

namespace cfdtiles::foam {
namespace {

using testing::TempDir;
using testing::TestMesh;
using testing::Variant;

std::vector<glm::dvec3> centres_of(const Piece& p, ReadOptions opt = {}) {
  auto s = p.centres(opt);
  std::vector<glm::dvec3> out, chunk;
  while (s->next(chunk, 5)) {
    EXPECT_EQ(s->first_cell(), static_cast<int64_t>(out.size()));
    out.insert(out.end(), chunk.begin(), chunk.end());
  }
  return out;
}

std::vector<double> values_of(const Piece& p, const std::string& t, const std::string& name) {
  auto s = p.field(t, name);
  std::vector<double> out, chunk;
  while (s->next(chunk, 3)) out.insert(out.end(), chunk.begin(), chunk.end());
  return out;
}

void expect_near(const std::vector<glm::dvec3>& a, const std::vector<glm::dvec3>& b, double tol) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) EXPECT_LT(glm::length(a[i] - b[i]), tol) << "cell " << i;
}

std::vector<Variant> all_variants() {
  std::vector<Variant> out;
  for (bool binary : {false, true})
    for (int lb : {32, 64})
      for (int sb : {32, 64})
        for (int gz : {0, 1, 2}) {
          Variant v;
          v.binary = binary;
          v.label_bits = lb;
          v.scalar_bits = sb;
          v.gz = gz == 1;
          v.mixed_gz = gz == 2;
          out.push_back(v);
        }
  Variant a;
  a.binary = true;
  a.write_arch = false;
  a.label_bits = 64;
  a.scalar_bits = 32;
  out.push_back(a);
  a.label_bits = 32;
  a.scalar_bits = 64;
  out.push_back(a);
  Variant fl;
  fl.binary = true;
  fl.compact = false;
  out.push_back(fl);
  Variant in;
  in.inline_counts = true;
  out.push_back(in);
  return out;
}

TEST(CaseVariants, EveryFormatGivesIdenticalCentresAndFields) {
  auto mesh = testing::hex_block(3, 2, 2);
  auto ref = testing::reference_centres(mesh);
  std::vector<glm::dvec3> base_c;
  std::vector<double> base_p, base_u;
  for (const Variant& v : all_variants()) {
    SCOPED_TRACE(v.name());
    TempDir dir;
    testing::write_case(dir.path(), mesh, v);
    Case c = Case::open(dir.path());
    const Piece& p = c.piece(0);
    EXPECT_EQ(p.mesh().n_cells, 12);
    if (v.binary) {  // ascii files have no widths: the defaults 32/64 are reported
      EXPECT_EQ(p.mesh().label_bits, v.label_bits);
      EXPECT_EQ(p.mesh().scalar_bits, v.scalar_bits);
    }
    EXPECT_EQ(p.mesh().format, v.binary ? "binary" : "ascii");
    auto cc = centres_of(p);
    auto pv = values_of(p, "1", "p");
    auto uv = values_of(p, "1", "U");
    auto tv = values_of(p, "1", "T");
    ASSERT_EQ(tv.size(), 12u);
    EXPECT_EQ(tv[7], 300.0);
    expect_near(cc, ref, 1e-13);
    if (base_c.empty()) {
      base_c = cc;
      base_p = pv;
      base_u = uv;
      continue;
    }
    ASSERT_EQ(cc.size(), base_c.size());
    for (size_t i = 0; i < cc.size(); ++i) EXPECT_EQ(cc[i], base_c[i]) << "cell " << i;
    EXPECT_EQ(pv, base_p);
    EXPECT_EQ(uv, base_u);
  }
  EXPECT_EQ(base_p[5], 1.25);
  EXPECT_EQ(base_u[3 * 5 + 1], -5.0);
}

// The bounds are the exact extremes of the points file, wherever in it they lie, in binary and
// gzip; a truncated points file fails with a message that says so.
TEST(CaseVariants, PointBoundsAreTheExactExtremesAndATruncatedFileFails) {
  auto mesh = testing::hex_block(20, 20, 20);
  // Extremes inside the list (the box corners are its first and last points).
  const size_t n = mesh.points.size();
  mesh.points[n / 2 + 11] = {-1.5, 100.25, -2};
  mesh.points[n / 3 + 7] = {200, -3.125, 150.5};
  glm::dvec3 lo(INFINITY), hi(-INFINITY);
  for (const auto& p : mesh.points) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  Variant binary;
  binary.binary = true;
  Variant gz = binary;
  gz.gz = true;
  for (const Variant& v : {binary, gz}) {
    SCOPED_TRACE(v.name());
    TempDir dir;
    testing::write_case(dir.path(), mesh, v);
    const Bounds b = Case::open(dir.path()).point_bounds();
    EXPECT_EQ(b.min, lo);
    EXPECT_EQ(b.max, hi);
    if (v.binary && !v.gz) {
      const auto points = dir.path() / "constant" / "polyMesh" / "points";
      std::filesystem::resize_file(points, std::filesystem::file_size(points) / 2);
      try {
        Case::open(dir.path()).point_bounds();
        ADD_FAILURE() << "a truncated points file gave bounds";
      } catch (const FoamError& e) {
        EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
      }
    }
  }
}

TEST(CaseVariants, TinyMemoryBudgetSpillsAndGivesTheSameCentres) {
  auto mesh = testing::hex_block(10, 9, 8);
  TempDir dir;
  Variant v;
  v.binary = true;
  testing::write_case(dir.path(), mesh, v);
  Case c = Case::open(dir.path());
  auto in_memory = centres_of(c.piece(0));
  ReadOptions small;
  small.memory_budget = 16 << 10;  // far below the mesh: many cell ranges, spilled to temp files
  small.temp_dir = dir.path();
  auto spilled = centres_of(c.piece(0), small);
  ASSERT_EQ(in_memory.size(), 720u);
  EXPECT_EQ(spilled, in_memory);
  expect_near(in_memory, testing::reference_centres(mesh), 1e-12);
  // Vertex average through the same spill path.
  small.centres = CentreMethod::vertex_average;
  expect_near(centres_of(c.piece(0), small), testing::reference_vertex_average(mesh), 1e-12);
}

// The binary reader streams meshes in OpenFOAM's upper-triangular face order in one pass and
// falls back to the general (any order) stream when the order turns out to be broken: early
// (first chunk), late (after ranges were handed out: > 32768 internal faces), or by a face
// whose neighbour is below its owner. Every way gives OpenFOAM's centres.
TestMesh with_faces_swapped(TestMesh m, size_t a, size_t b) {
  std::swap(m.faces[a], m.faces[b]);
  std::swap(m.owner[a], m.owner[b]);
  std::swap(m.neighbour[a], m.neighbour[b]);
  return m;
}

TEST(CentreStreams, BrokenFaceOrderFallsBackToTheGeneralStream) {
  const auto base = testing::hex_block(40, 40, 22, true);  // 35,200 cells, 102,960 internal faces
  const size_t n_int = base.neighbour.size();
  ASSERT_GT(n_int, 3u * 32768);
  std::vector<std::pair<std::string, TestMesh>> meshes;
  meshes.emplace_back("ordered", base);
  meshes.emplace_back("swap at the start", with_faces_swapped(base, 0, 5000));
  // Owners of faces n_int-1 and n_int-1-200 differ: the sort breaks in the last chunk.
  meshes.emplace_back("swap at the end", with_faces_swapped(base, n_int - 201, n_int - 1));
  TestMesh flipped = base;  // face 40000 seen from its neighbour: neighbour < owner
  std::swap(flipped.owner[40000], flipped.neighbour[40000]);
  std::reverse(flipped.faces[40000].begin(), flipped.faces[40000].end());
  meshes.emplace_back("flipped face", flipped);
  const auto ref = testing::reference_centres(base);
  for (const auto& [what, mesh] : meshes) {
    SCOPED_TRACE(what);
    TempDir dir;
    Variant v;
    v.binary = true;
    testing::write_case(dir.path(), mesh, v);
    Case c = Case::open(dir.path());
    for (uint64_t budget : {uint64_t{256} << 20, uint64_t{256} << 10}) {
      SCOPED_TRACE("budget " + std::to_string(budget));
      ReadOptions o;
      o.memory_budget = budget;  // 256 KiB: ranges of 64 cells, records spilled
      o.temp_dir = dir.path();
      for (unsigned threads : {1u, 2u}) {
        o.threads = threads;
        expect_near(centres_of(c.piece(0), o), ref, 1e-12);
      }
    }
  }
}

// The ordered stream's output does not depend on its thread count or on its memory budget
// (the same records in the same order whether they stayed in memory or were spilled).
TEST(CentreStreams, OrderedStreamIsIdenticalForAnyThreadCountAndBudget) {
  auto mesh = testing::hex_block(30, 20, 12, true);
  TempDir dir;
  Variant v;
  v.binary = true;
  testing::write_case(dir.path(), mesh, v);
  Case c = Case::open(dir.path());
  ReadOptions one;
  one.threads = 1;
  const auto base = centres_of(c.piece(0), one);
  for (unsigned threads : {2u, 3u, 8u})
    for (uint64_t budget : {uint64_t{256} << 20, uint64_t{64} << 10}) {
      ReadOptions o;
      o.threads = threads;
      o.memory_budget = budget;
      o.temp_dir = dir.path();
      EXPECT_EQ(centres_of(c.piece(0), o), base) << threads << " threads, budget " << budget;
    }
}

TEST(CaseLayout, TimesSortNumericallyAndResolve) {
  TempDir dir;
  testing::write_case(dir.path(), testing::hex_block(1, 1, 1), Variant{}, "0.005");
  for (const char* t : {"400", "1e-05", "0", "100"}) std::filesystem::create_directories(dir / t);
  std::filesystem::create_directories(dir / "0.orig");
  Case c = Case::open(dir.path());
  EXPECT_EQ(c.times(), (std::vector<std::string>{"0", "1e-05", "0.005", "100", "400"}));
  EXPECT_EQ(c.resolve_time(std::nullopt), "0.005");  // the latest that has fields
  EXPECT_EQ(c.resolve_time("5e-3"), "0.005");
  try {
    c.resolve_time("7");
    FAIL() << "no error for a missing time";
  } catch (const FoamError& e) {
    EXPECT_NE(std::string(e.what()).find("times: 0 1e-05 0.005 100 400"), std::string::npos) << e.what();
  }
  auto f = c.fields("0.005");
  ASSERT_EQ(f.size(), 3u);
  EXPECT_EQ(f[0].name, "T");
  EXPECT_TRUE(f[0].uniform);
  EXPECT_EQ(f[1].name, "U");  // sorted by name (byte order)
  EXPECT_EQ(f[1].components, 3);
  EXPECT_EQ(units_from_dimensions(f[1].dimensions), "m s^-1");
}

TEST(CaseLayout, DecomposedEqualsReconstructed) {
  const int nx = 3, ny = 2, nz = 4;
  auto whole = testing::hex_block(nx, ny, nz);
  TempDir dir;
  testing::write_case(dir / "whole", whole, Variant{});
  Variant bin;
  bin.binary = true;
  // processor0 holds layers k < 2, processor1 the rest, in the same cell order.
  testing::write_case(dir / "parts" / "processor0", testing::hex_block(nx, ny, nz, true, 0, 2), bin);
  testing::write_case(dir / "parts" / "processor1", testing::hex_block(nx, ny, nz, true, 2, 4), bin, "1", nx * ny * 2);
  Case a = Case::open(dir / "whole");
  Case b = Case::open(dir / "parts");
  ASSERT_TRUE(b.decomposed());
  ASSERT_EQ(b.piece_count(), 2u);
  EXPECT_EQ(b.mesh_totals().n_cells, a.mesh_totals().n_cells);
  std::vector<glm::dvec3> bc;
  std::vector<double> bp;
  for (size_t i = 0; i < 2; ++i) {
    auto c = centres_of(b.piece(i));
    bc.insert(bc.end(), c.begin(), c.end());
    auto p = values_of(b.piece(i), "1", "p");
    bp.insert(bp.end(), p.begin(), p.end());
  }
  expect_near(bc, centres_of(a.piece(0)), 1e-12);
  EXPECT_EQ(bp, values_of(a.piece(0), "1", "p"));
  bool has_proc = false;
  for (const auto& p : b.piece(0).mesh().patches) has_proc |= p.type == "processor";
  EXPECT_TRUE(has_proc);
}

TEST(CaseLayout, CollatedFolderWithoutMeshIsRefusedClearly) {
  TempDir dir;
  std::filesystem::create_directories(dir / "processors4" / "constant");
  std::filesystem::create_directories(dir / "system");
  try {
    Case::open(dir.path());
    FAIL() << "collated folder without a mesh accepted";
  } catch (const FoamError& e) {
    std::string m = e.what();
    EXPECT_NE(m.find("processors4"), std::string::npos) << m;
    EXPECT_NE(m.find("without constant/polyMesh"), std::string::npos) << m;
  }
}

TEST(CaseLayout, NotACase) {
  TempDir dir;
  EXPECT_THROW(Case::open(dir.path()), FoamError);
  EXPECT_THROW(Case::open(dir / "missing"), FoamError);
}

TEST(CaseLayout, PatchFacesStreamThePatchPolygons) {
  auto mesh = testing::hex_block(2, 2, 2, false);
  TempDir dir;
  testing::write_case(dir.path(), mesh, Variant{});
  Case c = Case::open(dir.path());
  auto s = c.piece(0).patch_faces({0});
  std::vector<glm::dvec3> pts;
  size_t patch = 99, n = 0;
  while (s->next(pts, patch)) {
    EXPECT_EQ(patch, 0u);
    EXPECT_EQ(pts.size(), 4u);
    ++n;
  }
  EXPECT_EQ(n, 24u);  // 6 sides x 4 faces
  Bounds b = c.point_bounds();
  EXPECT_EQ(b.min, glm::dvec3(0.0));
  EXPECT_EQ(b.max, glm::dvec3(2.0));
}

}  // namespace
}  // namespace cfdtiles::foam

namespace cfdtiles::foam {
namespace {

// Reads everything a preprocessor would; returns normally or throws FoamError.
void read_everything(const std::filesystem::path& dir) {
  Case c = Case::open(dir);
  for (size_t i = 0; i < c.piece_count(); ++i) {
    const Piece& p = c.piece(i);
    auto s = p.centres();
    std::vector<glm::dvec3> cc;
    while (s->next(cc, 1000)) {
    }
    for (const auto& f : p.fields("1")) {
      auto fs = p.field("1", f.name);
      std::vector<double> v;
      while (fs->next(v, 1000)) {
      }
    }
  }
}

TEST(Corruption, TruncatedOrFlippedFilesGiveFoamErrorsOnly) {
  auto mesh = testing::hex_block(3, 3, 2);
  for (bool binary : {false, true}) {
    TempDir dir;
    Variant v;
    v.binary = binary;
    testing::write_case(dir.path(), mesh, v);
    ASSERT_NO_THROW(read_everything(dir.path()));
    for (const char* name : {"constant/polyMesh/points", "constant/polyMesh/faces", "constant/polyMesh/owner",
                             "constant/polyMesh/neighbour", "constant/polyMesh/boundary", "1/p", "1/U"}) {
      auto path = dir / name;
      std::string original;
      {
        std::ifstream in(path, std::ios::binary);
        original.assign(std::istreambuf_iterator<char>(in), {});
      }
      int errors = 0;
      for (int k = 1; k <= 24; ++k) {
        size_t at = original.size() * static_cast<size_t>(k) / 25;
        std::string bad = k % 2 ? original.substr(0, at) : original;
        if (k % 2 == 0) bad[at] = static_cast<char>(bad[at] ^ 0x5a);
        testing::write_file(path, bad);
        try {
          read_everything(dir.path());
        } catch (const FoamError&) {
          ++errors;
        }
      }
      testing::write_file(path, original);
      EXPECT_GT(errors, 6) << name << (binary ? " binary" : " ascii");  // every truncation at least
    }
  }
}

}  // namespace
}  // namespace cfdtiles::foam

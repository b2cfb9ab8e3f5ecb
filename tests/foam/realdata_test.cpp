// The reader against real OpenFOAM output in ../shared/testdata (skipped when it is absent):
// our cell centres against the C field OpenFOAM wrote, decomposed against reconstructed.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <glm/geometric.hpp>
#include <map>
#include <memory>
#include <string>

#include "cfdtiles/foam/case.hpp"
#include "subprocess.hpp"
#include "test_files.hpp"

namespace cfdtiles::foam {
namespace {

using testing::TempDir;

// Unpacks a test case once per process; empty path when the test data is not there.
std::filesystem::path unpacked(const std::string& name) {
  static TempDir dir;
  static std::map<std::string, std::filesystem::path> done;
  if (auto it = done.find(name); it != done.end()) return it->second;
  std::filesystem::path tar = std::filesystem::path(CFDTILES_TESTDATA) / (name + ".tar.zst");
  if (!std::filesystem::exists(tar)) return {};
  std::string cmd = "tar --zstd -xf '" + tar.string() + "' -C '" + dir.path().string() + "'";
  if (cfdtiles::testing::run_shell(cmd).status != 0) return {};
  return done[name] = dir.path() / name;
}

#define REQUIRE_CASE(var, name) \
  auto var = unpacked(name);    \
  if (var.empty()) GTEST_SKIP() << name << " test data is not present"

std::vector<glm::dvec3> all_centres(const Piece& p, CentreMethod m = CentreMethod::openfoam) {
  ReadOptions opt;
  opt.centres = m;
  auto s = p.centres(opt);
  std::vector<glm::dvec3> out, chunk;
  while (s->next(chunk, 10000)) {
    EXPECT_EQ(s->first_cell(), static_cast<int64_t>(out.size()));
    out.insert(out.end(), chunk.begin(), chunk.end());
  }
  return out;
}

std::vector<double> all_values(const Piece& p, const std::string& time, const std::string& name) {
  auto s = p.field(time, name);
  std::vector<double> out, chunk;
  while (s->next(chunk, 7777)) out.insert(out.end(), chunk.begin(), chunk.end());
  return out;
}

std::vector<glm::dvec3> as_vectors(const std::vector<double>& v) {
  std::vector<glm::dvec3> out(v.size() / 3);
  for (size_t i = 0; i < out.size(); ++i) out[i] = {v[3 * i], v[3 * i + 1], v[3 * i + 2]};
  return out;
}

// Largest |a-b| / max(|b|, floor) over all cells (vector norms). ASCII files carry 6
// significant digits per number, so the points (and hence our centres) and the C values are
// each known to ~5e-6 of the coordinates' magnitude.
double max_rel_diff(const std::vector<glm::dvec3>& a, const std::vector<glm::dvec3>& b, double floor) {
  double worst = 0;
  for (size_t i = 0; i < a.size(); ++i)
    worst = std::max(worst, glm::length(a[i] - b[i]) / std::max(glm::length(b[i]), floor));
  return worst;
}

TEST(RealData, WindAroundBuildingsAsciiGzCentresMatchC) {
  REQUIRE_CASE(dir, "windAroundBuildings");
  Case c = Case::open(dir);
  ASSERT_FALSE(c.decomposed());
  EXPECT_EQ(c.resolve_time(std::nullopt), "400");
  const Piece& p = c.piece(0);
  EXPECT_EQ(p.mesh().n_cells, 185237);
  EXPECT_EQ(p.mesh().n_faces, 589238);
  EXPECT_EQ(p.mesh().n_internal_faces, 558513);
  EXPECT_EQ(p.mesh().n_points, 218801);
  ASSERT_EQ(p.mesh().patches.size(), 5u);
  EXPECT_EQ(p.mesh().patches[4].name, "buildings");
  EXPECT_EQ(p.mesh().patches[4].n_faces, 22721);
  auto ours = all_centres(p);
  auto of = as_vectors(all_values(p, "400", "C"));
  ASSERT_EQ(ours.size(), of.size());
  // ASCII carries 6 significant digits in points and C; the floor keeps near-zero
  // components from dominating (domain ~ 300 m).
  double rel = max_rel_diff(ours, of, 1.0);
  EXPECT_LT(rel, 1e-5) << "max relative difference to OpenFOAM's C";
  // The vertex average is a different definition: it must fail the same comparison.
  auto va = all_centres(p, CentreMethod::vertex_average);
  EXPECT_GT(max_rel_diff(va, of, 1.0), 1e-3);
}

TEST(RealData, DecomposedBinaryCentresMatchCTo1e9) {
  REQUIRE_CASE(dir, "windAroundBuildings-decomposed");
  Case c = Case::open(dir);
  ASSERT_TRUE(c.decomposed());
  ASSERT_EQ(c.piece_count(), 3u);
  EXPECT_EQ(c.piece(0).mesh().format, "binary");
  EXPECT_EQ(c.mesh_totals().n_cells, 185237);
  for (size_t i = 0; i < c.piece_count(); ++i) {
    const Piece& p = c.piece(i);
    auto ours = all_centres(p);
    auto of = as_vectors(all_values(p, "400", "C"));
    ASSERT_EQ(ours.size(), of.size());
    double worst = 0;
    for (size_t k = 0; k < ours.size(); ++k)
      worst = std::max(worst, glm::length(ours[k] - of[k]) / std::max(glm::length(of[k]), 1e-30));
    EXPECT_LT(worst, 1e-9) << "processor" << i;
  }
}

TEST(RealData, DecomposedMatchesReconstructedByCentre) {
  REQUIRE_CASE(whole, "windAroundBuildings");
  REQUIRE_CASE(parts, "windAroundBuildings-decomposed");
  Case a = Case::open(whole);
  Case b = Case::open(parts);
  // Key every reconstructed cell by its C as written (6 significant digits).
  auto key = [](const glm::dvec3& v) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "%.6g %.6g %.6g", v.x, v.y, v.z);
    return std::string(buf);
  };
  std::map<std::string, size_t> cell_of;
  auto ca = as_vectors(all_values(a.piece(0), "400", "C"));
  for (size_t i = 0; i < ca.size(); ++i) cell_of.emplace(key(ca[i]), i);
  auto pa = all_values(a.piece(0), "400", "p");
  auto ua = all_values(a.piece(0), "400", "U");
  size_t matched = 0, total = 0;
  double worst = 0;
  for (size_t i = 0; i < b.piece_count(); ++i) {
    auto cb = all_centres(b.piece(i));
    auto pb = all_values(b.piece(i), "400", "p");
    auto ub = all_values(b.piece(i), "400", "U");
    ASSERT_EQ(pb.size(), cb.size());
    for (size_t k = 0; k < cb.size(); ++k, ++total) {
      auto it = cell_of.find(key(cb[k]));
      if (it == cell_of.end()) continue;
      ++matched;
      worst = std::max(worst, std::abs(pb[k] - pa[it->second]) / std::max(std::abs(pa[it->second]), 1e-3));
      for (int d = 0; d < 3; ++d)
        worst = std::max(
            worst, std::abs(ub[3 * k + d] - ua[3 * it->second + d]) / std::max(std::abs(ua[3 * it->second + d]), 1e-3));
    }
  }
  EXPECT_EQ(total, ca.size());
  EXPECT_GT(matched, total * 99 / 100) << "cells matched by centre";
  EXPECT_LT(worst, 1e-5);
}

TEST(RealData, PitzDaily2D) {
  REQUIRE_CASE(dir, "pitzDaily");
  Case c = Case::open(dir);
  EXPECT_EQ(c.times().front(), "0");
  EXPECT_EQ(c.resolve_time(std::nullopt), "282");
  const Piece& p = c.piece(0);
  EXPECT_EQ(p.mesh().n_cells, 12225);
  bool has_empty = false;
  for (const auto& patch : p.mesh().patches) has_empty |= patch.type == "empty";
  EXPECT_TRUE(has_empty);
  auto ours = all_centres(p);
  auto of = as_vectors(all_values(p, "282", "C"));
  EXPECT_LT(max_rel_diff(ours, of, 1e-2), 1e-5);
  // 0/ holds uniform fields: they read as one value per cell.
  auto u0 = all_values(p, "0", "U");
  ASSERT_EQ(u0.size(), 3u * 12225u);
  auto fields = c.fields("282");
  bool has_p = false;
  for (const auto& f : fields) has_p |= f.name == "p" && f.cls == "volScalarField" && f.dimensions[1] == 2;
  EXPECT_TRUE(has_p);
}

}  // namespace
}  // namespace cfdtiles::foam

// cfdtiles-synth: whole-case behaviour: determinism, decomposition, NaN cells, the 0/ directory,
// parameter errors, and OpenFOAM's own checkMesh when it is installed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "analytic.hpp"
#include "foam_case_reader.hpp"

using namespace synth_test;

namespace {

const std::string kShape = "--cells 16,10,8 --buildings 3 --refine-box auto --seed 3 -q";

std::map<std::string, std::string> all_files(const fs::path& root) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(root))
    if (e.is_regular_file()) {
      std::ifstream in(e.path(), std::ios::binary);
      out[fs::relative(e.path(), root).string()] = std::string(std::istreambuf_iterator<char>(in), {});
    }
  return out;
}

}  // namespace

TEST(SynthCase, SameSeedGivesIdenticalBytesAndAnotherSeedMovesBuildings) {
  TempDir dir("determinism");
  ASSERT_EQ(run_synth(dir.str("a") + " --gzip --decompose 2 " + kShape), 0);
  ASSERT_EQ(run_synth(dir.str("b") + " --gzip --decompose 2 " + kShape + " --threads 1"), 0);
  const auto a = all_files(dir.path / "a");
  EXPECT_GT(a.size(), 10u);
  EXPECT_TRUE(a == all_files(dir.path / "b"));
  ASSERT_EQ(run_synth(dir.str("c") + " --gzip --decompose 2 " + kShape + " --seed 4"), 0);
  EXPECT_NE(all_files(dir.path / "c").at("processor0/constant/polyMesh/faces.gz"),
            a.at("processor0/constant/polyMesh/faces.gz"));
}

TEST(SynthCase, DecompositionPartitionsTheCellsWithMatchingProcessorPatches) {
  TempDir dir("decompose");
  ASSERT_EQ(run_synth(dir.str("whole") + " --format ascii " + kShape), 0);
  ASSERT_EQ(run_synth(dir.str("split") + " --format binary --decompose 3 " + kShape), 0);
  const Mesh whole = read_mesh(dir.path / "whole");
  std::vector<Mesh> procs;
  std::vector<double> p_all;
  int64_t cells = 0;
  for (int p = 0; p < 3; ++p) {
    const fs::path pdir = dir.path / "split" / ("processor" + std::to_string(p));
    procs.push_back(read_mesh(pdir));
    cells += procs.back().n_cells;
    const auto pv = read_internal_field(pdir / "1" / "p", 1);
    EXPECT_EQ(static_cast<int64_t>(pv.size()), procs.back().n_cells);
    p_all.insert(p_all.end(), pv.begin(), pv.end());
  }
  EXPECT_EQ(cells, whole.n_cells);
  // The same field values, in another order.
  std::vector<double> p_whole = read_internal_field(dir.path / "whole" / "1" / "p", 1);
  std::sort(p_whole.begin(), p_whole.end());
  std::sort(p_all.begin(), p_all.end());
  EXPECT_EQ(p_whole, p_all);
  // Internal faces of the whole = internal faces of the parts + one per processor-face pair; boundary
  // faces of the whole = the parts' non-processor boundary faces.
  int64_t internal = 0, proc_faces = 0, physical = 0;
  for (const Mesh& m : procs) {
    internal += static_cast<int64_t>(m.neighbour.size());
    for (const PatchInfo& pi : m.patches) (pi.type == "processor" ? proc_faces : physical) += pi.n_faces;
  }
  EXPECT_EQ(internal + proc_faces / 2, static_cast<int64_t>(whole.neighbour.size()));
  EXPECT_EQ(physical, whole.faces() - static_cast<int64_t>(whole.neighbour.size()));
  // procBoundaryAtoB and procBoundaryBtoA list the same faces in the same order, B's reversed about
  // their first point (as decomposePar writes them).
  for (int a = 0; a + 1 < 3; ++a) {
    const Mesh& ma = procs[a];
    const Mesh& mb = procs[a + 1];
    auto find = [](const Mesh& m, int other) {
      for (const PatchInfo& pi : m.patches)
        if (pi.type == "processor" && pi.neighb_proc == other) return pi;
      return PatchInfo{};
    };
    const PatchInfo pa = find(ma, a + 1), pb = find(mb, a);
    ASSERT_GT(pa.n_faces, 0);
    ASSERT_EQ(pa.n_faces, pb.n_faces);
    EXPECT_EQ(pa.name, "procBoundary" + std::to_string(a) + "to" + std::to_string(a + 1));
    EXPECT_EQ(pb.my_proc, a + 1);
    for (int64_t i = 0; i < pa.n_faces; ++i) {
      const int64_t fa = pa.start + i, fb = pb.start + i;
      const int64_t na = ma.face_offsets[fa + 1] - ma.face_offsets[fa];
      ASSERT_EQ(na, mb.face_offsets[fb + 1] - mb.face_offsets[fb]) << "pair " << i;
      for (int64_t q = 0; q < na; ++q) {
        const Vec& xa = ma.points[ma.face_labels[ma.face_offsets[fa] + q]];
        const Vec& xb = mb.points[mb.face_labels[mb.face_offsets[fb] + (q == 0 ? 0 : na - q)]];
        ASSERT_EQ(xa, xb) << "pair " << i << " point " << q;
      }
    }
  }
}

TEST(SynthCase, ProcessorPatchValuesAreTheAnalyticFieldAtFaceCentres) {
  TempDir dir("procvalues");
  ASSERT_EQ(run_synth(dir.str("c") + " --format binary --decompose 2 " + kShape), 0);
  const fs::path pdir = dir.path / "c" / "processor1";
  const Mesh m = read_mesh(pdir);
  const PatchInfo patch = m.patches.back();
  ASSERT_EQ(patch.name, "procBoundary1to0");
  const std::string s = slurp(pdir / "1" / "p");
  Header h;
  parse_header(s, h);
  size_t pos = s.find("List<scalar>", s.find(patch.name, s.find("boundaryField"))) + 12;
  const std::vector<double> values = ListReader(s, h).scalars(pos, 1);
  ASSERT_EQ(static_cast<int64_t>(values.size()), patch.n_faces);
  const cfdtiles::synth::analytic::Domain d{{0, 0, 0}, {200, 160, 100}};
  for (int64_t i = 0; i < patch.n_faces; ++i) {
    Vec c, a;
    face_geometry(m, patch.start + i, c, a);
    ASSERT_NEAR(values[i], cfdtiles::synth::analytic::pressure(d, c[0], c[1], c[2]), 1e-12) << "face " << i;
  }
}

TEST(SynthCase, NanCellsAndZeroDirectory) {
  TempDir dir("nan");
  ASSERT_EQ(run_synth(dir.str("c") + " --format ascii --nan-cells 5 --zero-dir " + kShape), 0);
  const auto p = read_internal_field(dir.path / "c" / "1" / "p", 1);
  EXPECT_EQ(std::count_if(p.begin(), p.end(), [](double v) { return std::isnan(v); }), 5);
  const std::string zero = slurp(dir.path / "c" / "0" / "U");
  EXPECT_NE(zero.find("internalField   uniform (0 0 0);"), std::string::npos);
  EXPECT_NE(slurp(dir.path / "c" / "0" / "p").find("internalField   uniform 0;"), std::string::npos);
}

// --times N: N time folders; the first is what a single time writes, each later one moves
// the pattern (p differs) and scales the wind (Ux x (1 + k/20)).
TEST(SynthCase, SeveralTimesEachWithItsOwnFields) {
  TempDir dir("times");
  ASSERT_EQ(run_synth(dir.str("one") + " --format ascii --time 0.5 " + kShape), 0);
  ASSERT_EQ(run_synth(dir.str("three") + " --format ascii --time 0.5 --times 3 " + kShape), 0);
  for (const char* t : {"0.5", "1.5", "2.5"}) EXPECT_TRUE(fs::exists(dir.path / "three" / t / "p")) << t;
  EXPECT_FALSE(fs::exists(dir.path / "three" / "3.5"));
  EXPECT_EQ(slurp(dir.path / "three" / "0.5" / "p"), slurp(dir.path / "one" / "0.5" / "p"));
  EXPECT_EQ(slurp(dir.path / "three" / "0.5" / "U"), slurp(dir.path / "one" / "0.5" / "U"));
  const auto p0 = read_internal_field(dir.path / "three" / "0.5" / "p", 1);
  const auto p2 = read_internal_field(dir.path / "three" / "2.5" / "p", 1);
  ASSERT_EQ(p0.size(), p2.size());
  size_t differ = 0;
  for (size_t i = 0; i < p0.size(); ++i) differ += p0[i] != p2[i];
  EXPECT_GT(differ, p0.size() * 9 / 10);
  const auto u0 = read_internal_field(dir.path / "three" / "0.5" / "U", 3);
  const auto u1 = read_internal_field(dir.path / "three" / "1.5" / "U", 3);
  for (size_t i = 0; i < u0.size(); i += 3) ASSERT_NEAR(u1[i], 1.05 * u0[i], 1e-12 * (1 + std::fabs(u0[i]))) << i;
  EXPECT_NE(run_synth(dir.str("bad") + " --times 0 " + kShape), 0);
  EXPECT_NE(run_synth(dir.str("bad") + " --times 3 --no-fields " + kShape), 0);
}

TEST(SynthCase, NoFieldsWritesOnlyTheMesh) {
  TempDir dir("nofields");
  ASSERT_EQ(run_synth(dir.str("c") + " --no-fields --time 400 " + kShape), 0);
  EXPECT_TRUE(fs::exists(dir.path / "c" / "constant" / "polyMesh" / "owner"));
  EXPECT_FALSE(fs::exists(dir.path / "c" / "400"));
  EXPECT_TRUE(fs::exists(dir.path / "c" / "system" / "controlDict"));
}

TEST(SynthCase, BadParametersFailWithAMessage) {
  TempDir dir("errors");
  const std::string out = dir.str("c");
  const std::pair<std::string, std::string> cases[] = {
      {"--cells 0,1,1", "--cells"},
      {"--cells 4,4", "--cells"},
      {"--format text", "--format"},
      {"--label-bits 16", "--label-bits"},
      {"--frobnicate", "unknown option"},
      {"--decompose 50 --cells 10,8,6", "--decompose"},
      {"--buildings 500 --cells 10,8,6", "cannot place"},
      {"--refine-box 1000,1000,1000,2000,2000,2000", "--refine-box"},
      {"--size 1,-1,1", "--size"},
      {"--time abc", "--time"},
  };
  for (const auto& [args, expected] : cases) {
    std::string log;
    EXPECT_NE(run_synth(out + " " + args, &log), 0) << args;
    EXPECT_NE(log.find(expected), std::string::npos) << args << " -> " << log;
  }
  std::string log;
  EXPECT_NE(run_synth("", &log), 0);
  // A non-empty directory is only replaced with --force.
  ASSERT_EQ(run_synth(out + " -q"), 0);
  EXPECT_NE(run_synth(out + " -q", &log), 0);
  EXPECT_NE(log.find("--force"), std::string::npos) << log;
  EXPECT_EQ(run_synth(out + " -q --force --gzip"), 0);
  EXPECT_FALSE(fs::exists(dir.path / "c" / "constant" / "polyMesh" / "points"));
  EXPECT_TRUE(fs::exists(dir.path / "c" / "constant" / "polyMesh" / "points.gz"));
}

TEST(SynthCase, OpenFoamCheckMeshSaysMeshOk) {
  const char* candidates[] = {"/usr/bin/checkMesh", "/usr/lib/openfoam/openfoam1912/platforms/bin/checkMesh"};
  std::string check_mesh;
  for (const char* c : candidates)
    if (fs::exists(c)) check_mesh = c;
  if (check_mesh.empty()) GTEST_SKIP() << "OpenFOAM's checkMesh is not installed";
  TempDir dir("checkmesh");
  for (const std::string variant :
       {"--format ascii", "--format binary --gzip --label-bits 64", "--format binary --decompose 2"}) {
    SCOPED_TRACE(variant);
    fs::remove_all(dir.path / "c");
    ASSERT_EQ(run_synth(dir.str("c") + " " + variant + " " + kShape), 0);
    const bool decomposed = variant.find("decompose") != std::string::npos;
    for (int p = 0; p < (decomposed ? 2 : 1); ++p) {
      const fs::path case_dir = decomposed ? dir.path / "c" / ("processor" + std::to_string(p)) : dir.path / "c";
      if (decomposed) fs::copy(dir.path / "c" / "system", case_dir / "system", fs::copy_options::recursive);
      const fs::path log = dir.path / "checkMesh.log";
      const std::string cmd = "WM_PROJECT_DIR=/usr/share/openfoam FOAM_ETC=/usr/share/openfoam/etc " + check_mesh +
                              " -case " + case_dir.string() + " > " + log.string() + " 2>&1";
      cfdtiles::testing::run_shell(cmd);
      const std::string out = slurp(log);
      EXPECT_NE(out.find("\nMesh OK."), std::string::npos) << out.substr(out.size() > 3000 ? out.size() - 3000 : 0);
    }
  }
}

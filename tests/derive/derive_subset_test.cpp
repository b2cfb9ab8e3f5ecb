// Derivation::prepare for some of a decomposed case's pieces (what one process of the MPI build
// asks for): the wanted pieces' centres, volumes and values bit for bit those of preparing every
// piece; only the wanted pieces and those across their processor patches passed over; any other
// piece refused by open(). A generated case in 4 slabs (piece i borders i - 1 and i + 1).
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "../shared/temp_dir.hpp"
#include "cfdtiles/foam/case.hpp"
#include "cfdtiles/foam/derive.hpp"
#include "openfoam_reference.hpp"

namespace cfdtiles::test {
namespace {
namespace fs = std::filesystem;
using foam::PieceSelection;

std::string slurp(const fs::path& f) {
  std::ifstream in(f);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

fs::path synth(const TempDir& t, const std::string& extra) {
  const fs::path dir = t.path() / "case";
  const std::string cmd = std::string(CFDTILES_BIN_DIR) + "/cfdtiles-synth '" + dir.string() +
                          "' --cells 16,8,6 --buildings 1 --refine-box auto --format binary " + extra;
  EXPECT_EQ(shell(cmd, t.path() / "synth.log"), 0) << slurp(t.path() / "synth.log");
  return dir;
}

// Q and vorticity of U, the limited gradient of p (the limiter also reads the halo's values).
std::vector<foam::DeriveRequest> requests() {
  const auto plain = foam::parse_grad_scheme("Gauss linear");
  const auto limited = foam::parse_grad_scheme("cellLimited Gauss linear 1");
  return {{"U", *plain, foam::GradResult::q_criterion},
          {"U", *plain, foam::GradResult::vorticity},
          {"p", *limited, foam::GradResult::gradient}};
}

// A piece's cells: centres and volumes (4 doubles a cell), then each request's values.
std::vector<std::vector<double>> read_piece(const foam::Derivation& d, size_t piece, const foam::DeriveOptions& o) {
  auto cells = d.open(piece, "1", o);
  std::vector<std::vector<double>> out(1 + d.request_count());
  while (cells->next()) {
    for (size_t k = 0; k < cells->centres().size(); ++k) {
      const auto& c = cells->centres()[k];
      out[0].insert(out[0].end(), {c.x, c.y, c.z, cells->volumes().at(k)});
    }
    for (size_t r = 0; r < d.request_count(); ++r)
      out[1 + r].insert(out[1 + r].end(), cells->values(r).begin(), cells->values(r).end());
  }
  return out;
}

struct DeriveSubset : ::testing::Test {
  TempDir t{"derive-subset"};
  foam::DeriveOptions opt;
  void SetUp() override {
    opt.threads = 2;
    opt.temp_dir = t.path();
  }
};

TEST_F(DeriveSubset, WantedPiecesAsWithEveryPiece) {
  const foam::Case c = foam::Case::open(synth(t, "--decompose 4"));
  ASSERT_EQ(c.piece_count(), 4u);
  foam::Derivation all(c, requests());
  EXPECT_EQ(all.prepare_pieces(), (std::vector<size_t>{0, 1, 2, 3}));
  EXPECT_EQ(all.prepare_work(), c.mesh_totals().n_cells);
  all.prepare("1", opt);
  EXPECT_EQ(all.prepare_work(), 0);
  std::vector<std::vector<std::vector<double>>> reference;
  for (size_t i = 0; i < 4; ++i) reference.push_back(read_piece(all, i, opt));

  struct Run {
    std::vector<size_t> wanted, passed;
  };
  for (const Run& run : {Run{{1}, {0, 1, 2}}, Run{{3}, {2, 3}}, Run{{0, 1}, {0, 1, 2}}, Run{{2, 1}, {0, 1, 2, 3}}}) {
    SCOPED_TRACE("wanted " + ::testing::PrintToString(run.wanted));
    foam::Derivation d(c, requests());
    EXPECT_EQ(d.prepare_pieces(run.wanted), run.passed);
    int64_t cells = 0;
    for (size_t i : run.passed) cells += c.piece(i).mesh().n_cells;
    EXPECT_EQ(d.prepare_work(run.wanted), cells);
    int64_t last = 0;
    d.prepare("1", opt, [&](int64_t done) { last = done; }, run.wanted);
    EXPECT_EQ(last, cells) << "progress ends at the prepared pieces' cells";
    EXPECT_TRUE(d.prepare_pieces(run.wanted).empty());
    for (size_t i = 0; i < 4; ++i) {
      if (std::find(run.wanted.begin(), run.wanted.end(), i) != run.wanted.end())
        EXPECT_EQ(read_piece(d, i, opt), reference[i]) << "piece " << i;
      else
        EXPECT_THROW(d.open(i, "1", opt), std::logic_error) << "piece " << i;
    }
  }

  // A later call that wants more: only the pieces not passed over yet. Piece 2 was passed over
  // for piece 1's halo only (its centres not kept): its own cells compute them.
  foam::Derivation d(c, requests());
  d.prepare("1", opt, {}, PieceSelection{std::vector<size_t>{1}});
  EXPECT_EQ(d.prepare_pieces(PieceSelection{std::vector<size_t>{1, 2}}), (std::vector<size_t>{3}));
  d.prepare("1", opt, {}, PieceSelection{std::vector<size_t>{1, 2}});
  EXPECT_EQ(read_piece(d, 2, opt), reference[2]);
  EXPECT_EQ(read_piece(d, 1, opt), reference[1]);
  EXPECT_THROW(d.open(3, "1", opt), std::logic_error);
}

TEST_F(DeriveSubset, NoPieceWantedOpensNone) {
  const foam::Case decomposed = foam::Case::open(synth(t, "--decompose 2"));
  foam::Derivation d(decomposed, requests());
  const PieceSelection none{std::vector<size_t>{}};
  EXPECT_TRUE(d.prepare_pieces(none).empty());
  EXPECT_EQ(d.prepare_work(none), 0);
  d.prepare("1", opt, {}, none);
  EXPECT_THROW(d.open(0, "1", opt), std::logic_error);
  EXPECT_THROW(d.prepare("1", opt, {}, PieceSelection{std::vector<size_t>{2}}), std::out_of_range);
}

TEST_F(DeriveSubset, ReconstructedCaseOpensItsPieceWhenWanted) {
  const foam::Case whole = foam::Case::open(synth(t, ""));
  foam::Derivation d(whole, requests());
  d.prepare("1", opt, {}, PieceSelection{std::vector<size_t>{}});
  EXPECT_THROW(d.open(0, "1", opt), std::logic_error);
  d.prepare("1", opt);
  EXPECT_FALSE(read_piece(d, 0, opt)[1].empty());
}

}  // namespace
}  // namespace cfdtiles::test

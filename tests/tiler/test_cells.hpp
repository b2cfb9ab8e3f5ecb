#pragma once
// Test helpers: a CellSource over cells held in memory, a temporary directory, and a
// deterministic generator of cells with scalar p and vector U.
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include "cfdtiles/tiler/cell_source.hpp"

namespace cfdtiles::build::testing {

struct Cell {
  glm::dvec3 c;
  std::vector<double> v;  // all value slots (p, Ux, Uy, Uz)
};

// Cells held in memory read back in chunks of at most `cap` (odd sizes on purpose), with
// their centres or values only.
class CellsReader : public PieceReader {
 public:
  CellsReader(const std::vector<QuantitySpec>& q, const std::vector<Cell>& cells, bool centres, size_t cap)
      : q_(q), cells_(cells), centres_(centres), cap_(cap) {}
  bool next(CellChunk& chunk, size_t max_cells) override {
    chunk.centres.clear();
    chunk.values.assign(q_.size(), {});
    if (at_ >= cells_.size()) return false;
    const size_t end = std::min(cells_.size(), at_ + std::min(max_cells, cap_));
    for (; at_ < end; ++at_) {
      if (centres_) chunk.centres.push_back(cells_[at_].c);
      size_t slot = 0;
      for (size_t qi = 0; qi < q_.size(); ++qi)
        for (int k = 0; k < q_[qi].components; ++k) chunk.values[qi].push_back(cells_[at_].v[slot++]);
    }
    return true;
  }

 private:
  const std::vector<QuantitySpec>& q_;
  const std::vector<Cell>& cells_;
  bool centres_;
  size_t cap_;
  size_t at_ = 0;
};

class MemorySource : public CellSource {
 public:
  MemorySource(std::vector<QuantitySpec> q, std::vector<std::vector<Cell>> pieces)
      : q_(std::move(q)), pieces_(std::move(pieces)) {}
  const std::vector<QuantitySpec>& quantities() const override { return q_; }
  int64_t cell_count() const override {
    int64_t n = 0;
    for (const auto& p : pieces_) n += static_cast<int64_t>(p.size());
    return n;
  }
  size_t piece_count() const override { return pieces_.size(); }
  std::unique_ptr<PieceReader> open_piece(size_t piece, uint64_t, unsigned) const override {
    return std::make_unique<CellsReader>(q_, pieces_.at(piece), true, 7);
  }

 private:
  std::vector<QuantitySpec> q_;
  std::vector<std::vector<Cell>> pieces_;
};

// Several times of the same cells: times[t][piece][i] has the centre of times[0][piece][i]
// and the values of time t. Values-only chunks come in other sizes than the first time's, as
// a real reader's may.
class SeriesSource : public CellSource {
 public:
  SeriesSource(std::vector<QuantitySpec> q, std::vector<std::vector<std::vector<Cell>>> times)
      : q_(std::move(q)), times_(std::move(times)), first_(q_, times_.front()) {}
  const std::vector<QuantitySpec>& quantities() const override { return q_; }
  int64_t cell_count() const override { return first_.cell_count(); }
  size_t piece_count() const override { return first_.piece_count(); }
  size_t time_count() const override { return times_.size(); }
  std::unique_ptr<PieceReader> open_piece(size_t piece, uint64_t m, unsigned t) const override {
    return first_.open_piece(piece, m, t);
  }
  std::unique_ptr<PieceReader> open_values(size_t piece, size_t time, uint64_t, unsigned) const override {
    return std::make_unique<CellsReader>(q_, times_.at(time).at(piece), false, 5);
  }

 private:
  std::vector<QuantitySpec> q_;
  std::vector<std::vector<std::vector<Cell>>> times_;
  MemorySource first_;
};

inline std::vector<QuantitySpec> p_and_u() {
  return {QuantitySpec{"p", 1, {0, 2, -2, 0, 0, 0, 0}, "m^2 s^-2"},
          QuantitySpec{"U", 3, {0, 1, -1, 0, 0, 0, 0}, "m s^-1"}};
}

// Cells computed on the fly (nothing held by the source), `times` times of them: p and U of
// time t are those of time 0 moved by t.
class GeneratedCells : public CellSource {
 public:
  explicit GeneratedCells(int64_t cells, size_t times = 1) : cells_(cells), times_(times) {}
  const std::vector<QuantitySpec>& quantities() const override { return q_; }
  int64_t cell_count() const override { return cells_; }
  size_t piece_count() const override { return 1; }
  size_t time_count() const override { return times_; }
  std::unique_ptr<PieceReader> open_piece(size_t, uint64_t, unsigned) const override {
    return std::make_unique<Reader>(cells_, 0, true);
  }
  std::unique_ptr<PieceReader> open_values(size_t, size_t time, uint64_t, unsigned) const override {
    return std::make_unique<Reader>(cells_, time, false);
  }

 private:
  struct Reader : PieceReader {
    Reader(int64_t n, size_t time, bool centres) : n_(n), t_(static_cast<double>(time)), centres_(centres) {}
    bool next(CellChunk& chunk, size_t max_cells) override {
      chunk.centres.clear();
      chunk.values.assign(2, {});
      size_t k = 0;
      for (; i_ < n_ && k < max_cells; ++i_, ++k) {
        const double t = static_cast<double>(i_);
        const glm::dvec3 c(std::fmod(t * 0.618034, 1.0) * 100, std::fmod(t * 0.414214, 1.0) * 100,
                           std::fmod(t * 0.302776, 1.0) * 50);
        if (centres_) chunk.centres.push_back(c);
        chunk.values[0].push_back(std::sin(c.x + t_) + c.z);
        for (double v : {c.x, c.y + t_, -c.z}) chunk.values[1].push_back(v);
      }
      return k > 0;
    }
    int64_t n_, i_ = 0;
    double t_;
    bool centres_;
  };
  int64_t cells_;
  size_t times_;
  std::vector<QuantitySpec> q_ = p_and_u();
};

// n cells uniformly in [lo, hi) with smooth-ish values plus noise.
inline std::vector<Cell> random_cells(size_t n, glm::dvec3 lo, glm::dvec3 hi, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Cell> out;
  for (size_t i = 0; i < n; ++i) {
    glm::dvec3 c(lo.x + (hi.x - lo.x) * u(rng), lo.y + (hi.y - lo.y) * u(rng), lo.z + (hi.z - lo.z) * u(rng));
    out.push_back(Cell{c, {std::sin(c.x) + c.z + 0.1 * u(rng), 3 + c.x * 0.5, -c.y, u(rng) - 0.5}});
  }
  return out;
}

class TempDir {
 public:
  TempDir() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "cfdtiles-build-test-XXXXXX").string();
    path_ = ::mkdtemp(tmpl.data());
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

inline std::string read_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Entries of `dir` whose name starts with `prefix` (leftover temporary datasets).
inline int count_prefixed(const std::filesystem::path& dir, const std::string& prefix) {
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().filename().string().rfind(prefix, 0) == 0) ++n;
  return n;
}

}  // namespace cfdtiles::build::testing

#pragma once
// What each rank does: its share of the source's pieces (processorN/ of a decomposed case;
// a reconstructed case is one piece, read by the last rank), and the block of consecutive partitions
// whose regions it builds (balanced by their cells, known once every rank has binned).
#include <cstdint>
#include <memory>
#include <vector>

#include "cfdtiles/tiler/bucket.hpp"
#include "cfdtiles/tiler/cell_source.hpp"

namespace cfdtiles::mpi {

struct PieceShare {
  size_t first = 0, count = 0;
};
// Consecutive pieces, rank r before rank r + 1 (the bucket files' piece order is the serial one).
PieceShare piece_share(size_t pieces, int rank, int ranks);

// The pieces [first, first + count) of `source` as a source of their own (piece i is the
// source's first + i); `cells` is theirs (for progress). Everything else is the source's.
class PieceSubset : public build::CellSource {
 public:
  PieceSubset(const build::CellSource& source, PieceShare share, int64_t cells)
      : source_(source), share_(share), cells_(cells) {}
  const std::vector<build::QuantitySpec>& quantities() const override { return source_.quantities(); }
  int64_t cell_count() const override { return cells_; }
  size_t piece_count() const override { return share_.count; }
  size_t time_count() const override { return source_.time_count(); }
  bool weights() const override { return source_.weights(); }
  bool computes() const override { return source_.computes(); }
  // For the subset's pieces only (all of them for nullopt), as the source's.
  build::PreparedWork prepare_time(size_t time, uint64_t memory, unsigned threads, const std::filesystem::path& scratch,
                                   const std::function<void(int64_t, int64_t)>& progress,
                                   const build::PieceSelection& pieces) const override;
  std::unique_ptr<build::PieceReader> open_piece(size_t piece, uint64_t reader_memory,
                                                 unsigned reader_threads) const override {
    return source_.open_piece(share_.first + piece, reader_memory, reader_threads);
  }
  std::unique_ptr<build::PieceReader> open_values(size_t piece, size_t time, uint64_t reader_memory,
                                                  unsigned reader_threads) const override {
    return source_.open_values(share_.first + piece, time, reader_memory, reader_threads);
  }

 private:
  const build::CellSource& source_;
  PieceShare share_;
  int64_t cells_;
};

// first[r] = rank r's first partition, first[ranks] = the partition count: partitions in
// ascending blocks, cut where the running count of cells passes r / ranks of the total.
std::vector<int64_t> partition_owners(const build::Partitioning& partitions, const std::vector<int64_t>& region_cells,
                                      int ranks);

}  // namespace cfdtiles::mpi

#include "rank_share.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace cfdtiles::mpi {

build::PreparedWork PieceSubset::prepare_time(size_t time, uint64_t memory, unsigned threads,
                                              const std::filesystem::path& scratch,
                                              const std::function<void(int64_t, int64_t)>& progress,
                                              const build::PieceSelection& pieces) const {
  std::vector<size_t> theirs;
  if (pieces) {
    for (size_t i : *pieces) {
      if (i >= share_.count)
        throw std::out_of_range("piece " + std::to_string(i) + " of a share of " + std::to_string(share_.count));
      theirs.push_back(share_.first + i);
    }
  } else {
    for (size_t i = 0; i < share_.count; ++i) theirs.push_back(share_.first + i);
  }
  return source_.prepare_time(time, memory, threads, scratch, progress, theirs);
}

PieceShare piece_share(size_t pieces, int rank, int ranks) {
  const auto r = static_cast<size_t>(rank), n = static_cast<size_t>(ranks);
  const size_t first = pieces * r / n, end = pieces * (r + 1) / n;
  return {first, end - first};
}

std::vector<int64_t> partition_owners(const build::Partitioning& partitions, const std::vector<int64_t>& region_cells,
                                      int ranks) {
  const int64_t count = partitions.count();
  std::vector<int64_t> cells(static_cast<size_t>(count), 0);
  int64_t total = 0;
  for (int64_t p = 0; p < count; ++p) {
    for (int64_t r = partitions.first_region(p); r < partitions.end_region(p); ++r)
      cells[static_cast<size_t>(p)] += region_cells[static_cast<size_t>(r)];
    total += cells[static_cast<size_t>(p)];
  }
  std::vector<int64_t> first(static_cast<size_t>(ranks) + 1, count);
  first[0] = 0;
  // A partition goes to the rank its middle cell falls to; ranks may get none (more ranks than
  // partitions with cells).
  int64_t before = 0;
  int owner_prev = 0;
  for (int64_t p = 0; p < count; ++p) {
    const int64_t c = cells[static_cast<size_t>(p)];
    int owner = total > 0 ? static_cast<int>(((2 * before + c) * ranks) / (2 * total)) : 0;
    owner = std::min(std::max(owner, owner_prev), ranks - 1);
    for (int r = owner_prev + 1; r <= owner; ++r) first[static_cast<size_t>(r)] = p;
    owner_prev = owner;
    before += c;
  }
  return first;
}

}  // namespace cfdtiles::mpi

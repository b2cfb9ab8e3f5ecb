#pragma once
// Moves byte ranges of scratch files between ranks: send[d] lists what goes to rank d (in
// order), recv[s] where what comes from rank s goes (in the same order, the same total bytes:
// both sides compute the lists from figures every rank holds). MPI_Alltoallv in rounds of at
// most `round_bytes` per peer, so the buffers stay inside the memory budget whatever the
// volume. A rank's own ranges (send[rank]) must be empty: the caller keeps those in place.
#include <cstdint>
#include <filesystem>
#include <vector>

namespace cfdtiles::mpi {

struct FileRange {
  std::filesystem::path file;
  uint64_t offset = 0, bytes = 0;
};

struct ExchangeStats {
  uint64_t sent = 0, received = 0;
  int rounds = 0;
  double seconds = 0;
};

// Received ranges are written at their offsets (files created as needed, never truncated).
ExchangeStats exchange_ranges(const std::vector<std::vector<FileRange>>& send,
                              const std::vector<std::vector<FileRange>>& recv, uint64_t round_bytes);

// The same move where this rank can open the senders' files (every rank's scratch on one file
// system): what rank s would send, from[s], is copied straight into recv[s] (the same bytes in
// the same order), with no MPI traffic and no second copy through a buffer of MPI's. Not a
// collective: the caller makes sure the senders' files are complete before (a collective
// before) and kept until every rank has copied (a collective after). `sent`: the bytes of
// `send`, which the peers copy from this rank.
ExchangeStats copy_ranges(const std::vector<std::vector<FileRange>>& send,
                          const std::vector<std::vector<FileRange>>& from,
                          const std::vector<std::vector<FileRange>>& recv);

}  // namespace cfdtiles::mpi

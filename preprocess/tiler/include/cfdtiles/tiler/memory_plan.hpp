#pragma once
// How the build spends --memory-budget, decided before any data is read:
//   pass 1 (read + bin): a quarter for the readers' own buffers, a quarter (at most 32 MiB)
//   for the bucket write buffers, split over the pieces read at the same time;
//   pass 2 (LoD, halo, encode): half for the workers; each holds the accumulators and the
//   encoded tiles of one partition (a run of consecutive regions) plus one region's
//   pyramid and halo buffers. The partition size follows from that; if even one region does
//   not fit, fewer workers run, and if one worker cannot hold one region the build is
//   refused with the numbers (raise the budget or lower the max LoD). With a halo, another
//   quarter (pass 1's, free by then) keeps the pyramids the halo pass built for the tile pass.
#include <cstddef>
#include <cstdint>

namespace cfdtiles::build {

struct MemoryPlan {
  int read_threads = 1;
  unsigned reader_threads = 1;  // threads inside each reader (face geometry): threads / read_threads
  int lod_threads = 1;
  uint64_t reader_budget = 0;   // ReadOptions::memory_budget per reader
  uint64_t bucket_buffer = 0;   // write buffer per piece being binned
  size_t chunk_cells = 0;       // cells per read chunk
  size_t scan_chunk_bytes = 0;  // read buffer when scanning a partition
  int64_t regions_per_partition = 1;
  uint64_t region_bytes = 0;         // pass-2 memory per region of a partition
  uint64_t worker_fixed_bytes = 0;   // pass-2 memory per worker besides the partition
  uint64_t pyramid_cache_bytes = 0;  // pyramids kept from the halo pass for the tile pass
};

// `computing_readers`: the readers derive quantities as they read and get half of the budget
// instead of a quarter (pass 1 holds only them and the bucket buffers, at most a quarter; the
// LoD pass's half and the pyramid cache's quarter come after it). `processes`: the processes
// (MPI ranks) whose LoD workers share the regions, each planned with this budget and `threads`;
// every one of them must get the same plan.
MemoryPlan plan_memory(uint64_t budget, int threads, size_t pieces, int64_t regions, int max_lod, int slots, int halo,
                       bool computing_readers = false, int processes = 1);

// Peak resident set size of this process so far (getrusage), bytes.
uint64_t peak_rss_bytes();
// Resident set size of this process now (/proc/self/statm), bytes; 0 where unknown.
uint64_t current_rss_bytes();

}  // namespace cfdtiles::build

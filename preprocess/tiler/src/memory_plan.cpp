#include "cfdtiles/tiler/memory_plan.hpp"

#include <sys/resource.h>
#include <unistd.h>

#include <cstdio>

#include <algorithm>
#include <stdexcept>
#include <string>

#include "cfdtiles/tiler/halo.hpp"
#include "cfdtiles/tiler/lod_builder.hpp"
#include "cfdtiles/tiler/progress.hpp"
#include "cfdtiles/grid.hpp"

namespace cfdtiles::build {
namespace {
// zstd contexts, assembly buffers and allocator slack per worker.
constexpr uint64_t kWorkerOverhead = 4ull << 20;
constexpr uint64_t kMaxBucketBuffers = 32ull << 20;
// Partitions per LoD worker where the budget would allow fewer, larger ones: the workers then
// share the load, and a partition's accumulators (a worker holds one partition's at a time)
// stay few, so fewer of their pages are faulted in (docs/performance.md, "Figures behind
// design choices").
constexpr int64_t kPartitionsPerWorker = 16;
}  // namespace

MemoryPlan plan_memory(uint64_t budget, int threads, size_t pieces, int64_t regions, int max_lod, int slots, int halo,
                       bool computing_readers, int processes) {
  MemoryPlan p;
  threads = std::max(1, threads);
  p.read_threads = static_cast<int>(std::clamp<size_t>(pieces, 1, static_cast<size_t>(threads)));
  p.reader_threads = static_cast<unsigned>(std::max(1, threads / p.read_threads));
  p.reader_budget = budget / (computing_readers ? 2 : 4) / static_cast<uint64_t>(p.read_threads);
  // Bucket buffers only need to make writes large; more does not speed anything up but would
  // make RSS grow with the case until the budget is reached (the goal is a flat RSS).
  p.bucket_buffer = std::min<uint64_t>(budget / 4, kMaxBucketBuffers) / static_cast<uint64_t>(p.read_threads);
  // A read chunk costs centres (24 B) + values (8 B per slot), held a few times over: the
  // chunk being binned, the reader's own, and the read-ahead queue (prefetch_reader.hpp).
  const uint64_t cell_bytes = 5 * (24 + 8 * static_cast<uint64_t>(slots));
  p.chunk_cells = static_cast<size_t>(std::clamp<uint64_t>(budget / 64 / cell_bytes, 1024, 65536));
  // 1 MiB reads are large already; more is fresh memory per worker to fault in.
  p.scan_chunk_bytes = static_cast<size_t>(std::clamp<uint64_t>(budget / 64, 64 << 10, 1 << 20));

  uint64_t tiles = 0;  // encoded tiles of one region, worst case (incompressible)
  for (int d = 0; d <= max_lod; ++d) tiles += static_cast<uint64_t>(tile_voxels(d, halo)) * (4 * slots + 1) + 64;
  p.region_bytes = RegionAccumulator::bytes_for(max_lod, slots) + tiles;
  const uint64_t parts_bytes = halo ? 2 * region_parts_bytes(max_lod, slots) : 0;
  // Building the pyramid holds the finest sums, one parent level and the float levels.
  p.worker_fixed_bytes = kWorkerOverhead + RegionAccumulator::bytes_for(max_lod, slots) / 8 * 9 +
                         pyramid_bytes(max_lod, slots) + parts_bytes +
                         static_cast<uint64_t>(tile_voxels(max_lod, halo)) * 4 * 3 + p.scan_chunk_bytes;
  const uint64_t pass2 = budget / 2;
  const uint64_t one = p.worker_fixed_bytes + p.region_bytes;
  if (one > pass2)
    throw std::invalid_argument(
        "max LoD " + std::to_string(max_lod) + " with " + std::to_string(slots) + " value components needs " +
        human_bytes(static_cast<double>(one)) + " per region while building, more than half of --memory-budget (" +
        human_bytes(static_cast<double>(budget)) + "); raise --memory-budget or lower --max-lod");
  p.lod_threads = static_cast<int>(std::min<uint64_t>(static_cast<uint64_t>(threads), pass2 / one));
  const uint64_t per_worker = pass2 / static_cast<uint64_t>(p.lod_threads);
  int64_t per_partition = static_cast<int64_t>((per_worker - p.worker_fixed_bytes) / p.region_bytes);
  // Enough partitions that the workers of every process share the load; partitioning does not
  // change the output.
  const int64_t workers = static_cast<int64_t>(p.lod_threads) * std::max(1, processes);
  const int64_t balanced = (regions + kPartitionsPerWorker * workers - 1) / (kPartitionsPerWorker * workers);
  p.regions_per_partition = std::clamp<int64_t>(std::min(per_partition, balanced), 1, std::max<int64_t>(1, regions));
  p.pyramid_cache_bytes = halo ? budget / 4 : 0;
  return p;
}

uint64_t current_rss_bytes() {
  std::FILE* f = std::fopen("/proc/self/statm", "r");
  if (!f) return 0;
  unsigned long long size = 0, resident = 0;
  const int got = std::fscanf(f, "%llu %llu", &size, &resident);
  std::fclose(f);
  return got == 2 ? resident * static_cast<uint64_t>(::sysconf(_SC_PAGESIZE)) : 0;
}

uint64_t peak_rss_bytes() {
  struct rusage ru {};
  ::getrusage(RUSAGE_SELF, &ru);
  return static_cast<uint64_t>(ru.ru_maxrss) * 1024;
}

}  // namespace cfdtiles::build

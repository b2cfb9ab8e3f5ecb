#include "cfdtiles/tiler/region_pass.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <memory>
#include <mutex>

#include "cfdtiles/tiler/cancel.hpp"
#include "cfdtiles/work_team.hpp"

namespace cfdtiles::build {
namespace {
using clock = std::chrono::steady_clock;
double since(clock::time_point t) { return std::chrono::duration<double>(clock::now() - t).count(); }

// A worker's accumulators, reused region after region: a fresh one would allocate and clear
// every voxel of the finest LoD, most of which never get a cell (build_pyramid resets the
// used ones). The pool holds at most the accumulators of one partition, as the memory plan says.
struct AccumulatorPool {
  std::vector<std::unique_ptr<RegionAccumulator>> free;
  std::unique_ptr<RegionAccumulator> take(int max_lod, int slots) {
    while (!free.empty()) {
      auto a = std::move(free.back());
      free.pop_back();
      if (a->max_lod() == max_lod && a->slots() == slots && a->cells() == 0) return a;
    }
    return std::make_unique<RegionAccumulator>(max_lod, slots);
  }
  void give(std::unique_ptr<RegionAccumulator>& a) {
    if (a && a->cells() == 0) free.push_back(std::move(a));
    a.reset();
  }
};
thread_local AccumulatorPool pool;
thread_local RegionPyramid shell;  // build_shell's arrays, kept from region to region

// Accumulators of one partition's non-empty regions, filled from its bucket files.
std::vector<std::unique_ptr<RegionAccumulator>> accumulate(const RegionPassContext& ctx, int64_t partition) {
  const int64_t first = ctx.partitions->first_region(partition), end = ctx.partitions->end_region(partition);
  std::vector<std::unique_ptr<RegionAccumulator>> acc(static_cast<size_t>(end - first));
  for (int64_t r = first; r < end; ++r)
    if (ctx.bins->region_cells[static_cast<size_t>(r)] > 0)
      acc[static_cast<size_t>(r - first)] = pool.take(ctx.max_lod, ctx.layout->record_slots());
  int64_t seen = 0;
  std::vector<double> vals(static_cast<size_t>(ctx.layout->record_slots()));
  scan_partition(ctx.scratch, ctx.bins->records, partition, ctx.layout->record_slots(), ctx.plan->scan_chunk_bytes,
                 [&](const BucketRecord& rec) {
                   std::memcpy(vals.data(), rec.values, 8 * vals.size());
                   acc[rec.region - static_cast<size_t>(first)]->add(rec.voxel, vals.data());
                   if ((++seen & 0xFFFF) == 0) throw_if_cancelled();
                 });
  return acc;
}

bool partition_empty(const RegionPassContext& ctx, int64_t partition) {
  for (int64_t r = ctx.partitions->first_region(partition); r < ctx.partitions->end_region(partition); ++r)
    if (ctx.bins->region_cells[static_cast<size_t>(r)] > 0) return false;
  return true;
}

void load_neighbours(const RegionPassContext& ctx, const PartStore& store, int64_t region, NeighbourParts& nb) {
  const auto idx = ctx.grid->index(region);
  for (int t = 0; t < kDirections; ++t) {
    auto& part = nb.part[static_cast<size_t>(t)];
    part.clear();
    if (t == 13) continue;
    const auto d = direction_offset(t);
    std::array<int64_t, 3> n{};
    bool in_grid = true;
    for (int a = 0; a < 3; ++a) {
      n[static_cast<size_t>(a)] = idx[static_cast<size_t>(a)] + d[static_cast<size_t>(a)];
      in_grid &= n[static_cast<size_t>(a)] >= 0 && n[static_cast<size_t>(a)] < ctx.grid->dims[static_cast<size_t>(a)];
    }
    if (!in_grid) continue;
    const int64_t index = ctx.nonempty_index[static_cast<size_t>(ctx.grid->id(n[0], n[1], n[2]))];
    if (index >= 0) store.get_facing(index, t, part);
  }
}

}  // namespace

double publish_parts(const RegionPassContext& ctx, PartStore& store, Progress& progress) {
  const auto start = clock::now();
  std::atomic<int64_t> done{0};
  progress.begin("halo", static_cast<uint64_t>(ctx.nonempty), "regions");
  WorkTeam team(static_cast<unsigned>(ctx.plan->lod_threads), WorkTeam::Caller::reports);
  team.run_reporting(
      ctx.partition_end() - ctx.first_partition,
      [&](int64_t task) {
        const int64_t partition = ctx.first_partition + task;
        if (partition_empty(ctx, partition)) return;
        auto acc = accumulate(ctx, partition);
        const int64_t first = ctx.partitions->first_region(partition);
        const uint64_t keep_bytes =
            static_cast<uint64_t>(std::count_if(acc.begin(), acc.end(), [](const auto& a) { return a != nullptr; })) *
            pyramid_bytes(ctx.max_lod, ctx.layout->slots);
        const bool keep = ctx.cache && ctx.cache->reserve(keep_bytes);
        std::vector<PyramidCache::Entry> kept;
        for (size_t i = 0; i < acc.size(); ++i) {
          if (!acc[i] || team.failed()) continue;
          throw_if_cancelled();
          const int64_t region = first + static_cast<int64_t>(i);
          const auto slot = ctx.nonempty_index[static_cast<size_t>(region)];
          if (keep) {
            RegionPyramid pyr = build_pyramid(std::move(*acc[i]), *ctx.layout);
            store.put(slot, extract_parts(pyr, *ctx.layout));
            kept.emplace_back(region, std::move(pyr));
          } else {  // the tile pass builds the whole pyramid again: the parts need the shell only
            build_shell(std::move(*acc[i]), *ctx.layout, shell);
            store.put(slot, extract_parts(shell, *ctx.layout));
          }
          pool.give(acc[i]);
          done.fetch_add(1);
        }
        if (keep) ctx.cache->put(partition, keep_bytes, std::move(kept));
      },
      [&] { progress.update(static_cast<uint64_t>(done.load())); });
  progress.end();
  return since(start);
}

TilePassResult write_tiles(const RegionPassContext& ctx, const PartStore* store, const TileSettings& settings,
                           PackWriter& pack, Progress& progress) {
  const auto start = clock::now();
  TilePassResult out;
  std::atomic<int64_t> done{0};
  std::mutex turn_mu;
  std::condition_variable turn_cv;
  int64_t turn = ctx.first_partition;  // the next partition allowed to write
  std::atomic<double> lod_time{0}, write_time{0};
  auto add_time = [](std::atomic<double>& a, double v) {
    double cur = a.load();
    while (!a.compare_exchange_weak(cur, cur + v)) {
    }
  };
  progress.begin("lod+write", static_cast<uint64_t>(ctx.nonempty), "regions");
  WorkTeam team(static_cast<unsigned>(ctx.plan->lod_threads), WorkTeam::Caller::reports);
  team.run_reporting(
      ctx.partition_end() - ctx.first_partition,
      [&](int64_t task) {
        const int64_t partition = ctx.first_partition + task;
        std::vector<EncodedRegion> encoded;
        if (!partition_empty(ctx, partition)) {
          NeighbourParts nb;
          double lod = 0, write = 0;
          auto encode = [&](int64_t region, const RegionPyramid& pyr) {
            const auto t0 = clock::now();
            if (store) load_neighbours(ctx, *store, region, nb);
            encoded.push_back(encode_region(region, *ctx.grid, pyr, *ctx.layout, nb, settings));
            write += since(t0);
          };
          if (auto kept = ctx.cache ? ctx.cache->take(partition) : std::nullopt) {
            for (auto& [region, pyr] : *kept) {
              if (team.failed()) break;
              throw_if_cancelled();
              encode(region, pyr);
              pyr = RegionPyramid{};  // freed as soon as it is encoded
            }
          } else {
            auto t0 = clock::now();
            auto acc = accumulate(ctx, partition);
            lod += since(t0);
            const int64_t first = ctx.partitions->first_region(partition);
            for (size_t i = 0; i < acc.size(); ++i) {
              if (!acc[i] || team.failed()) continue;
              throw_if_cancelled();
              t0 = clock::now();
              RegionPyramid pyr = build_pyramid(std::move(*acc[i]), *ctx.layout);
              pool.give(acc[i]);
              lod += since(t0);
              encode(first + static_cast<int64_t>(i), pyr);
            }
          }
          add_time(lod_time, lod);
          add_time(write_time, write);
        }
        // Wait for this partition's turn; the pack gets regions in id order.
        std::unique_lock lock(turn_mu);
        turn_cv.wait(lock, [&] { return turn == partition || team.failed(); });
        if (team.failed()) return;
        const auto t0 = clock::now();
        try {
          for (EncodedRegion& er : encoded) {
            for (const StoredTile& st : er.tiles) pack.add(st.key, st.encoding, st.tile);
            out.tiles += er.tiles.size();
            out.stored_bytes += er.stored_bytes;
            out.regions.push_back(std::move(er.entry));
            done.fetch_add(1);
          }
        } catch (...) {
          turn_cv.notify_all();
          throw;
        }
        add_time(write_time, since(t0));
        ++turn;
        turn_cv.notify_all();
      },
      [&] {
        progress.update(static_cast<uint64_t>(done.load()));
        turn_cv.notify_all();  // lets waiting workers see a failure elsewhere
      });
  progress.end();
  out.seconds = since(start);
  const double busy = lod_time.load() + write_time.load();
  const double share = busy > 0 ? lod_time.load() / busy : 0.5;
  out.lod_seconds = out.seconds * share;
  out.write_seconds = out.seconds - out.lod_seconds;
  return out;
}

}  // namespace cfdtiles::build

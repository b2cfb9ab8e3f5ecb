#include "distributed_time.hpp"

#include <malloc.h>

#include <algorithm>
#include <chrono>
#include <optional>
#include <stdexcept>

#include "cfdtiles/tiler/halo.hpp"
#include "cfdtiles/tiler/part_store.hpp"
#include "cfdtiles/tiler/pyramid_cache.hpp"
#include "cfdtiles/tiler/region_pass.hpp"
#include "comm.hpp"
#include "exchange.hpp"

namespace cfdtiles::mpi {
namespace fs = std::filesystem;
using namespace cfdtiles::build;
namespace {
using clock = std::chrono::steady_clock;
double since(clock::time_point t) { return std::chrono::duration<double>(clock::now() - t).count(); }

void fresh_dir(const fs::path& p) {
  std::error_code ec;
  fs::remove_all(p, ec);
  fs::create_directories(p);
}

// The figures every rank needs from the bin pass: every rank's, combined. Integer sums and
// min/max are exact, so they equal the serial build's piece-by-piece merge.
BinResult combine(const BinResult& mine, const std::vector<uint64_t>& records, size_t partitions) {
  BinResult g;
  g.region_cells = mine.region_cells;
  sum(g.region_cells);
  g.invalid = mine.invalid;
  sum(g.invalid);
  g.min = mine.min;
  g.max = mine.max;
  for (auto& v : g.min) min(v);
  for (auto& v : g.max) max(v);
  g.cells_read = sum(mine.cells_read);
  g.cells_binned = sum(mine.cells_binned);
  g.cells_skipped = sum(mine.cells_skipped);
  g.cells_outside = sum(mine.cells_outside);
  g.bucket_bytes = sum(mine.bucket_bytes);
  for (size_t i = 0; i * partitions < records.size(); ++i)
    g.records.emplace_back(records.begin() + static_cast<std::ptrdiff_t>(i * partitions),
                           records.begin() + static_cast<std::ptrdiff_t>((i + 1) * partitions));
  return g;
}

// The serial build's checks of the bin pass, on the combined figures (the same on every rank).
void check_bins(const BinResult& g, const std::vector<QuantitySpec>& qs, const BuildOptions& o, const std::string& at) {
  if (!o.skip_invalid && g.cells_skipped > 0) {
    std::string what;
    for (size_t q = 0; q < qs.size(); ++q)
      if (g.invalid[q] > 0)
        what += (what.empty() ? "" : ", ") + std::string("field ") + qs[q].name + ": " + std::to_string(g.invalid[q]) +
                " cells";
    throw CollectiveError(0, at + "NaN or Inf values (" + what +
                                 "); fix the case or pass --skip-invalid to drop those cells");
  }
  if (g.cells_binned == 0) throw CollectiveError(0, at + "no cell centre lies inside the study area");
}

// Moves every bucket file to the rank that owns its partition (under the serial name: global
// piece index), this rank's own by rename.
ExchangeStats exchange_buckets(const TimeSeries& s, const BinResult& g, const std::vector<int64_t>& owner,
                               const fs::path& local, const fs::path& owned) {
  const World w = world();
  const auto n = static_cast<size_t>(w.size);
  const uint64_t rec = record_size(s.layout->record_slots());
  std::vector<std::vector<FileRange>> send(n), recv(n);
  std::vector<std::pair<fs::path, fs::path>> links;  // (a peer's file, this rank's name), when linked
  const auto me = static_cast<size_t>(w.rank);
  for (size_t peer = 0; peer < n; ++peer) {
    const PieceShare theirs = piece_share(s.pieces, static_cast<int>(peer), w.size);
    for (int64_t p = owner[peer]; p < owner[peer + 1]; ++p)
      for (size_t i = 0; i < s.share.count; ++i) {
        const uint64_t k = g.records[s.share.first + i][static_cast<size_t>(p)];
        if (k == 0) continue;
        if (peer == me)
          fs::rename(bucket_path(local, i, p), bucket_path(owned, s.share.first + i, p));
        else
          send[peer].push_back({bucket_path(local, i, p), 0, k * rec});
      }
    if (peer == me) continue;
    for (int64_t p = owner[me]; p < owner[me + 1]; ++p)
      for (size_t i = 0; i < theirs.count; ++i) {
        const uint64_t k = g.records[theirs.first + i][static_cast<size_t>(p)];
        if (k == 0) continue;
        recv[peer].push_back({bucket_path(owned, theirs.first + i, p), 0, k * rec});
        if (!s.linked_scratch.empty())
          links.emplace_back(bucket_path(s.linked_scratch[peer] / "local", i, p), recv[peer].back().file);
      }
  }
  if (s.linked_scratch.empty()) return exchange_ranges(send, recv, s.round_bytes);
  // A peer's bucket file becomes this rank's by a hard link: no bytes move. collective() returns
  // once every rank has made its links, so the senders may then remove their names.
  ExchangeStats stats;
  const auto start = std::chrono::steady_clock::now();
  for (const auto& ranges : send)
    for (const FileRange& f : ranges) stats.sent += f.bytes;
  for (const auto& ranges : recv)
    for (const FileRange& f : ranges) stats.received += f.bytes;
  collective([&] {
    fault_point("exchange");
    for (const auto& [from, to] : links) fs::create_hard_link(from, to);
  });
  stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return stats;
}

// The non-empty regions outside rank r's block that neighbour one inside it (their parts make
// its halos), as runs of consecutive non-empty indices.
std::vector<std::pair<int64_t, int64_t>> halo_runs(const TimeSeries& s, int64_t first, int64_t end) {
  std::vector<int64_t> need;
  const auto& g = *s.grid;
  for (int64_t id = first; id < end; ++id) {
    if (s.nonempty_index[static_cast<size_t>(id)] < 0) continue;
    const auto idx = g.index(id);
    for (int t = 0; t < kDirections; ++t) {
      if (t == 13) continue;
      const auto d = direction_offset(t);
      std::array<int64_t, 3> n{};
      bool in_grid = true;
      for (size_t a = 0; a < 3; ++a) {
        n[a] = idx[a] + d[a];
        in_grid &= n[a] >= 0 && n[a] < g.dims[a];
      }
      if (!in_grid) continue;
      const int64_t nid = g.id(n[0], n[1], n[2]);
      const int64_t k = s.nonempty_index[static_cast<size_t>(nid)];
      if ((nid < first || nid >= end) && k >= 0) need.push_back(k);
    }
  }
  std::sort(need.begin(), need.end());
  need.erase(std::unique(need.begin(), need.end()), need.end());
  std::vector<std::pair<int64_t, int64_t>> runs;
  for (int64_t k : need) {
    if (!runs.empty() && runs.back().second == k)
      ++runs.back().second;
    else
      runs.emplace_back(k, k + 1);
  }
  return runs;
}

// Each rank receives, at their places in its part store, the boundary parts of the regions
// that neighbour its block (halo_runs), from the ranks that built them.
ExchangeStats exchange_parts(const TimeSeries& s, const std::vector<int64_t>& owner, const fs::path& parts) {
  const World w = world();
  const auto n = static_cast<size_t>(w.size);
  const int64_t regions = s.grid->count();
  auto region_at = [&](int64_t partition) { return std::min(regions, partition * s.partitions->per_partition); };
  // Non-empty index range of rank r's block (non-empty indices ascend with the region id).
  std::vector<int64_t> first_index(n + 1, s.nonempty);
  for (size_t r = n; r-- > 0;) {
    first_index[r] = first_index[r + 1];
    for (int64_t id = region_at(owner[r]); id < region_at(owner[r + 1]); ++id)
      if (s.nonempty_index[static_cast<size_t>(id)] >= 0) {
        first_index[r] = s.nonempty_index[static_cast<size_t>(id)];
        break;
      }
  }
  const uint64_t bytes = region_parts_bytes(s.max_lod, s.layout->slots);
  // Splits runs at the block edges: runs[r] -> the ranges each owner sends.
  auto add = [&](const std::vector<std::pair<int64_t, int64_t>>& runs, size_t from, std::vector<FileRange>& out) {
    for (auto [lo, hi] : runs) {
      lo = std::max(lo, first_index[from]);
      hi = std::min(hi, first_index[from + 1]);
      if (lo < hi) out.push_back({parts, static_cast<uint64_t>(lo) * bytes, static_cast<uint64_t>(hi - lo) * bytes});
    }
  };
  std::vector<std::vector<FileRange>> send(n), recv(n), from(n);
  const auto me = static_cast<size_t>(w.rank);
  const auto mine = halo_runs(s, region_at(owner[me]), region_at(owner[me + 1]));
  for (size_t peer = 0; peer < n; ++peer) {
    if (peer == me) continue;
    add(halo_runs(s, region_at(owner[peer]), region_at(owner[peer + 1])), me, send[peer]);
    add(mine, peer, recv[peer]);
    if (!s.linked_scratch.empty()) {
      from[peer] = recv[peer];  // the same places in the peer's part store
      for (FileRange& f : from[peer]) f.file = s.linked_scratch[peer] / parts.filename();
    }
  }
  if (s.linked_scratch.empty()) return exchange_ranges(send, recv, s.round_bytes);
  // Every rank's parts are complete (publish_parts was a collective); the peers' files stay
  // until the tile pass's collective, which every rank enters after copying.
  ExchangeStats stats;
  collective([&] {
    fault_point("exchange");
    stats = copy_ranges(send, from, recv);
  });
  return stats;
}

}  // namespace

void build_time(const CellSource& mine, size_t t, const std::string& name, TimeSeries& s, const BuildOptions& o,
                SharedPack& pack, SeriesStats& series, Progress& progress, BuildResult& r, RankFigures& fig,
                const std::function<void()>& after_read) {
  const auto start = clock::now();
  const World w = world();
  const auto& qs = mine.quantities();
  const size_t times = mine.time_count();
  const fs::path local = s.scratch / "local", owned = s.scratch / "owned", segment = s.scratch / "segment";
  double derive_seconds = 0;
  collective([&] {
    fs::create_directories(local);
    fresh_dir(owned);
    fresh_dir(segment);
    const auto t_derive = clock::now();
    bool begun = false;
    // Derived quantities: each rank prepares its own pieces, which passes over their meshes and
    // those of the pieces across their processor patches (the halo of the gradients).
    const PreparedWork work = mine.prepare_time(
        t, s.derive_memory, s.derive_threads, s.scratch,
        [&](int64_t done, int64_t total) {
          if (!begun) progress.begin("derive", static_cast<uint64_t>(total), "cells");
          begun = true;
          progress.update(static_cast<uint64_t>(done));
        },
        std::nullopt);
    if (begun) progress.end();
    derive_seconds = since(t_derive);
    fig.derive_pieces += work.pieces;
    fig.derive_cells += work.cells;
  });
  fig.derive += derive_seconds;
  r.seconds_derive += max(derive_seconds);

  // 1. read + bin this rank's pieces.
  BinSettings bs{o.max_lod, o.bounds.has_value(), Placing::locate, t, name};
  if (times > 1) bs.placing = t == 0 ? Placing::locate_and_record : Placing::replay;
  BinResult bins;
  collective([&] {
    fault_point("read");
    bins = bin_cells(mine, *s.grid, *s.layout, *s.partitions, *s.plan, bs, local, progress);
    if (after_read) after_read();
  });
  fig.read += bins.read_seconds;
  fig.bin += bins.bin_seconds;
  fig.cells_read += bins.cells_read;
  const auto partitions = static_cast<size_t>(s.partitions->count());
  std::vector<uint64_t> my_records;
  for (const auto& piece : bins.records) my_records.insert(my_records.end(), piece.begin(), piece.end());
  std::vector<int> counts;
  const BinResult g = combine(bins, allgather(my_records, counts), partitions);
  r.cells_skipped += g.cells_skipped;
  r.bucket_bytes = std::max(r.bucket_bytes, g.bucket_bytes);
  r.seconds_read += max(bins.read_seconds);
  r.seconds_bin += max(bins.bin_seconds);
  r.peak_rss_bin = std::max(r.peak_rss_bin, peak_rss_bytes());
  if (t == 0) {
    r.cells_binned = g.cells_binned;
    r.cells_outside = g.cells_outside;
  }
  check_bins(g, qs, o, times > 1 || o.append ? "time " + name + ": " : "");
  if (s.nonempty_index.empty()) {
    s.nonempty_index.assign(static_cast<size_t>(s.grid->count()), -1);
    for (int64_t id = 0; id < s.grid->count(); ++id)
      if (g.region_cells[static_cast<size_t>(id)] > 0) s.nonempty_index[static_cast<size_t>(id)] = s.nonempty++;
  }
  collective([&] {
    if (!w.root()) return;
    std::vector<int64_t> ids;
    for (int64_t id = 0; id < s.grid->count(); ++id)
      if (g.region_cells[static_cast<size_t>(id)] > 0) ids.push_back(id);
    series.check_regions(name, ids);
  });

  // 2. the buckets to their partitions' ranks.
  const std::vector<int64_t> owner = partition_owners(*s.partitions, g.region_cells, w.size);
  const ExchangeStats moved = exchange_buckets(s, g, owner, local, owned);
  remove_buckets(local, s.share.count, *s.partitions);
  fig.exchange += moved.seconds;
  fig.exchange_sent += moved.sent;
  fig.exchange_received += moved.received;
  fig.exchange_rounds = std::max<int64_t>(fig.exchange_rounds, moved.rounds);

  // 3. pyramids and halo parts of this rank's regions, then its neighbours' parts.
  RegionPassContext ctx{s.grid, s.layout, s.partitions, s.plan, &g, owned, o.max_lod, s.nonempty_index, 0, nullptr,
                        owner[static_cast<size_t>(w.rank)], owner[static_cast<size_t>(w.rank) + 1]};
  for (int64_t p = ctx.first_partition; p < ctx.end_partition; ++p)
    for (int64_t id = s.partitions->first_region(p); id < s.partitions->end_region(p); ++id)
      ctx.nonempty += s.nonempty_index[static_cast<size_t>(id)] >= 0;  // this rank's, for its progress
  fig.regions_built = std::max(fig.regions_built, ctx.nonempty);
  std::optional<PartStore> store;
  PyramidCache cache(o.pyramid_cache_bytes.value_or(s.plan->pyramid_cache_bytes));
  const fs::path parts = s.scratch / "parts.bin";
  if (o.halo) {
    ctx.cache = &cache;
    double halo_seconds = 0;
    collective([&] {
      fault_point("lod");
      store.emplace(parts, o.max_lod, s.layout->slots);
      halo_seconds = publish_parts(ctx, *store, progress);
    });
    fig.lod += halo_seconds;
    r.seconds_lod += max(halo_seconds);
    const ExchangeStats halo = exchange_parts(s, owner, parts);
    fig.halo_exchange += halo.seconds;
    fig.halo_sent += halo.sent;
    fig.halo_received += halo.received;
  }

  // 4. tiles into this rank's segment, the segments into the pack.
  TilePassResult tiles;
  collective([&] {
    fault_point("write");
    PackWriter seg(segment, PackWriter::Order::ascending);
    tiles = write_tiles(ctx, store ? &*store : nullptr, s.settings, seg, progress);
    seg.finish();
  });
  store.reset();
  {
    std::error_code ec;
    fs::remove_all(owned, ec);
    fs::remove(parts, ec);
  }
  fig.lod += tiles.lod_seconds;
  fig.write += tiles.write_seconds;
  const auto t_copy = clock::now();
  fig.pack_bytes += pack.append(segment);
  fig.pack_copy += since(t_copy);

  std::vector<uint64_t> sizes;
  const std::vector<uint8_t> all = gather(encode_regions(tiles.regions), sizes);
  collective([&] {
    if (!w.root()) return;
    std::vector<Region> regions;
    size_t at = 0;
    for (uint64_t n : sizes) {
      decode_regions(all.data() + at, n, regions);
      at += n;
    }
    series.add_time(name, g.min, g.max, g.invalid, std::move(regions));
  });
  if (current_rss_bytes() > o.memory_budget / 2) ::malloc_trim(0);
  r.tiles += static_cast<uint64_t>(sum(static_cast<int64_t>(tiles.tiles)));
  r.seconds_lod += max(tiles.lod_seconds);
  r.seconds_write += max(tiles.write_seconds);
  r.peak_rss_tiles = std::max(r.peak_rss_tiles, peak_rss_bytes());
  r.times_built.push_back(name);
  r.seconds_per_time.push_back(since(start));
}

}  // namespace cfdtiles::mpi

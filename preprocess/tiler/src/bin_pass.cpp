#include "cfdtiles/tiler/bin_pass.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>

#include "cfdtiles/tiler/cancel.hpp"
#include "cfdtiles/tiler/placement_file.hpp"
#include "cfdtiles/work_team.hpp"
#include "prefetch_reader.hpp"

namespace cfdtiles::build {
namespace {
using clock = std::chrono::steady_clock;
constexpr size_t kPlacementBuffer = size_t{256} << 10;  // per piece being binned

// What one piece contributes; merged in piece order afterwards.
struct PieceStats {
  std::vector<uint64_t> records;
  std::vector<int64_t> region_cells;  // while the piece is read; merged at its end
  std::vector<int64_t> invalid;
  std::vector<std::vector<double>> min, max;
  int64_t read = 0, binned = 0, skipped = 0, outside = 0;
  uint64_t bytes = 0;
  double read_seconds = 0, busy_seconds = 0;
};

void init_range(const ValueLayout& layout, std::vector<std::vector<double>>& min,
                std::vector<std::vector<double>>& max) {
  const double inf = std::numeric_limits<double>::infinity();
  min.clear();
  max.clear();
  for (int c : layout.components) {
    const size_t k = c == 1 ? 1 : static_cast<size_t>(c) + 1;
    min.emplace_back(k, inf);
    max.emplace_back(k, -inf);
  }
}

}  // namespace

BinResult bin_cells(const CellSource& source, const RegionGrid& grid, const ValueLayout& layout,
                    const Partitioning& partitions, const MemoryPlan& plan, const BinSettings& settings,
                    const std::filesystem::path& scratch, Progress& progress) {
  const size_t pieces = source.piece_count();
  const size_t nq = layout.components.size();
  const auto slots = static_cast<size_t>(layout.slots);
  const auto record_slots = static_cast<size_t>(layout.record_slots());
  const auto regions = static_cast<size_t>(grid.count());
  std::vector<PieceStats> stats(pieces);
  std::atomic<int64_t> cells_done{0};
  std::mutex merge_mu;
  std::vector<int64_t> region_cells(regions, 0);
  const auto start = clock::now();

  auto bin_piece = [&](int64_t piece_index) {
    const auto piece = static_cast<size_t>(piece_index);
    const auto t0 = clock::now();
    PieceStats& st = stats[piece];
    st.region_cells.assign(regions, 0);
    st.invalid.assign(nq, 0);
    init_range(layout, st.min, st.max);
    BucketWriter writer(scratch, piece, partitions, layout.record_slots(), plan.bucket_buffer);
    const bool replay = settings.placing == Placing::replay;
    // Read ahead on another thread: the read and the binning overlap (same chunks, same order).
    PrefetchReader reader(replay ? source.open_values(piece, settings.time, plan.reader_budget, plan.reader_threads)
                                 : source.open_piece(piece, plan.reader_budget, plan.reader_threads),
                          plan.chunk_cells);
    std::optional<PlacementWriter> record;
    std::optional<PlacementReader> places;
    if (settings.placing == Placing::locate_and_record)
      record.emplace(placement_path(scratch, piece), kPlacementBuffer, layout.weighted);
    if (replay) places.emplace(placement_path(scratch, piece), kPlacementBuffer, layout.weighted);
    CellChunk chunk;
    std::vector<double> vals(slots), weighted(record_slots);
    PointBinner binner(grid, settings.max_lod);
    for (;;) {
      throw_if_cancelled();
      const auto r0 = clock::now();
      const bool more = reader.next(chunk, plan.chunk_cells);
      st.read_seconds += std::chrono::duration<double>(clock::now() - r0).count();
      if (!more) break;
      if (chunk.values.size() != nq)
        throw std::runtime_error("piece " + std::to_string(piece) + ": reader returned " +
                                 std::to_string(chunk.values.size()) + " quantities, expected " + std::to_string(nq));
      const size_t n = replay ? chunk.values[0].size() / static_cast<size_t>(layout.components[0]) : chunk.size();
      for (size_t q = 0; q < nq; ++q)
        if (chunk.values[q].size() != n * static_cast<size_t>(layout.components[q]))
          throw std::runtime_error("piece " + std::to_string(piece) + ": quantity " + std::to_string(q) + " has " +
                                   std::to_string(chunk.values[q].size()) + " values for " + std::to_string(n) +
                                   " cells");
      if (layout.weighted && !replay && chunk.weights.size() != n)
        throw std::runtime_error("piece " + std::to_string(piece) + ": the source gives no cell volumes (--weights volume)");
      const std::span<const Placement> placed = replay ? places->next(n) : std::span<const Placement>();
      for (size_t i = 0; i < n; ++i) {
        bool bad = false;
        for (size_t q = 0; q < nq; ++q) {
          const auto c = static_cast<size_t>(layout.components[q]);
          const double* v = chunk.values[q].data() + i * c;
          bool q_bad = false;
          for (size_t k = 0; k < c; ++k) {
            vals[static_cast<size_t>(layout.offset[q]) + k] = v[k];
            q_bad |= !std::isfinite(v[k]);
          }
          if (q_bad) ++st.invalid[q];
          bad |= q_bad;
        }
        Placement at;
        if (replay) {
          at = placed[i];
        } else if (settings.drop_outside && !grid.contains(chunk.centres[i])) {
          // With the grid's coordinate tolerance: a centre on the study-area edge is kept at any offset.
          at.region = kDropped;
        } else {
          const auto [region, vx] = binner.bin(chunk.centres[i]);
          at = {static_cast<uint32_t>(region),
                {static_cast<uint16_t>(vx[0]), static_cast<uint16_t>(vx[1]), static_cast<uint16_t>(vx[2])}};
        }
        if (layout.weighted && !replay) {
          at.weight = chunk.weights[i];
          if (!(at.weight > 0) || !std::isfinite(at.weight))
            throw std::runtime_error("piece " + std::to_string(piece) + ": cell " + std::to_string(st.read + static_cast<int64_t>(i)) +
                                     " has volume " + std::to_string(at.weight) +
                                     "; --weights volume needs positive cell volumes (use --weights count)");
        }
        if (record) record->add(at);
        if (bad) {
          ++st.skipped;
          continue;
        }
        if (at.region == kDropped) {
          ++st.outside;
          continue;
        }
        if (layout.weighted) {
          for (size_t k = 0; k < slots; ++k) weighted[k] = vals[k] * at.weight;
          weighted[slots] = at.weight;
          writer.add(at.region, at.voxel, weighted.data());
        } else {
          writer.add(at.region, at.voxel, vals.data());
        }
        ++st.region_cells[at.region];
        ++st.binned;
        for (size_t q = 0; q < nq; ++q) {
          const auto c = static_cast<size_t>(layout.components[q]);
          const double* v = vals.data() + layout.offset[q];
          double mag2 = 0;
          for (size_t k = 0; k < c; ++k) {
            st.min[q][k] = std::min(st.min[q][k], v[k]);
            st.max[q][k] = std::max(st.max[q][k], v[k]);
            mag2 += v[k] * v[k];
          }
          if (c > 1) {
            st.min[q][c] = std::min(st.min[q][c], std::sqrt(mag2));
            st.max[q][c] = std::max(st.max[q][c], std::sqrt(mag2));
          }
        }
      }
      st.read += static_cast<int64_t>(n);
      cells_done.fetch_add(static_cast<int64_t>(n));
    }
    if (places && !places->at_end())
      throw std::runtime_error("piece " + std::to_string(piece) + ": time " + settings.time_name +
                               " has fewer cells than the first time");
    if (record) record->finish();
    writer.finish();
    st.records = writer.records_per_partition();
    st.bytes = writer.bytes_written();
    st.busy_seconds = std::chrono::duration<double>(clock::now() - t0).count();
    // Counts are order-independent sums: merge now so only the running pieces hold a
    // per-region array.
    std::lock_guard lock(merge_mu);
    for (size_t r = 0; r < regions; ++r) region_cells[r] += st.region_cells[r];
    st.region_cells.clear();
    st.region_cells.shrink_to_fit();
  };

  progress.begin("read+bin", static_cast<uint64_t>(source.cell_count()), "cells");
  WorkTeam team(static_cast<unsigned>(plan.read_threads), WorkTeam::Caller::reports);
  team.run_reporting(static_cast<int64_t>(pieces), bin_piece,
                     [&] { progress.update(static_cast<uint64_t>(cells_done.load())); });
  progress.end();

  BinResult out;
  out.region_cells = std::move(region_cells);
  out.invalid.assign(nq, 0);
  init_range(layout, out.min, out.max);
  double read_sum = 0, busy_sum = 0;
  for (PieceStats& st : stats) {
    out.records.push_back(std::move(st.records));
    for (size_t q = 0; q < nq; ++q) {
      out.invalid[q] += st.invalid[q];
      for (size_t k = 0; k < st.min[q].size(); ++k) {
        out.min[q][k] = std::min(out.min[q][k], st.min[q][k]);
        out.max[q][k] = std::max(out.max[q][k], st.max[q][k]);
      }
    }
    out.cells_read += st.read;
    out.cells_binned += st.binned;
    out.cells_skipped += st.skipped;
    out.cells_outside += st.outside;
    out.bucket_bytes += st.bytes;
    read_sum += st.read_seconds;
    busy_sum += st.busy_seconds;
  }
  out.seconds = std::chrono::duration<double>(clock::now() - start).count();
  const double share = busy_sum > 0 ? std::clamp(read_sum / busy_sum, 0.0, 1.0) : 1.0;
  out.read_seconds = out.seconds * share;
  out.bin_seconds = out.seconds - out.read_seconds;
  return out;
}

}  // namespace cfdtiles::build

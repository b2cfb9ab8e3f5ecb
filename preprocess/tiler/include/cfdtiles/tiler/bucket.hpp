#pragma once
// Pass 1 storage: cells binned by region into partition files (bucket files).
//
// Regions are grouped into partitions of consecutive ids; every piece of the case gets its
// own file per partition, so pieces can be binned in parallel and a partition is later
// read back piece by piece, in read order: each region sees its cells in the same order
// whatever the thread count. Records are fixed-size: region id, voxel at max LoD, values.
// Each partition has a bounded write buffer; a full buffer is appended to its file.
#include <array>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <functional>
#include <vector>

#include "cfdtiles/tiler/scratch_file.hpp"

namespace cfdtiles::build {

struct Partitioning {
  int64_t regions = 1;
  int64_t per_partition = 1;  // regions per partition
  int64_t count() const { return (regions + per_partition - 1) / per_partition; }
  int64_t partition_of(int64_t region) const { return region / per_partition; }
  int64_t first_region(int64_t partition) const { return partition * per_partition; }
  int64_t end_region(int64_t partition) const { return std::min(regions, (partition + 1) * per_partition); }
};

// Record: u32 region, u16 voxel x/y/z at max LoD, then `values` doubles (unaligned).
inline constexpr size_t kRecordHeader = 10;
inline size_t record_size(int values) { return kRecordHeader + 8 * static_cast<size_t>(values); }

struct BucketRecord {
  uint32_t region;
  std::array<uint16_t, 3> voxel;
  const uint8_t* values;  // values * 8 bytes
  double value(int i) const {
    double d;
    std::memcpy(&d, values + 8 * i, 8);
    return d;
  }
};

std::filesystem::path bucket_path(const std::filesystem::path& dir, size_t piece, int64_t partition);

class BucketWriter {
 public:
  // buffer_bytes: total write buffer of this writer over all partitions.
  BucketWriter(std::filesystem::path dir, size_t piece, const Partitioning& parts, int values, size_t buffer_bytes);
  ~BucketWriter();
  BucketWriter(const BucketWriter&) = delete;
  BucketWriter& operator=(const BucketWriter&) = delete;
  void add(uint32_t region, const std::array<uint16_t, 3>& voxel, const double* values);
  void finish();  // flushes every buffer and closes the files
  const std::vector<uint64_t>& records_per_partition() const { return records_; }
  uint64_t bytes_written() const { return bytes_written_; }

 private:
  void flush(int64_t partition);

  std::filesystem::path dir_;
  size_t piece_;
  Partitioning partitions_;
  size_t record_;
  size_t per_partition_capacity_;  // bytes
  bool keep_open_;
  // One mapping holds every partition's buffer (partition p at p * per_partition_capacity_), on huge
  // pages: tens of MB of small per-partition vectors cost thousands of page faults the first time
  // they fill (docs/performance.md, "Figures behind design choices").
  uint8_t* arena_ = nullptr;
  size_t arena_bytes_ = 0;
  std::vector<size_t> fill_;  // bytes used per partition
  std::vector<ScratchFile> files_;
  std::vector<uint64_t> records_;
  uint64_t bytes_written_ = 0;
};

// Removes the bucket files of `pieces` pieces (the writers append: the next time of a series
// starts with none).
void remove_buckets(const std::filesystem::path& dir, size_t pieces, const Partitioning& partitions);

// Reads partition `partition` back: piece 0's file, then piece 1's, ..., each in write order.
// records[piece][partition] says how many records each file holds (empty files are skipped).
void scan_partition(const std::filesystem::path& dir, const std::vector<std::vector<uint64_t>>& records, int64_t partition,
                    int values, size_t chunk_bytes, const std::function<void(const BucketRecord&)>& fn);

}  // namespace cfdtiles::build

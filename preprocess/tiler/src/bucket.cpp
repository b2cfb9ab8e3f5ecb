#include "cfdtiles/tiler/bucket.hpp"

#include <sys/mman.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <memory>
#include <new>
#include <span>
#include <string>
#include <system_error>

namespace cfdtiles::build {
namespace {
// Past this many partitions a writer does not keep one descriptor per partition open
// (the default RLIMIT_NOFILE is 1024 and other stages need descriptors too).
constexpr int64_t kMaxOpenPartitions = 256;
constexpr size_t kMaxPartBuffer = size_t{1} << 20;
}  // namespace

std::filesystem::path bucket_path(const std::filesystem::path& dir, size_t piece, int64_t partition) {
  return dir / ("bucket-" + std::to_string(piece) + "-" + std::to_string(partition) + ".bin");
}

BucketWriter::BucketWriter(std::filesystem::path dir, size_t piece, const Partitioning& parts, int values,
                           size_t buffer_bytes)
    : dir_(std::move(dir)), piece_(piece), partitions_(parts), record_(record_size(values)) {
  const auto n = static_cast<size_t>(partitions_.count());
  // At most 1 MiB per partition: that already makes the writes large, and every byte of the
  // arena is fresh memory the kernel zeroes on first touch (docs/performance.md).
  size_t per = std::min(buffer_bytes / std::max<size_t>(1, n), kMaxPartBuffer);
  per = std::max(per - per % record_, record_);
  per_partition_capacity_ = per;
  keep_open_ = partitions_.count() <= kMaxOpenPartitions;
  arena_bytes_ = std::max<size_t>(1, n * per);
  void* m = ::mmap(nullptr, arena_bytes_, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (m == MAP_FAILED) throw std::bad_alloc();
  ::madvise(m, arena_bytes_, MADV_HUGEPAGE);
  arena_ = static_cast<uint8_t*>(m);
  fill_.assign(n, 0);
  files_.resize(n);
  records_.assign(n, 0);
}

BucketWriter::~BucketWriter() { ::munmap(arena_, arena_bytes_); }

void BucketWriter::add(uint32_t region, const std::array<uint16_t, 3>& voxel, const double* values) {
  const auto partition = static_cast<size_t>(partitions_.partition_of(region));
  uint8_t* p = arena_ + partition * per_partition_capacity_ + fill_[partition];
  std::memcpy(p, &region, 4);
  std::memcpy(p + 4, voxel.data(), 6);
  std::memcpy(p + kRecordHeader, values, record_ - kRecordHeader);
  fill_[partition] += record_;
  ++records_[partition];
  if (fill_[partition] + record_ > per_partition_capacity_) flush(static_cast<int64_t>(partition));
}

void BucketWriter::flush(int64_t partition) {
  const auto k = static_cast<size_t>(partition);
  if (fill_[k] == 0) return;
  auto& file = files_[k];
  if (!file.is_open()) file = ScratchFile(bucket_path(dir_, piece_, partition), ScratchFile::Mode::append);
  file.write(std::span<const uint8_t>(arena_ + k * per_partition_capacity_, fill_[k]));
  bytes_written_ += fill_[k];
  fill_[k] = 0;
  if (!keep_open_) file.close();
}

void BucketWriter::finish() {
  for (int64_t partition = 0; partition < partitions_.count(); ++partition) {
    flush(partition);
    files_[static_cast<size_t>(partition)].close();
  }
  // The buffers' memory goes back now (the writer may live on while the next pass runs).
  ::madvise(arena_, arena_bytes_, MADV_DONTNEED);
}

void remove_buckets(const std::filesystem::path& dir, size_t pieces, const Partitioning& partitions) {
  std::error_code ec;
  for (size_t piece = 0; piece < pieces; ++piece)
    for (int64_t partition = 0; partition < partitions.count(); ++partition)
      std::filesystem::remove(bucket_path(dir, piece, partition), ec);
}

void scan_partition(const std::filesystem::path& dir, const std::vector<std::vector<uint64_t>>& records, int64_t partition,
                    int values, size_t chunk_bytes, const std::function<void(const BucketRecord&)>& fn) {
  const size_t rec = record_size(values);
  const size_t chunk = std::max(rec, chunk_bytes - chunk_bytes % rec);
  // Not zero-filled: read() writes every byte that is used (a zeroed buffer cost a memset of
  // the whole chunk per partition and pass).
  std::unique_ptr<uint8_t[]> storage(new uint8_t[chunk]);
  const std::span<uint8_t> buf(storage.get(), chunk);
  for (size_t piece = 0; piece < records.size(); ++piece) {
    const uint64_t expected = records[piece][static_cast<size_t>(partition)];
    if (expected == 0) continue;
    const auto path = bucket_path(dir, piece, partition);
    ScratchFile file(path, ScratchFile::Mode::read);
    uint64_t seen = 0;
    for (;;) {
      const size_t got = file.read(buf);
      if (got % rec != 0) throw_file_error(EIO, "truncated bucket file", path);
      for (size_t off = 0; off < got; off += rec) {
        BucketRecord r;
        std::memcpy(&r.region, buf.data() + off, 4);
        std::memcpy(r.voxel.data(), buf.data() + off + 4, 6);
        r.values = buf.data() + off + kRecordHeader;
        fn(r);
      }
      seen += got / rec;
      if (got < buf.size()) break;
    }
    if (seen != expected) throw_file_error(EIO, "bucket file has a different record count than written", path);
  }
}

}  // namespace cfdtiles::build

#include "cfdtiles/build/bucket.hpp"

#include <algorithm>
#include <cerrno>
#include <string>
#include <system_error>

namespace cfdtiles::build {
namespace {
// Past this many partitions a writer does not keep one descriptor per partition open
// (the default RLIMIT_NOFILE is 1024 and other stages need descriptors too).
constexpr int64_t kMaxOpenParts = 256;
}  // namespace

std::filesystem::path bucket_path(const std::filesystem::path& dir, size_t piece, int64_t part) {
  return dir / ("bucket-" + std::to_string(piece) + "-" + std::to_string(part) + ".bin");
}

BucketWriter::BucketWriter(std::filesystem::path dir, size_t piece, const Partitioning& parts, int values,
                           size_t buffer_bytes)
    : dir_(std::move(dir)), piece_(piece), parts_(parts), record_(record_size(values)) {
  const auto n = static_cast<size_t>(parts_.parts());
  size_t per = buffer_bytes / std::max<size_t>(1, n);
  per = std::max(per - per % record_, record_);
  per_part_capacity_ = per;
  keep_open_ = parts_.parts() <= kMaxOpenParts;
  buffers_.resize(n);
  files_.resize(n);
  records_.assign(n, 0);
}

void BucketWriter::add(uint32_t region, const std::array<uint16_t, 3>& voxel, const double* values) {
  const int64_t part = parts_.part_of(region);
  auto& buf = buffers_[static_cast<size_t>(part)];
  if (buf.capacity() == 0) buf.reserve(per_part_capacity_);
  const size_t at = buf.size();
  buf.resize(at + record_);
  uint8_t* p = buf.data() + at;
  std::memcpy(p, &region, 4);
  std::memcpy(p + 4, voxel.data(), 6);
  std::memcpy(p + kRecordHeader, values, record_ - kRecordHeader);
  ++records_[static_cast<size_t>(part)];
  if (buf.size() + record_ > per_part_capacity_) flush(part);
}

void BucketWriter::flush(int64_t part) {
  auto& buf = buffers_[static_cast<size_t>(part)];
  if (buf.empty()) return;
  auto& file = files_[static_cast<size_t>(part)];
  if (!file.is_open()) file = ScratchFile(bucket_path(dir_, piece_, part), ScratchFile::Mode::append);
  file.write(buf);
  bytes_written_ += buf.size();
  buf.clear();
  if (!keep_open_) file.close();
}

void BucketWriter::finish() {
  for (int64_t part = 0; part < parts_.parts(); ++part) {
    flush(part);
    auto& buf = buffers_[static_cast<size_t>(part)];
    buf.clear();
    buf.shrink_to_fit();
    files_[static_cast<size_t>(part)].close();
  }
}

void scan_partition(const std::filesystem::path& dir, const std::vector<std::vector<uint64_t>>& records, int64_t part,
                    int values, size_t chunk_bytes, const std::function<void(const BucketRecord&)>& fn) {
  const size_t rec = record_size(values);
  const size_t chunk = std::max(rec, chunk_bytes - chunk_bytes % rec);
  std::vector<uint8_t> buf(chunk);
  for (size_t piece = 0; piece < records.size(); ++piece) {
    const uint64_t expected = records[piece][static_cast<size_t>(part)];
    if (expected == 0) continue;
    const auto path = bucket_path(dir, piece, part);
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

#include "cfdtiles/tiler/placement_file.hpp"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>

namespace cfdtiles::build {

std::filesystem::path placement_path(const std::filesystem::path& dir, size_t piece) {
  return dir / ("placement-" + std::to_string(piece) + ".bin");
}

namespace {
size_t record_bytes(bool weighted) { return kPlacementBytes + (weighted ? 8 : 0); }
}  // namespace

PlacementWriter::PlacementWriter(const std::filesystem::path& file, size_t buffer_bytes, bool weighted)
    : file_(file, ScratchFile::Mode::create),
      record_(record_bytes(weighted)),
      buffer_(std::max(record_, buffer_bytes - buffer_bytes % record_)) {}

void PlacementWriter::add(const Placement& p) {
  if (fill_ == buffer_.size()) {
    file_.write(std::span(buffer_.data(), fill_));
    fill_ = 0;
  }
  uint8_t* out = buffer_.data() + fill_;
  std::memcpy(out, &p.region, 4);
  std::memcpy(out + 4, p.voxel.data(), 6);
  if (record_ > kPlacementBytes) std::memcpy(out + kPlacementBytes, &p.weight, 8);
  fill_ += record_;
  ++count_;
}

void PlacementWriter::finish() {
  file_.write(std::span(buffer_.data(), fill_));
  fill_ = 0;
  file_.close();
}

PlacementReader::PlacementReader(const std::filesystem::path& file, size_t buffer_bytes, bool weighted)
    : file_(file, ScratchFile::Mode::read),
      record_(record_bytes(weighted)),
      buffer_(std::max(record_, buffer_bytes - buffer_bytes % record_)) {}

bool PlacementReader::refill() {
  // Keep a partial record (a read may end inside one), then read after it.
  std::memmove(buffer_.data(), buffer_.data() + begin_, end_ - begin_);
  end_ -= begin_;
  begin_ = 0;
  const size_t got = file_.read(std::span(buffer_.data() + end_, buffer_.size() - end_));
  end_ += got;
  return got > 0;
}

std::span<const Placement> PlacementReader::next(size_t n) {
  out_.resize(n);
  for (size_t i = 0; i < n; ++i) {
    if (end_ - begin_ < record_ && (!refill() || end_ - begin_ < record_))
      throw std::runtime_error(file_.path().string() + ": ends " + std::to_string(n - i) +
                               " cells early: a later time has more cells than the first");
    const uint8_t* in = buffer_.data() + begin_;
    std::memcpy(&out_[i].region, in, 4);
    std::memcpy(out_[i].voxel.data(), in + 4, 6);
    if (record_ > kPlacementBytes) std::memcpy(&out_[i].weight, in + kPlacementBytes, 8);
    begin_ += record_;
  }
  return out_;
}

bool PlacementReader::at_end() { return end_ == begin_ && !refill(); }

}  // namespace cfdtiles::build

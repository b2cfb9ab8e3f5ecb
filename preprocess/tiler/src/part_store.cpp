#include "cfdtiles/tiler/part_store.hpp"

#include <stdexcept>

namespace cfdtiles::build {

PartStore::PartStore(const std::filesystem::path& path, int max_lod, int slots)
    : file_(path, ScratchFile::Mode::create),
      max_lod_(max_lod),
      slots_(slots),
      record_bytes_(region_parts_bytes(max_lod, slots)) {}

void PartStore::put(int64_t index, const std::vector<uint8_t>& record) {
  if (record.size() != record_bytes_) throw std::logic_error("PartStore::put: wrong record size");
  file_.pwrite(record, static_cast<uint64_t>(index) * record_bytes_);
}

void PartStore::get_facing(int64_t index, int t, std::vector<uint8_t>& out) const {
  const int facing = 26 - t;
  out.resize(part_record_bytes(max_lod_, facing, slots_));
  file_.pread(out, static_cast<uint64_t>(index) * record_bytes_ + part_record_offset(max_lod_, facing, slots_));
}

}  // namespace cfdtiles::build

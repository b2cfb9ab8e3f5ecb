// PackReader::open on a fuzzed tiles.idx + tiles.pack pair (first 4 bytes: index length),
// then every entry read back: a refusal with a message or in-bounds reads, never a crash.
// PackReader::scan (the constant-memory check --append uses) must agree with open: the same
// refusal, or the same entries in the same order.
#include <cstdlib>
#include <vector>

#include "cfdtiles/pack.hpp"
#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace cfdtiles;
  fuzz::Bytes in(data, size);
  const uint32_t idx_len = in.take<uint32_t>();
  auto rest = in.rest();
  const size_t n_idx = std::min<size_t>(idx_len, rest.size());
  const auto dir = fuzz::scratch_dir() / "pack";
  std::filesystem::create_directories(dir);
  fuzz::write_bytes(dir / "tiles.idx", rest.first(n_idx));
  fuzz::write_bytes(dir / "tiles.pack", rest.subspan(n_idx));
  std::string error, scan_error;
  auto r = PackReader::open(dir, error);
  std::vector<TileKey> scanned;
  const bool scan_ok = PackReader::scan(dir, scan_error, [&](const IndexEntry& e) { scanned.push_back(e.key()); });
  if (scan_ok != r.has_value() || (!scan_ok && scan_error != error)) std::abort();
  if (!r) {
    if (error.empty()) std::abort();
    return 0;
  }
  if (scanned.size() != r->entries().size()) std::abort();
  for (size_t i = 0; i < scanned.size(); ++i)
    if (!(scanned[i] == r->entries()[i].key())) std::abort();
  std::vector<uint8_t> frame;
  for (const auto& e : r->entries()) {
    if (e.offset + e.stored_size > r->pack_size()) std::abort();  // open() promised in-bounds entries
    (void)r->read(e, frame);
  }
  return 0;
}

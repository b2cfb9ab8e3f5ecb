// PackReader::open on a fuzzed tiles.idx + tiles.pack pair (first 4 bytes: index length),
// then every entry read back: a refusal with a message or in-bounds reads, never a crash.
#include <cstdlib>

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
  std::string error;
  auto r = PackReader::open(dir, error);
  if (!r) {
    if (error.empty()) std::abort();
    return 0;
  }
  std::vector<uint8_t> frame;
  for (const auto& e : r->entries()) {
    if (e.offset + e.stored_size > r->pack_size()) std::abort();  // open() promised in-bounds entries
    (void)r->read(e, frame);
  }
  return 0;
}

#include "cfdtiles/glb.hpp"

#include <stdexcept>

namespace cfdtiles {
namespace {

constexpr uint32_t kGlbMagic = 0x46546C67;  // "glTF"
constexpr uint32_t kChunkJson = 0x4E4F534A;
constexpr uint32_t kChunkBin = 0x004E4942;

void put_u32(std::string& out, uint64_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}

}  // namespace

std::string glb_prefix(std::string json, uint64_t bin_bytes, const std::string& what) {
  if (bin_bytes % 4) throw std::logic_error("GLB buffer of " + std::to_string(bin_bytes) + " bytes, not a multiple of 4");
  while (json.size() % 4) json.push_back(' ');
  const uint64_t total = 12 + 8 + json.size() + (bin_bytes > 0 ? 8 + bin_bytes : 0);
  if (total > kGlbMaxBytes)
    throw std::length_error(what + " needs " + std::to_string(total) + " bytes, past the 4 GiB GLB limit");
  std::string out;
  out.reserve(28 + json.size());
  put_u32(out, kGlbMagic);
  put_u32(out, 2);
  put_u32(out, total);
  put_u32(out, json.size());
  put_u32(out, kChunkJson);
  out += json;
  if (bin_bytes > 0) {
    put_u32(out, bin_bytes);
    put_u32(out, kChunkBin);
  }
  return out;
}

}  // namespace cfdtiles

#pragma once
// The binary glTF 2.0 container (GLB) that geometry.glb and the iso-surfaces are written in.
// All little-endian:
//
//   offset     size  field
//   0          4     magic "glTF" (0x46546C67)
//   4          4     u32 version (2)
//   8          4     u32 total length of the file
//   12         4     u32 J = length of the JSON text, padded with spaces to a multiple of 4
//   16         4     chunk type "JSON" (0x4E4F534A)
//   20         J     the glTF JSON document
//   20+J       4     u32 B = length of the binary buffer (a multiple of 4)   -- only when B > 0
//   24+J       4     chunk type "BIN\0" (0x004E4942)
//   28+J       B     buffer 0: the bytes its bufferViews point into
#include <cstdint>
#include <string>

namespace cfdtiles {

inline constexpr uint64_t kGlbMaxBytes = 0xFFFFFFFFull;  // glTF's lengths are 32-bit

// Everything of the file before the buffer's bytes: header, JSON chunk and (when
// bin_bytes > 0) the BIN chunk's header. bin_bytes must be a multiple of 4. Throws
// std::length_error naming `what` when the file would pass kGlbMaxBytes.
std::string glb_prefix(std::string json, uint64_t bin_bytes, const std::string& what);

}  // namespace cfdtiles

#pragma once
// Byte sizes as every command takes them: "256M", "2G", "64k", "1GiB", "512MB", "4096", "0".
// K/M/G/T are powers of 1024 (either case); a trailing "B" or "iB" is allowed after them.
#include <cstdint>
#include <optional>
#include <string_view>

namespace cfdtiles {

std::optional<uint64_t> parse_byte_size(std::string_view text);

}  // namespace cfdtiles

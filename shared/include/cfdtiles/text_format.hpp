#pragma once
// Human-readable figures for progress lines and summaries.
#include <string>

namespace cfdtiles {

// 1536 -> "1.5 KiB" (binary multiples up to PiB; `decimals` digits after the point above bytes).
std::string human_bytes(double bytes, int decimals = 1);

}  // namespace cfdtiles

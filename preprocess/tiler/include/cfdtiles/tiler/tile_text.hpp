#pragma once
// A tile as text, for `cfdtiles-preprocess dump`, golden tests and users: a header, then one
// block per z slice, one line per y row, x left to right (%.9g: float32 round-trips).
// Vector components are joined by ','.
#include <cstdint>
#include <filesystem>
#include <string>

namespace cfdtiles::build {

// quantity: a manifest quantity name (`_flags` for the flags tile); time: a name of the
// manifest's times, empty for the first. Returns false and sets `error` (naming the dataset
// and what is missing) on failure.
bool dump_tile(const std::filesystem::path& dataset, int64_t region, const std::string& quantity, int lod,
               std::string& text, std::string& error, const std::string& time = {});

}  // namespace cfdtiles::build

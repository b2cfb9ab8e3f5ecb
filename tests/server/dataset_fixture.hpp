#pragma once
// A small but complete dataset written with the shared library's PackWriter and manifest
// writer (no preprocessor needed), plus the values each tile holds so tests can check what
// the server sends against what was written.
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "cfdtiles/manifest.hpp"
#include "cfdtiles/pack.hpp"

namespace cfdtiles::test {

struct WrittenTile {
  IndexEntry entry;
  std::vector<uint8_t> stored;  // the zstd frame
  std::vector<float> values;    // what was encoded (flags: each byte as a float)
  std::vector<uint8_t> flags;   // _flags only: the bytes
};

struct FixtureDataset {
  Manifest manifest;
  std::map<TileKey, WrittenTile> tiles;
  std::vector<uint8_t> glb;
};

// 2 x 2 x 1 regions of 100 m (region 2 empty), max_lod 2, halo 1; quantities p (f32,
// shuffled), U (vector, q16, shuffled), T (f16, not shuffled), _flags; geometry.glb.
// `seed` varies the values; `glb_bytes` pads geometry.glb to at least that size (for
// responses big enough to still be in flight when a test wants them to be); `times` are the
// dataset's time names, each with its own values (the _flags tiles are the same at every time).
FixtureDataset write_fixture_dataset(const std::filesystem::path& dir, uint32_t seed = 1, size_t glb_bytes = 0,
                                     const std::vector<std::string>& times = {"0"});

// The number of tiles of the fixture per time: 3 regions x 4 quantities x 3 lods.
inline constexpr int kFixtureTiles = 36;

}  // namespace cfdtiles::test

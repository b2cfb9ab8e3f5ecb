#pragma once
// Parameters of one build (the typed form of the `build` command line) and facts about the
// source that end up in the manifest.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "cfdtiles/codec.hpp"
#include "cfdtiles/grid.hpp"
#include "cfdtiles/manifest.hpp"

namespace cfdtiles::build {

struct BuildOptions {
  std::filesystem::path out;  // dataset directory to create
  double region_size = 0;     // m (requested)
  int max_lod = 0;
  int halo = 1;               // 0 or 1
  std::optional<Box> bounds;  // study area; default: the source's point bounds
  Encoding encoding = Encoding::f32;
  bool shuffle = false;  // measured: shuffled real tiles compress worse
  bool predict = true;   // value tiles of LoD >= 1 predicted (tile_predict.hpp)
  bool predict_every = false;  // every value tile of LoD >= 1 (else where that pays: tile_predict.hpp)
  int zstd_level = 3;
  int threads = 0;  // 0: hardware threads
  uint64_t memory_budget = 512ull << 20;
  bool force = false;              // replace an existing dataset at `out`
  bool skip_invalid = false;       // drop cells with NaN/Inf instead of failing
  std::filesystem::path temp_dir;  // scratch files; default: inside the temporary dataset dir
  bool progress = true;            // progress bar / lines on stderr
  // Pyramids the halo pass keeps for the tile pass (pyramid_cache.hpp). The memory plan's
  // share by default; 0 makes the tile pass rebuild them all (tests compare the two).
  std::optional<uint64_t> pyramid_cache_bytes;
  // --append: the manifest of the dataset at `out`, which the build extends with the
  // source's times (its grid, LoDs, halo, quantities and encoding are the build's; its tiles
  // are kept as they are). nullopt: a new dataset.
  std::optional<Manifest> append;
  std::string centres = "openfoam";  // recorded in the manifest, so --append can use the same
  // Voxel means: "count" (every cell alike, the thesis' rule) or "volume" (cells weighted by
  // their volume; the source must give them). Recorded in the manifest.
  std::string weights = "count";
  std::optional<std::string> grad_scheme;  // --grad-scheme, recorded for --append
};

struct SourceInfo {
  std::string path;                // absolute case path
  std::vector<std::string> times;  // time directories read, one per time of the CellSource
  bool decomposed = false;
  uint64_t input_bytes = 0;  // mesh + field files read (all times)
  uint64_t mesh_bytes = 0;   // the polyMesh files among them
  Box point_bounds;          // study area when no --bounds
};

}  // namespace cfdtiles::build

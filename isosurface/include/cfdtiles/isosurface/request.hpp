#pragma once
// What an iso-surface is asked for (the CLI's options, the server's query parameters), its
// check against a dataset's manifest, and the canonical text of a checked request: the same
// surface is asked for exactly when the texts are equal (the server's ETag and cache key).
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "cfdtiles/grid.hpp"
#include "cfdtiles/manifest.hpp"

namespace cfdtiles::iso {

// Bumped whenever the bytes made for the same request change (a new mesher, GLB layout).
inline constexpr int kIsoFormatVersion = 1;

struct IsoRequest {
  std::string quantity;               // a scalar or vector quantity (vectors: the magnitude)
  double value = 0;                   // iso value
  int lod = 0;
  std::optional<std::string> time;    // a name of the manifest's times; nullopt: the first
  std::optional<Box> bounds;          // only cubes whose 8 voxel centres lie inside (closed)
  std::optional<std::string> color_by;  // a second quantity sampled at the vertices
};

// The parameter a refusal is about; callers name it in their own words (--color-by, colorBy).
enum class IsoParam { quantity, value, lod, time, bounds, color_by };

struct IsoError {
  IsoParam param = IsoParam::quantity;
  std::string message;  // what is wrong, without the parameter's name
};

// A request checked against a manifest: positions in its arrays.
struct ResolvedIso {
  IsoRequest request;
  int quantity = 0;
  bool magnitude = false;  // a vector: its magnitude
  int lod = 0;
  uint32_t time = 0;
  int color = -1;  // -1: none
  bool color_magnitude = false;
};

// nullopt + error when a parameter does not fit the dataset: an unknown or `_flags` quantity,
// a non-finite value, a LoD outside 0..max_lod, a time not in `times` (the message lists
// them), bounds that are not finite or have a min above a max.
std::optional<ResolvedIso> resolve(const Manifest& m, const IsoRequest& r, IsoError& error);

// "x0,y0,z0,x1,y1,z1" (finite numbers, min <= max per axis); nullopt otherwise.
std::optional<Box> parse_bounds(std::string_view text);

// The request in one canonical form (numbers as their shortest round-trip text, the time by
// its position, the format version).
std::string canonical_text(const ResolvedIso& r);

}  // namespace cfdtiles::iso

#pragma once
// A dataset sampled at arbitrary points with the accuracy tool's samplers (sampler.hpp): the
// point's region and voxel by the builder's own binning, then nearest, trilinear with the
// halo, or flag-aware trilinear. `cfdtiles-preprocess sample` prints what this returns; the
// Python client's Dataset.sample() follows the same rules and is tested against it.
#include <cstdint>
#include <filesystem>
#include <glm/vec3.hpp>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "cfdtiles/accuracy/tile_cache.hpp"
#include "cfdtiles/manifest.hpp"
#include "cfdtiles/pack.hpp"

namespace cfdtiles::accuracy {

enum class Interpolation { nearest, linear, flag_aware };
// "nearest", "linear", "flag-aware"; nullopt for anything else.
std::optional<Interpolation> parse_interpolation(const std::string& name);

class PointSampler {
 public:
  // Throws std::runtime_error naming the file when the dataset does not open.
  PointSampler(const std::filesystem::path& dir, uint64_t cache_bytes);
  const Manifest& manifest() const { return manifest_; }

  struct Query {
    int quantity = 0;        // position in the manifest's quantities (not `_flags`)
    std::optional<int> lod;  // none: the finest (max_lod)
    uint32_t time = 0;       // position in the manifest's times
    Interpolation interpolation = Interpolation::linear;
  };
  // components() values per point into out (resized); NaN for a point outside the study area
  // (the accuracy tool's rule: outside the bounds, no tolerance), in an empty region, or NaN.
  // Throws std::invalid_argument for a query the dataset cannot answer (LoD out of range).
  void sample(const Query& q, std::span<const glm::dvec3> points, std::vector<double>& out);

 private:
  Manifest manifest_;
  std::optional<PackReader> pack_;
  std::unique_ptr<TileCache> cache_;
  std::filesystem::path dir_;
  DecodedTile tile(uint32_t time, int64_t region, int quantity, int lod, size_t values);
};

}  // namespace cfdtiles::accuracy

#include "cfdtiles/accuracy/point_sampler.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "cfdtiles/accuracy/sampler.hpp"

namespace cfdtiles::accuracy {

std::optional<Interpolation> parse_interpolation(const std::string& name) {
  if (name == "nearest") return Interpolation::nearest;
  if (name == "linear") return Interpolation::linear;
  if (name == "flag-aware") return Interpolation::flag_aware;
  return std::nullopt;
}

PointSampler::PointSampler(const std::filesystem::path& dir, uint64_t cache_bytes) : dir_(dir) {
  std::string err;
  auto m = read_manifest_file((dir / "manifest.json").string(), err);
  if (!m) throw std::runtime_error((dir / "manifest.json").string() + ": " + err);
  manifest_ = std::move(*m);
  pack_ = PackReader::open(dir, err);
  if (!pack_) throw std::runtime_error(dir.string() + ": " + err);
  cache_ = std::make_unique<TileCache>(*pack_, manifest_, cache_bytes);
}

DecodedTile PointSampler::tile(uint32_t time, int64_t region, int quantity, int lod, size_t values) {
  const TileKey key{time, static_cast<uint32_t>(region), static_cast<uint16_t>(quantity), static_cast<uint8_t>(lod)};
  DecodedTile t = cache_->get(key);
  if (!t || t->size() != values)
    throw std::runtime_error(dir_.string() + ": region " + std::to_string(region) + " quantity '" +
                             manifest_.quantities[static_cast<size_t>(quantity)].name + "' LoD " +
                             std::to_string(lod) + (t ? " tile has the wrong size" : " has no tile"));
  return t;
}

void PointSampler::sample(const Query& q, std::span<const glm::dvec3> points, std::vector<double>& out) {
  const Manifest& m = manifest_;
  if (q.quantity < 0 || static_cast<size_t>(q.quantity) >= m.quantities.size() ||
      m.quantities[static_cast<size_t>(q.quantity)].kind == "flags")
    throw std::invalid_argument("no such quantity to sample");
  const int lod = q.lod.value_or(m.max_lod);
  if (lod < 0 || lod > m.max_lod)
    throw std::invalid_argument("lod " + std::to_string(lod) + " is not in 0.." + std::to_string(m.max_lod));
  if (q.time >= m.times.size()) throw std::invalid_argument("no such time");
  const int comps = m.quantities[static_cast<size_t>(q.quantity)].components;
  const int flags_index = m.quantity_index("_flags");
  const TileGeometry one{lod, m.halo, 1};
  const TileGeometry g{lod, m.halo, comps};
  const Box& area = m.grid.bounds;
  out.assign(points.size() * static_cast<size_t>(comps), std::numeric_limits<double>::quiet_NaN());
  for (size_t i = 0; i < points.size(); ++i) {
    const glm::dvec3& p = points[i];
    // The accuracy tool's rule (evaluate.cpp): a point outside the bounds has no value.
    if (!(p.x >= area.min.x && p.y >= area.min.y && p.z >= area.min.z && p.x <= area.max.x && p.y <= area.max.y &&
          p.z <= area.max.z))
      continue;
    const int64_t r = m.grid.region_of(p);
    if (!m.region(r)) continue;
    const SamplePoint sp = locate_sample(m.grid, m.grid.region_box(r), r, one, p);
    const DecodedTile values = tile(q.time, r, q.quantity, lod, g.values());
    std::span<double> dst(out.data() + i * static_cast<size_t>(comps), static_cast<size_t>(comps));
    switch (q.interpolation) {
      case Interpolation::nearest:
        sample_nearest(*values, g, sp, dst);
        break;
      case Interpolation::linear:
        sample_trilinear(*values, g, sp, dst);
        break;
      case Interpolation::flag_aware:
        if (flags_index >= 0)
          sample_trilinear_measured(*values, *tile(q.time, r, flags_index, lod, one.values()), g, sp, dst);
        else
          sample_trilinear(*values, g, sp, dst);
        break;
    }
  }
}

}  // namespace cfdtiles::accuracy

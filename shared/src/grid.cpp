// Region grid maths (docs/design.md "Region grid"). Everything is double precision; the region
// boundaries are computed by one function (edge()) that both locate() and region_box() use,
// and every comparison with a boundary (or with a half-integer region count) allows the axis'
// coordinate tolerance, with ties going up, so that a translated case (1e7 m offsets, 1 mm
// regions) is cut and binned exactly as the original.
#include "cfdtiles/grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace cfdtiles {
namespace {

// Coordinate of boundary i (0..n) along one axis. Boundary 0 is exactly min and boundary n
// exactly max, whatever the rounding of min + L*i/n.
double edge(double min, double max, int64_t n, int64_t i) {
  if (i <= 0) return min;
  if (i >= n) return max;
  return min + (max - min) * static_cast<double>(i) / static_cast<double>(n);
}

// round_half_away(q) for q >= 0, with fractional parts within tol_q below 1/2 taken as 1/2.
// q - floor(q) is exact, so only the tolerance decides near a tie.
double round_with_tolerance(double q, double tol_q) {
  const double whole = std::floor(q);
  return q - whole + tol_q >= 0.5 ? whole + 1 : whole;
}

}  // namespace

AxisSlabs::AxisSlabs(double min_, double max_, int64_t n_, double tol_) : min(min_), max(max_), tol(tol_), n(n_) {
  length = max - min;
  slabs = static_cast<double>(n);
  // t's four roundings are <= 3 eps * n in slab units, an edge's (min + L*i/n, minus tol)
  // <= 3 eps * max(|min|,|max|) in length, i.e. * n / L in slab units; 16 covers both twice.
  if (length > 0)
    margin =
        16 * std::numeric_limits<double>::epsilon() * slabs * (1 + std::max(std::fabs(min), std::fabs(max)) / length);
}

// The last i with x >= edge(i) - tol, clamped: edge() does not decrease with i, so that is one index.
int64_t AxisSlabs::locate(double x) const {
  if (n <= 1 || !(length > 0)) return 0;
  const double t = (x - min + tol) / length * slabs;
  // Fast path (most points): t farther from a slab end than rounding can move it or the edge.
  if (t >= margin && t < slabs - margin) {  // false for NaN
    const double whole = std::floor(t);
    if (t - whole >= margin && t - whole <= 1 - margin) return static_cast<int64_t>(whole);
  }
  // !(t >= 0) also catches NaN, so the cast below never sees a non-finite value.
  int64_t i = !(t >= 0) ? 0 : (t >= slabs ? n - 1 : static_cast<int64_t>(std::floor(t)));
  i = std::clamp<int64_t>(i, 0, n - 1);
  // The division may be off by one ulp at a boundary; settle against the exact edges.
  while (i < n - 1 && x >= edge(min, max, n, i + 1) - tol) ++i;
  while (i > 0 && x < edge(min, max, n, i) - tol) --i;
  return i;
}

double coordinate_tolerance(double min, double max) {
  return kCoordinateUlps * std::numeric_limits<double>::epsilon() * std::max(std::fabs(min), std::fabs(max));
}

RegionGrid RegionGrid::make(const Box& bounds, double m) {
  if (!std::isfinite(m) || m <= 0) {
    std::ostringstream s;
    s << "region size must be a positive finite number, got " << m;
    throw std::invalid_argument(s.str());
  }
  for (int d = 0; d < 3; ++d) {
    if (!std::isfinite(bounds.min[d]) || !std::isfinite(bounds.max[d]))
      throw std::invalid_argument("study area bounds must be finite");
    if (bounds.min[d] > bounds.max[d]) {
      std::ostringstream s;
      s << "study area min > max on axis "
        << "xyz"[d] << " (" << bounds.min[d] << " > " << bounds.max[d] << ")";
      throw std::invalid_argument(s.str());
    }
  }
  RegionGrid g;
  g.bounds = bounds;
  g.requested_size = m;
  const glm::dvec3 length = bounds.extent();
  double n[3];
  for (int d = 0; d < 3; ++d) {
    if (!std::isfinite(length[d])) throw std::invalid_argument("study area extent overflows a double");
    // Half away from zero, as docs/design.md says; near-ties (within what the bounds' rounding
    // can move L) count as ties, so the count does not depend on where the case lies.
    const double tol = coordinate_tolerance(bounds.min[d], bounds.max[d]);
    n[d] = std::max(1.0, round_with_tolerance(length[d] / m, tol / m));
  }
  // In double: the product of three huge axis counts would overflow int64.
  const double total = n[0] * n[1] * n[2];
  if (!(total <= static_cast<double>(kMaxRegions))) {
    std::ostringstream s;
    s.precision(15);
    s << "region size " << m << " gives " << n[0] << " x " << n[1] << " x " << n[2] << " = " << total
      << " regions, past the cap of " << kMaxRegions << " regions; use a larger region size";
    throw std::invalid_argument(s.str());
  }
  for (int d = 0; d < 3; ++d) {
    g.dims[d] = static_cast<int64_t>(n[d]);
    g.size[d] = length[d] > 0 ? length[d] / n[d] : 0.0;
  }
  return g;
}

std::array<int64_t, 3> RegionGrid::index(int64_t region) const {
  const int64_t nxy = dims[0] * dims[1];
  return {region % dims[0], (region / dims[0]) % dims[1], region / nxy};
}

glm::dvec3 RegionGrid::tolerance() const {
  glm::dvec3 t;
  for (int d = 0; d < 3; ++d) t[d] = coordinate_tolerance(bounds.min[d], bounds.max[d]);
  return t;
}

bool RegionGrid::contains(const glm::dvec3& p) const {
  const glm::dvec3 t = tolerance();
  for (int d = 0; d < 3; ++d)
    if (!(p[d] >= bounds.min[d] - t[d] && p[d] <= bounds.max[d] + t[d])) return false;
  return true;
}

std::array<int64_t, 3> RegionGrid::locate(const glm::dvec3& p) const {
  const glm::dvec3 t = tolerance();
  std::array<int64_t, 3> i{};
  for (int d = 0; d < 3; ++d) i[d] = AxisSlabs(bounds.min[d], bounds.max[d], dims[d], t[d]).locate(p[d]);
  return i;
}

int64_t RegionGrid::region_of(const glm::dvec3& p) const {
  const auto i = locate(p);
  return id(i[0], i[1], i[2]);
}

Box RegionGrid::region_box(int64_t region) const {
  const auto i = index(region);
  Box b;
  for (int d = 0; d < 3; ++d) {
    b.min[d] = edge(bounds.min[d], bounds.max[d], dims[d], i[d]);
    b.max[d] = edge(bounds.min[d], bounds.max[d], dims[d], i[d] + 1);
  }
  return b;
}

std::array<int64_t, 3> voxel_of(const RegionGrid& g, int64_t region, int lod, const glm::dvec3& p) {
  const Box b = g.region_box(region);
  // The grid's tolerance, not one scaled to the region or voxel: the same at every LoD.
  const glm::dvec3 t = g.tolerance();
  const int64_t n = int64_t{1} << lod;
  std::array<int64_t, 3> v{};
  for (int d = 0; d < 3; ++d) v[d] = AxisSlabs(b.min[d], b.max[d], n, t[d]).locate(p[d]);
  return v;
}

PointBinner::PointBinner(const RegionGrid& g, int lod) : grid_(g), lod_(lod), tol_(g.tolerance()) {
  for (int d = 0; d < 3; ++d) regions_[d] = AxisSlabs(g.bounds.min[d], g.bounds.max[d], g.dims[d], tol_[d]);
}

PointBinner::Bin PointBinner::bin(const glm::dvec3& p) {
  std::array<int64_t, 3> r{};
  for (int d = 0; d < 3; ++d) r[d] = regions_[d].locate(p[d]);
  const int64_t region = grid_.id(r[0], r[1], r[2]);
  if (region != last_region_) {
    const Box b = grid_.region_box(region);
    for (int d = 0; d < 3; ++d) voxels_[d] = AxisSlabs(b.min[d], b.max[d], int64_t{1} << lod_, tol_[d]);
    last_region_ = region;
  }
  Bin out{region, {}};
  for (int d = 0; d < 3; ++d) out.voxel[d] = voxels_[d].locate(p[d]);
  return out;
}

void check_max_lod(int max_lod, int halo, int components) {
  if (halo != 0 && halo != 1) throw std::invalid_argument("halo must be 0 or 1, got " + std::to_string(halo));
  if (components < 1) throw std::invalid_argument("components must be >= 1, got " + std::to_string(components));
  if (max_lod < 0) throw std::invalid_argument("max LoD must be >= 0, got " + std::to_string(max_lod));
  if (max_lod > kMaxLod) {
    // Say what the refused LoD would cost so the user sees why the cap exists.
    const int shift = std::min(max_lod, 20);
    const int64_t edge_voxels = tile_edge(shift, halo);
    const double bytes = std::pow(static_cast<double>(edge_voxels), 3) * components * 4.0;
    std::ostringstream s;
    s.precision(3);
    s << "max LoD " << max_lod << " is past the cap of " << kMaxLod << ": a tile would have " << edge_voxels
      << "^3 voxels x " << components << " components = " << bytes / 1e9 << " GB as float32";
    throw std::invalid_argument(s.str());
  }
}

}  // namespace cfdtiles

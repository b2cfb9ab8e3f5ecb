#include "grid.hpp"

#include <charconv>
#include <cmath>
#include <stdexcept>
#include <string>

namespace cfdtiles::synth {
namespace {

// splitmix64: tiny, portable and fully specified, so the same seed places the same buildings everywhere.
struct Rng {
  uint64_t s;
  uint64_t next() {
    uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  // Uniform integer in [lo, hi] (hi >= lo); the modulo bias is irrelevant here.
  int range(int lo, int hi) { return lo + static_cast<int>(next() % static_cast<uint64_t>(hi - lo + 1)); }
};

// Base point positions in [0, 1]: geometric cell sizes with last/first = ratio, like blockMesh simpleGrading.
std::vector<double> graded_unit(int n, double ratio) {
  std::vector<double> t(n + 1);
  const double r = n > 1 ? std::pow(ratio, 1.0 / (n - 1)) : 1.0;
  const bool uniform = std::abs(r - 1.0) < 1e-12;
  const double denom = uniform ? n : std::pow(r, n) - 1.0;
  for (int i = 0; i <= n; ++i) t[i] = uniform ? static_cast<double>(i) / n : (std::pow(r, i) - 1.0) / denom;
  t[0] = 0.0;
  t[n] = 1.0;
  return t;
}

void place_buildings(const Options& o, Grid& g) {
  if (o.buildings == 0) return;
  const auto& n = g.n;
  if (n[0] < 3 || n[1] < 3 || n[2] < 2)
    throw std::invalid_argument("--buildings needs at least 3x3x2 base cells (got " + std::to_string(n[0]) + "x" +
                                std::to_string(n[1]) + "x" + std::to_string(n[2]) + ")");
  Rng rng{o.seed * 0x2545F4914F6CDD1Dull + 17};
  const int max_wx = std::max(1, n[0] / 6), max_wy = std::max(1, n[1] / 6);
  const int min_h = std::max(1, n[2] / 6), max_h = std::max(min_h, std::min(n[2] - 1, n[2] / 2));
  int attempts = 0;
  while (static_cast<int>(g.buildings.size()) < o.buildings) {
    if (++attempts > 1000 * o.buildings)
      throw std::invalid_argument("cannot place " + std::to_string(o.buildings) +
                                  " separate buildings on the ground of this grid; use fewer or more cells");
    CellBox b;
    const int wx = rng.range(std::max(1, max_wx / 3), max_wx), wy = rng.range(std::max(1, max_wy / 3), max_wy);
    const int h = rng.range(min_h, max_h);
    // A one-cell margin keeps inlet, outlet and sides complete and the fluid around each block connected.
    b.lo = {rng.range(1, n[0] - 1 - wx), rng.range(1, n[1] - 1 - wy), 0};
    b.hi = {b.lo[0] + wx, b.lo[1] + wy, h};
    if (g.has_refine && b.overlaps(g.refine)) continue;
    // Buildings stay one cell apart so that each is its own block.
    CellBox grown = b;
    for (int a = 0; a < 2; ++a) --grown.lo[a], ++grown.hi[a];
    bool clash = false;
    for (const CellBox& other : g.buildings) clash = clash || grown.overlaps(other);
    if (!clash) g.buildings.push_back(b);
  }
}

}  // namespace

double quantize(double v, const Options& o) {
  if (o.scalar_bits == 32) v = static_cast<double>(static_cast<float>(v));
  if (!o.binary && o.precision > 0) {
    char buf[64];
    auto res = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, o.precision);
    std::from_chars(buf, res.ptr, v);
    if (o.scalar_bits == 32) v = static_cast<double>(static_cast<float>(v));
  }
  return v;
}

std::array<int, 3> resolve_cells(const Options& o) {
  if (!o.target_cells) return o.cells;
  const double volume = o.size[0] * o.size[1] * o.size[2];
  const double s = std::cbrt(static_cast<double>(*o.target_cells) / volume);
  std::array<int, 3> n{};
  for (int a = 0; a < 3; ++a) {
    const double c = std::round(o.size[a] * s);
    if (c > 1 << 20) throw std::invalid_argument("--target-cells: more than 2^20 cells along one axis");
    n[a] = std::max(1, static_cast<int>(c));
  }
  return n;
}

Grid build_grid(const Options& o) {
  Grid g;
  g.n = resolve_cells(o);
  for (int a = 0; a < 3; ++a)
    if (g.n[a] > 1 << 20) throw std::invalid_argument("--cells: more than 2^20 cells along one axis");
  for (int a = 0; a < 3; ++a) {
    g.domain.origin[a] = o.origin[a] + o.offset[a];
    g.domain.size[a] = o.size[a];
    const std::vector<double> t = graded_unit(g.n[a], o.grading[a]);
    std::vector<double>& f = g.fine[a];
    f.resize(2 * static_cast<size_t>(g.n[a]) + 1);
    for (int i = 0; i <= g.n[a]; ++i) f[2 * i] = o.origin[a] + o.size[a] * t[i];
    // The split planes are at the physical middle of each base cell.
    for (int i = 0; i < g.n[a]; ++i) f[2 * i + 1] = 0.5 * (f[2 * i] + f[2 * i + 2]);
    for (double& v : f) v = quantize(v + o.offset[a], o);
    for (size_t i = 1; i < f.size(); ++i)
      if (!(f[i] > f[i - 1]))
        throw std::invalid_argument("--grading/--size/--offset: cells along axis " + std::to_string(a) +
                                    " collapse at this precision (coordinates not increasing)");
  }
  if (o.refine_box || o.refine_auto) {
    std::array<double, 6> box = o.refine_box.value_or(std::array<double, 6>{});
    if (o.refine_auto) {
      box = {o.origin[0] + o.size[0] / 3,     o.origin[1] + o.size[1] / 3,     o.origin[2],
             o.origin[0] + 2 * o.size[0] / 3, o.origin[1] + 2 * o.size[1] / 3, o.origin[2] + o.size[2] / 2};
    }
    for (int a = 0; a < 3; ++a) {
      // Cells whose centre (in the --origin frame) lies inside [box[a], box[a+3]].
      const std::vector<double> t = graded_unit(g.n[a], o.grading[a]);
      int lo = g.n[a], hi = -1;
      for (int i = 0; i < g.n[a]; ++i) {
        const double c = o.origin[a] + o.size[a] * 0.5 * (t[i] + t[i + 1]);
        if (c >= box[a] && c <= box[a + 3]) lo = std::min(lo, i), hi = std::max(hi, i + 1);
      }
      if (hi < 0) throw std::invalid_argument("--refine-box contains no cell centre along axis " + std::to_string(a));
      g.refine.lo[a] = lo;
      g.refine.hi[a] = hi;
    }
    g.has_refine = true;
  }
  place_buildings(o, g);
  g.state.assign(static_cast<size_t>(g.n[0]) * g.n[1] * g.n[2], CellState::kFluid);
  for (const CellBox& b : g.buildings)
    for (int k = b.lo[2]; k < b.hi[2]; ++k)
      for (int j = b.lo[1]; j < b.hi[1]; ++j)
        for (int i = b.lo[0]; i < b.hi[0]; ++i) g.state[g.index(i, j, k)] = CellState::kRemoved;
  if (g.has_refine)
    for (int k = g.refine.lo[2]; k < g.refine.hi[2]; ++k)
      for (int j = g.refine.lo[1]; j < g.refine.hi[1]; ++j)
        for (int i = g.refine.lo[0]; i < g.refine.hi[0]; ++i) g.state[g.index(i, j, k)] = CellState::kRefined;
  return g;
}

}  // namespace cfdtiles::synth

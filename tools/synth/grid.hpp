// The generated mesh as a structured description: graded base hex grid, removed (building) cells and a
// box of cells split 2x2x2. Everything is addressed on the "fine lattice", whose even indices are the
// base grid points and whose odd indices are the mid-planes used by the split cells.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "analytic.hpp"
#include "options.hpp"

namespace cfdtiles::synth {

enum class CellState : uint8_t { kFluid = 0, kRemoved = 1, kRefined = 2 };

// Half-open range of base cells per axis.
struct CellBox {
  std::array<int, 3> lo{0, 0, 0};
  std::array<int, 3> hi{0, 0, 0};
  bool contains(int i, int j, int k) const {
    return i >= lo[0] && i < hi[0] && j >= lo[1] && j < hi[1] && k >= lo[2] && k < hi[2];
  }
  bool overlaps(const CellBox& o) const {
    for (int a = 0; a < 3; ++a)
      if (hi[a] <= o.lo[a] || o.hi[a] <= lo[a]) return false;
    return true;
  }
};

struct Grid {
  std::array<int, 3> n{0, 0, 0};
  // Fine lattice coordinates per axis (2n+1 values), exactly as they are written to 'points'.
  std::array<std::vector<double>, 3> fine;
  std::vector<CellState> state;  // n[0]*n[1]*n[2], x fastest, then y, then z
  bool has_refine = false;
  CellBox refine;  // base cells that are split (when has_refine)
  std::vector<CellBox> buildings;
  analytic::Domain domain;  // for the analytic fields (origin includes the offset)

  size_t index(int i, int j, int k) const {
    return (static_cast<size_t>(k) * n[1] + static_cast<size_t>(j)) * n[0] + static_cast<size_t>(i);
  }
  CellState at(int i, int j, int k) const { return state[index(i, j, k)]; }
  // True when the fine lattice point exists because of the refinement (closed refine box, any index).
  bool in_refine_lattice(int fi, int fj, int fk) const {
    return has_refine && fi >= 2 * refine.lo[0] && fi <= 2 * refine.hi[0] && fj >= 2 * refine.lo[1] &&
           fj <= 2 * refine.hi[1] && fk >= 2 * refine.lo[2] && fk <= 2 * refine.hi[2];
  }
};

// Rounds a coordinate or value to what the chosen output format stores (float, or P ASCII digits).
double quantize(double v, const Options& o);

// Builds the grid from the options; throws std::invalid_argument for impossible parameters.
Grid build_grid(const Options& o);

// Resolves --target-cells into a base resolution proportional to the box size.
std::array<int, 3> resolve_cells(const Options& o);

}  // namespace cfdtiles::synth

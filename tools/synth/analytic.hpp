// The analytic fields that cfdtiles-synth writes, as header-only functions, so that accuracy tests can
// evaluate the exact value anywhere and compare it with what a reader or the LoD pipeline returns.
//
// Coordinates are normalised to the generated box, which makes the fields independent of --offset:
//   xi = (x - ox) / Lx,  eta = (y - oy) / Ly,  zeta = (z - oz) / Lz
// where (ox, oy, oz) = --origin + --offset and (Lx, Ly, Lz) = --size. Then
//   p  = sin(2 pi xi) * cos(2 pi eta) + zeta
//   Ux = 10 * max(zeta, 0)^(1/4)                       (a power-law wind profile)
//   Uy = cos(2 pi xi) * sin(2 pi eta)
//   Uz = 0.5 * sin(pi xi) * sin(pi zeta)
// At the k-th time of --times N (k = 0 for the first, and for a single time) the pattern moves
// and the wind grows: xi - k/10 replaces xi in p and Uy, and Ux is scaled by (1 + k/20).
// The generator evaluates them at each cell's centroid, computed from the point coordinates exactly as
// written (after --offset, --scalar-bits 32 or --precision rounding): every cell is an axis-aligned box
// (split-hex polyhedra included: their faces are coplanar), so the centroid is the box centre, which is
// what OpenFOAM's face-decomposition centre gives up to floating-point rounding. Processor-patch face
// values are the same functions at the face centre.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

namespace cfdtiles::synth::analytic {

// The generated box: origin includes the coordinate offset.
struct Domain {
  std::array<double, 3> origin{0.0, 0.0, 0.0};
  std::array<double, 3> size{1.0, 1.0, 1.0};
};

inline std::array<double, 3> normalised(const Domain& d, double x, double y, double z) {
  return {(x - d.origin[0]) / d.size[0], (y - d.origin[1]) / d.size[1], (z - d.origin[2]) / d.size[2]};
}

inline double pressure(const Domain& d, double x, double y, double z, int k = 0) {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  const auto [xi, eta, zeta] = normalised(d, x, y, z);
  return std::sin(kTwoPi * (xi - 0.1 * k)) * std::cos(kTwoPi * eta) + zeta;
}

inline std::array<double, 3> velocity(const Domain& d, double x, double y, double z, int k = 0) {
  constexpr double kPi = std::numbers::pi;
  const auto [xi, eta, zeta] = normalised(d, x, y, z);
  return {10.0 * std::pow(std::max(zeta, 0.0), 0.25) * (1.0 + 0.05 * k),
          std::cos(2.0 * kPi * (xi - 0.1 * k)) * std::sin(2.0 * kPi * eta),
          0.5 * std::sin(kPi * xi) * std::sin(kPi * zeta)};
}

}  // namespace cfdtiles::synth::analytic

#pragma once
// Small numeric helpers shared by the LoD builder and the accuracy tool.
#include <cmath>

namespace cfdtiles {

// Neumaier's improvement of Kahan summation: s + c carries the sum to about one ulp of the
// exact value whatever the order of the terms (voxel means must not depend on the order in
// which cells arrive, or decomposed and reconstructed cases would give different tiles).
inline void neumaier_add(double& s, double& c, double x) {
  const double t = s + x;
  if (std::fabs(s) >= std::fabs(x))
    c += (s - t) + x;  // keep the low-order part of whichever operand was smaller
  else
    c += (x - t) + s;
  s = t;
}

}  // namespace cfdtiles

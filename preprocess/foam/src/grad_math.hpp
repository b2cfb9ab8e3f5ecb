#pragma once
// The arithmetic of OpenFOAM's Gauss gradient, its cell limiter and the quantities made from a
// velocity gradient, written out as OpenFOAM v1912 does it (surfaceInterpolation::makeWeights,
// linear::interpolate, gaussGrad::gradf, cellLimitedGrad::calcGrad with the minmax limiter,
// functionObjects::Q, fvc::curl), so that the results agree to rounding.
//
// Tensors are 9 doubles in OpenFOAM's order (xx xy xz yx yy yz zx zy zz); a gradient of a
// vector field u holds d u_j / d x_i at [3 i + j]; of a scalar field, the vector d/dx_i.
#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

namespace cfdtiles::foam::grad {

inline constexpr double kSmall = 1.0e-15;  // OpenFOAM's SMALL (double)

// Linear interpolation weight of the owner at an internal face: |Sf.(C_N - Cf)| over the sum
// of that and |Sf.(Cf - C_O)|.
inline double owner_weight(const glm::dvec3& sf, const glm::dvec3& cf, const glm::dvec3& c_own,
                           const glm::dvec3& c_nei) {
  const double sfd_own = std::abs(glm::dot(sf, cf - c_own));
  const double sfd_nei = std::abs(glm::dot(sf, c_nei - cf));
  return sfd_nei / (sfd_own + sfd_nei);
}

// Face value between owner and neighbour values (k components): w (o - n) + n.
inline void interpolate(double w, const double* own, const double* nei, int k, double* out) {
  for (int c = 0; c < k; ++c) out[c] = w * (own[c] - nei[c]) + nei[c];
}

// A coupled (processor) face: w own + (1 - w) nei, as OpenFOAM interpolates across a patch.
inline void interpolate_coupled(double w, const double* own, const double* nei, int k, double* out) {
  for (int c = 0; c < k; ++c) out[c] = w * own[c] + (1.0 - w) * nei[c];
}

// The owner's value without its normal part, OpenFOAM's basicSymmetry patch value:
// (v + (I - 2 n n).v) / 2 with n = Sf / |Sf|.
inline void reflect(const glm::dvec3& sf, const double* own, double* out) {
  const glm::dvec3 n = sf / std::sqrt(glm::dot(sf, sf));
  const double t[9] = {1 - 2 * n.x * n.x, -2 * n.x * n.y,    -2 * n.x * n.z,   -2 * n.y * n.x,   1 - 2 * n.y * n.y,
                       -2 * n.y * n.z,    -2 * n.z * n.x,    -2 * n.z * n.y,   1 - 2 * n.z * n.z};
  for (int i = 0; i < 3; ++i) {
    const double tv = t[3 * i] * own[0] + t[3 * i + 1] * own[1] + t[3 * i + 2] * own[2];
    out[i] = (own[i] + tv) / 2.0;
  }
}

// Sf (outer) phi_f: the face's contribution to the owner's gradient sum (3k doubles).
inline void face_flux(const glm::dvec3& sf, const double* phi, int k, double* out) {
  for (int i = 0; i < 3; ++i)
    for (int c = 0; c < k; ++c) out[i * k + c] = sf[i] * phi[c];
}

// (Cf - C) . g for a gradient g of k components: the extrapolated change of each component.
inline void extrapolate(const glm::dvec3& d, const double* g, int k, double* out) {
  for (int c = 0; c < k; ++c) out[c] = d.x * g[c] + d.y * g[k + c] + d.z * g[2 * k + c];
}

// cellLimitedGrad::limitFaceCmpt with the minmax limiter.
inline void limit_face(double& limiter, double max_delta, double min_delta, double extrapolated) {
  double r;
  if (extrapolated > kSmall) {
    r = max_delta / extrapolated;
  } else if (extrapolated < -kSmall) {
    r = min_delta / extrapolated;
  } else {
    return;
  }
  limiter = std::min(limiter, r);
}

// The limiter's bounds for coefficient k: max/min of the neighbours less the cell's value,
// widened by (1/k - 1) (max - min) when k < 1.
inline void limiter_bounds(double k, double max_v, double min_v, double v, double& max_delta, double& min_delta) {
  max_delta = max_v - v;
  min_delta = min_v - v;
  if (k < 1.0) {
    const double widen = (1.0 / k - 1.0) * (max_delta - min_delta);
    max_delta += widen;
    min_delta -= widen;
  }
}

// Q = 0.5 (tr(g)^2 - tr(g & g)).
inline double q_criterion(const double* g) {
  const double tr = g[0] + g[4] + g[8];
  const double gg_xx = g[0] * g[0] + g[1] * g[3] + g[2] * g[6];
  const double gg_yy = g[3] * g[1] + g[4] * g[4] + g[5] * g[7];
  const double gg_zz = g[6] * g[2] + g[7] * g[5] + g[8] * g[8];
  return 0.5 * (tr * tr - (gg_xx + gg_yy + gg_zz));
}

// 2 *(skew(g)): the Hodge dual of the skew part, (yz, -xz, xy), doubled.
inline void vorticity(const double* g, double* out) {
  const double yz = 0.5 * (g[5] - g[7]), xz = 0.5 * (g[2] - g[6]), xy = 0.5 * (g[1] - g[3]);
  out[0] = 2.0 * yz;
  out[1] = 2.0 * -xz;
  out[2] = 2.0 * xy;
}

}  // namespace cfdtiles::foam::grad

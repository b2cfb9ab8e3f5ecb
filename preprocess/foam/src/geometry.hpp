#pragma once
// OpenFOAM's face and cell geometry (primitiveMeshFaceCentresAndAreas.C and
// primitiveMeshCellCentresAndVols.C of OpenFOAM v1912), written out so the reader's centres
// match the `C` field OpenFOAM writes to the last bits.
#include <cmath>
#include <cstdint>
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

namespace cfdtiles::foam {

// OpenFOAM's ROOTVSMALL and VSMALL for double precision.
inline constexpr double kRootVSmall = 1.0e-150;
inline constexpr double kVSmall = 1.0e-300;

// Face centre and area vector. A triangle is computed directly; any other polygon as a fan of
// triangles (p_i, p_i+1, point average), centroids weighted by the magnitude of each
// triangle's area vector, area vector = half the sum of the triangles' normals.
inline void face_centre_area(const glm::dvec3* pts, const int64_t* f, size_t n, glm::dvec3& centre, glm::dvec3& area) {
  if (n == 3) {
    const glm::dvec3& a = pts[f[0]];
    const glm::dvec3& b = pts[f[1]];
    const glm::dvec3& c = pts[f[2]];
    centre = (1.0 / 3.0) * (a + b + c);
    area = 0.5 * glm::cross(b - a, c - a);
    return;
  }
  glm::dvec3 est = pts[f[0]];
  for (size_t i = 1; i < n; ++i) est += pts[f[i]];
  est /= static_cast<double>(n);
  glm::dvec3 sum_n(0.0);
  double sum_a = 0.0;
  glm::dvec3 sum_ac(0.0);
  for (size_t i = 0; i < n; ++i) {
    const glm::dvec3& p = pts[f[i]];
    const glm::dvec3& q = pts[f[i + 1 == n ? 0 : i + 1]];
    glm::dvec3 c = p + q + est;
    glm::dvec3 nrm = glm::cross(q - p, est - p);
    double a = std::sqrt(glm::dot(nrm, nrm));
    sum_n += nrm;
    sum_a += a;
    sum_ac += a * c;
  }
  if (sum_a < kRootVSmall) {
    centre = est;
    area = glm::dvec3(0.0);
  } else {
    centre = (1.0 / 3.0) * sum_ac / sum_a;
    area = 0.5 * sum_n;
  }
}

// Accumulator of one cell's pyramid decomposition about cEst (the mean of its face centres).
// `area` is the face's area vector pointing out of the cell (negated for the neighbour side,
// which is exactly OpenFOAM's Sf & (cEst - Cf)).
struct PyramidSum {
  glm::dvec3 weighted{0.0};
  double volume3 = 0.0;
  void add(const glm::dvec3& face_centre, const glm::dvec3& area, const glm::dvec3& cest) {
    double pyr3 = glm::dot(area, face_centre - cest);
    glm::dvec3 pc = 0.75 * face_centre + 0.25 * cest;
    weighted += pyr3 * pc;
    volume3 += pyr3;
  }
  glm::dvec3 centre(const glm::dvec3& cest) const { return std::abs(volume3) > kVSmall ? weighted / volume3 : cest; }
};

}  // namespace cfdtiles::foam

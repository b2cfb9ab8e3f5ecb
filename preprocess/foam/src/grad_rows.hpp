#pragma once
// What both gradient strategies (grad_table.cpp: any face order; grad_window.cpp: OpenFOAM's
// upper-triangular order) do with a cell's row and a face: the row layout, the face's fluxes,
// the boundary value of a patch face, the sums, the limiter's min/max and limits, and the cell's
// results. The order in which they are called is the strategy's; the arithmetic is here once.
#include <algorithm>
#include <glm/vec3.hpp>
#include <vector>

#include "grad_math.hpp"
#include "grad_pass.hpp"

namespace cfdtiles::foam {

// Where each part of a cell's row lies (in doubles).
struct RowLayout {
  static constexpr size_t kCentre = 0, kVolume = 3;
  struct Input {
    int k = 1;
    size_t phi = 0, sum = 0, min = 0, max = 0;
    std::vector<size_t> limiter;  // per limiter coefficient
  };
  std::vector<Input> in;
  size_t size = 4;
  explicit RowLayout(const std::vector<GradInput>& inputs);
  // A row as filled before the passes: centre and volume, the values, sums 0, min = max = the
  // value, limiters 1.
  void init(double* row, const double* geometry, const std::vector<const double*>& values) const;
  bool limited() const;

 private:
  size_t take(size_t n) {
    size += n;
    return size - n;
  }
};

inline glm::dvec3 row_centre(const double* row) { return {row[0], row[1], row[2]}; }

class GradOps {
 public:
  GradOps(const GradPass& p, const RowLayout& layout) : p_(p), l_(layout) {}
  size_t inputs() const { return l_.in.size(); }
  // Doubles per face and input the strategies keep between the computing and the adding step.
  size_t per_face(size_t f) const { return 3 * static_cast<size_t>(l_.in[f].k); }

  // An internal face: each input's flux Sf phi_f into flux[f] (per_face(f) doubles).
  void internal_fluxes(const glm::dvec3& sf, const glm::dvec3& cf, const double* ro, const double* rn,
                       const std::vector<double*>& flux) const;
  // A boundary face of patch `pt` (face `local` of it) of input f: its flux, and in `other`
  // the value the limiter's min/max see. False for a face without a value (empty patch).
  bool boundary_flux(size_t f, size_t pt, size_t local, const glm::dvec3& sf, const glm::dvec3& cf, const double* ro,
                     double* flux, double* other) const;
  // The sums and min/max of an internal face (owner and neighbour rows) and of a boundary face.
  void add_internal(size_t f, double* ro, double* rn, const double* flux) const;
  void add_boundary(size_t f, double* ro, const double* flux, const double* other) const;
  bool limited(size_t f) const { return !l_.in[f].limiter.empty(); }
  // (Cf - C) . g of the row's gradient, k doubles into out.
  void extrapolate(size_t f, const glm::dvec3& cf, const double* row, double* out) const;
  // Limits the row's limiters of input f by one face's extrapolations.
  void limit(size_t f, double* row, const double* extrapolated) const;
  // The cell's results, appended to out[o] per output.
  void results(const double* row, std::vector<std::vector<double>>& out) const;

 private:
  void gradient(const double* row, size_t f, double* g) const;
  const GradPass& p_;
  const RowLayout& l_;
};

}  // namespace cfdtiles::foam

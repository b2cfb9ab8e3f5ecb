#include "grad_rows.hpp"

namespace cfdtiles::foam {

RowLayout::RowLayout(const std::vector<GradInput>& inputs) {
  for (const GradInput& g : inputs) {
    Input l;
    l.k = g.components;
    const auto k = static_cast<size_t>(g.components);
    l.phi = take(k);
    l.sum = take(3 * k);
    if (!g.limiter_k.empty()) {
      l.min = take(k);
      l.max = take(k);
      for (size_t s = 0; s < g.limiter_k.size(); ++s) l.limiter.push_back(take(k));
    }
    in.push_back(std::move(l));
  }
}

void RowLayout::init(double* row, const double* geometry, const std::vector<const double*>& values) const {
  std::fill_n(row, size, 0.0);
  std::copy_n(geometry, 4, row);
  for (size_t f = 0; f < in.size(); ++f) {
    const Input& l = in[f];
    const auto k = static_cast<size_t>(l.k);
    std::copy_n(values[f], k, row + l.phi);
    if (l.limiter.empty()) continue;
    std::copy_n(values[f], k, row + l.min);
    std::copy_n(values[f], k, row + l.max);
    for (size_t s : l.limiter) std::fill_n(row + s, k, 1.0);
  }
}

bool RowLayout::limited() const {
  return std::any_of(in.begin(), in.end(), [](const Input& l) { return !l.limiter.empty(); });
}

void GradOps::internal_fluxes(const glm::dvec3& sf, const glm::dvec3& cf, const double* ro, const double* rn,
                              const std::vector<double*>& flux) const {
  const double w = grad::owner_weight(sf, cf, row_centre(ro), row_centre(rn));
  double phi[3];
  for (size_t f = 0; f < l_.in.size(); ++f) {
    const RowLayout::Input& l = l_.in[f];
    grad::interpolate(w, ro + l.phi, rn + l.phi, l.k, phi);
    grad::face_flux(sf, phi, l.k, flux[f]);
  }
}

bool GradOps::boundary_flux(size_t f, size_t pt, size_t local, const glm::dvec3& sf, const glm::dvec3& cf,
                            const double* ro, double* flux, double* other) const {
  const RowLayout::Input& l = l_.in[f];
  const auto k = static_cast<size_t>(l.k);
  const PatchValues& pv = p_.inputs[f].patches[pt];
  const double* own = ro + l.phi;
  double phi[3];
  switch (pv.rule) {
    case PatchValues::none:
      return false;
    case PatchValues::given:
      std::copy_n(&pv.values[local * k], k, phi);
      break;
    case PatchValues::owner:
      std::copy_n(own, k, phi);
      break;
    case PatchValues::reflect:
      grad::reflect(sf, own, phi);
      break;
    case PatchValues::zero:
      std::fill_n(phi, k, 0.0);
      break;
    case PatchValues::neighbour: {
      // Across a processor patch: interpolated between the cells as an internal face is, and
      // the limiter sees the neighbour cell's value.
      const double* nv = &p_.inputs[f].halo_values[pt][local * k];
      const double w = grad::owner_weight(sf, cf, row_centre(ro), p_.halo_centres[pt][local]);
      grad::interpolate_coupled(w, own, nv, l.k, phi);
      std::copy_n(nv, k, other);
      grad::face_flux(sf, phi, l.k, flux);
      return true;
    }
  }
  std::copy_n(phi, k, other);
  grad::face_flux(sf, phi, l.k, flux);
  return true;
}

namespace {
void widen(double* row, const RowLayout::Input& l, const double* v) {
  for (size_t c = 0; c < static_cast<size_t>(l.k); ++c) {
    row[l.max + c] = std::max(row[l.max + c], v[c]);
    row[l.min + c] = std::min(row[l.min + c], v[c]);
  }
}
}  // namespace

void GradOps::add_internal(size_t f, double* ro, double* rn, const double* flux) const {
  const RowLayout::Input& l = l_.in[f];
  const size_t n = 3 * static_cast<size_t>(l.k);
  for (size_t j = 0; j < n; ++j) ro[l.sum + j] += flux[j];
  for (size_t j = 0; j < n; ++j) rn[l.sum + j] -= flux[j];
  if (l.limiter.empty()) return;
  widen(ro, l, rn + l.phi);
  widen(rn, l, ro + l.phi);
}

void GradOps::add_boundary(size_t f, double* ro, const double* flux, const double* other) const {
  const RowLayout::Input& l = l_.in[f];
  const size_t n = 3 * static_cast<size_t>(l.k);
  for (size_t j = 0; j < n; ++j) ro[l.sum + j] += flux[j];
  if (!l.limiter.empty()) widen(ro, l, other);
}

void GradOps::gradient(const double* row, size_t f, double* g) const {
  const RowLayout::Input& l = l_.in[f];
  const double v = row[RowLayout::kVolume];
  for (size_t j = 0; j < 3 * static_cast<size_t>(l.k); ++j) g[j] = row[l.sum + j] / v;
}

void GradOps::extrapolate(size_t f, const glm::dvec3& cf, const double* row, double* out) const {
  double g[9];
  gradient(row, f, g);
  grad::extrapolate(cf - row_centre(row), g, l_.in[f].k, out);
}

void GradOps::limit(size_t f, double* row, const double* extrapolated) const {
  const RowLayout::Input& l = l_.in[f];
  for (size_t s = 0; s < l.limiter.size(); ++s)
    for (size_t c = 0; c < static_cast<size_t>(l.k); ++c) {
      double max_delta, min_delta;
      grad::limiter_bounds(p_.inputs[f].limiter_k[s], row[l.max + c], row[l.min + c], row[l.phi + c], max_delta,
                           min_delta);
      grad::limit_face(row[l.limiter[s] + c], max_delta, min_delta, extrapolated[c]);
    }
}

void GradOps::results(const double* row, std::vector<std::vector<double>>& out) const {
  double g[9];
  for (size_t o = 0; o < p_.outputs.size(); ++o) {
    const GradOutputSpec& spec = p_.outputs[o];
    const RowLayout::Input& l = l_.in[spec.input];
    gradient(row, spec.input, g);
    if (spec.limiter >= 0) {
      const double* lim = row + l.limiter[static_cast<size_t>(spec.limiter)];
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < l.k; ++j) g[i * l.k + j] *= lim[j];
    }
    switch (spec.result) {
      case GradResult::gradient:
        out[o].insert(out[o].end(), g, g + 3 * l.k);
        break;
      case GradResult::q_criterion:
        out[o].push_back(grad::q_criterion(g));
        break;
      case GradResult::vorticity: {
        double w[3];
        grad::vorticity(g, w);
        out[o].insert(out[o].end(), w, w + 3);
        break;
      }
    }
  }
}

}  // namespace cfdtiles::foam

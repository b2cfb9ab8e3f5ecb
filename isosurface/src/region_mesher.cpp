#include "cfdtiles/isosurface/region_mesher.hpp"

#include <algorithm>
#include <cmath>

#include "cfdtiles/isosurface/cube_cases.hpp"

namespace cfdtiles::iso {

void RegionMesh::clear() {
  positions.clear();
  normals.clear();
  colors.clear();
  triangles.clear();
  seam_keys.clear();
}

namespace {

constexpr int32_t kNone = -1;

class Mesher {
 public:
  Mesher(const Lattice& lattice, const std::array<int64_t, 3>& base, const SampleBlock& block,
         const SampleBlock* color, RegionMesh& out)
      : l_(lattice), base_(base), b_(block), c_(color), out_(out), n_(block.n), w_(block.n + 1) {
    const auto plane = static_cast<size_t>(w_ * w_);
    for (int p = 0; p < 2; ++p) {
      edges_[p].assign(2 * plane, kNone);
      samples_[p].assign(plane, kNone);
    }
    vertical_.assign(plane, kNone);
    step_ = {1, static_cast<size_t>(b_.stride), static_cast<size_t>(b_.stride * b_.stride)};
  }

  void run() {
    std::array<int64_t, 3> lo{}, hi{};
    for (int d = 0; d < 3; ++d) {
      lo[d] = std::max<int64_t>(0, l_.lo[d] - base_[d]);
      hi[d] = std::min<int64_t>(n_, l_.hi[d] - base_[d]);
      if (lo[d] >= hi[d]) return;
    }
    const auto& cases = cube_cases();
    for (int64_t k = lo[2]; k < hi[2]; ++k) {
      next_layer(k == lo[2]);
      for (int64_t j = lo[1]; j < hi[1]; ++j)
        for (int64_t i = lo[0]; i < hi[0]; ++i) {
          const size_t at = b_.at(i, j, k);
          int bits = 0;
          bool complete = true;
          for (int c = 0; c < 8; ++c) {
            const size_t s = corner(at, c);
            complete = complete && (b_.all || b_.has[s]);
            bits |= (static_cast<double>(b_.values[s]) >= l_.value ? 1 : 0) << c;
          }
          if (!complete || bits == 0 || bits == 255) continue;
          const CubeCase& cc = cases[static_cast<size_t>(bits)];
          for (int t = 0; t < cc.triangles; ++t) {
            uint32_t v[3];
            for (int e = 0; e < 3; ++e) v[e] = vertex(i, j, k, cc.edges[static_cast<size_t>(t)][static_cast<size_t>(e)]);
            if (v[0] == v[1] || v[1] == v[2] || v[0] == v[2]) continue;  // collapsed by a snap
            out_.triangles.insert(out_.triangles.end(), {v[0], v[1], v[2]});
          }
        }
    }
  }

 private:
  size_t corner(size_t at, int c) const {
    return at + (c & 1 ? step_[0] : 0) + (c & 2 ? step_[1] : 0) + (c & 4 ? step_[2] : 0);
  }

  // Cube layer k: the vertex indices of plane k+1 become those of plane k.
  void next_layer(bool first) {
    if (first) {
      for (int p = 0; p < 2; ++p) {
        std::fill(edges_[p].begin(), edges_[p].end(), kNone);
        std::fill(samples_[p].begin(), samples_[p].end(), kNone);
      }
    } else {
      std::swap(edges_[0], edges_[1]);
      std::swap(samples_[0], samples_[1]);
      std::fill(edges_[1].begin(), edges_[1].end(), kNone);
      std::fill(samples_[1].begin(), samples_[1].end(), kNone);
    }
    std::fill(vertical_.begin(), vertical_.end(), kNone);
  }

  // The vertex of cube (i, j, k)'s edge e, made on first use.
  uint32_t vertex(int64_t i, int64_t j, int64_t k, int edge) {
    const int lower = edge_corners(edge)[0];
    const int axis = edge / 4;
    std::array<int64_t, 3> s = {i + (lower & 1), j + ((lower >> 1) & 1), k + ((lower >> 2) & 1)};
    const size_t at = b_.at(s[0], s[1], s[2]);
    const double f0 = b_.values[at], f1 = b_.values[at + step_[static_cast<size_t>(axis)]];
    const double t = (l_.value - f0) / (f1 - f0);
    if (t < l_.snap || t > 1 - l_.snap) {
      if (t > 1 - l_.snap) s[static_cast<size_t>(axis)] += 1;
      int32_t& index = samples_[s[2] - k][static_cast<size_t>(s[1] * w_ + s[0])];
      if (index == kNone) index = make(s, 3, 0.0);
      return static_cast<uint32_t>(index);
    }
    int32_t& index = axis == 2 ? vertical_[static_cast<size_t>(s[1] * w_ + s[0])]
                               : edges_[s[2] - k][static_cast<size_t>((s[1] * w_ + s[0]) * 2 + axis)];
    if (index == kNone) index = make(s, axis, t);
    return static_cast<uint32_t>(index);
  }

  // Central difference of the samples along axis d at block position `at`, one-sided next to
  // a sample without data.
  double gradient(size_t at, int d) const {
    const size_t step = step_[static_cast<size_t>(d)];
    const bool up = b_.all || b_.has[at + step], down = b_.all || b_.has[at - step];
    const double h = l_.spacing[static_cast<size_t>(d)];
    if (up && down) return (static_cast<double>(b_.values[at + step]) - b_.values[at - step]) / (2 * h);
    if (up) return (static_cast<double>(b_.values[at + step]) - b_.values[at]) / h;
    if (down) return (static_cast<double>(b_.values[at]) - b_.values[at - step]) / h;
    return 0;
  }

  // A new vertex at local sample s moved by t along axis (axis 3: the sample itself).
  int32_t make(const std::array<int64_t, 3>& s, int axis, double t) {
    const size_t at = b_.at(s[0], s[1], s[2]);
    const auto index = static_cast<int32_t>(out_.vertex_count());
    double n[3], len = 0;
    for (int d = 0; d < 3; ++d) {
      double p = l_.first[static_cast<size_t>(d)] + static_cast<double>(base_[d] + s[d]) * l_.spacing[d];
      double g = gradient(at, d);
      if (axis == d) p += t * l_.spacing[d];
      if (axis < 3) g += t * (gradient(at + step_[static_cast<size_t>(axis)], d) - g);
      out_.positions.push_back(static_cast<float>(p));
      n[d] = g;
      len += g * g;
    }
    len = std::sqrt(len);
    for (double c : n) out_.normals.push_back(len > 0 ? static_cast<float>(c / len) : 0.0f);
    if (c_) {
      double c = c_->values[at];
      if (axis < 3) c += t * (static_cast<double>(c_->values[at + step_[static_cast<size_t>(axis)]]) - c);
      out_.colors.push_back(static_cast<float>(c));
    }
    bool seam = false;
    for (int d = 0; d < 3; ++d) seam = seam || (d != axis && (s[d] == 0 || s[d] == n_));
    if (seam) {
      const uint64_t key =
          ((static_cast<uint64_t>(base_[2] + s[2]) * static_cast<uint64_t>(l_.samples[1]) +
            static_cast<uint64_t>(base_[1] + s[1])) *
               static_cast<uint64_t>(l_.samples[0]) +
           static_cast<uint64_t>(base_[0] + s[0])) *
              4 +
          static_cast<uint64_t>(axis);
      out_.seam_keys.emplace_back(static_cast<uint32_t>(index), key);
    }
    return index;
  }

  const Lattice& l_;
  const std::array<int64_t, 3> base_;
  const SampleBlock& b_;
  const SampleBlock* c_;
  RegionMesh& out_;
  const int64_t n_, w_;
  std::array<size_t, 3> step_{};
  std::array<std::vector<int32_t>, 2> edges_, samples_;  // planes k and k+1
  std::vector<int32_t> vertical_;                        // z edges between them
};

}  // namespace

void mesh_region(const Lattice& lattice, const std::array<int64_t, 3>& base, const SampleBlock& block,
                 const SampleBlock* color, RegionMesh& out) {
  out.clear();
  Mesher(lattice, base, block, color, out).run();
}

}  // namespace cfdtiles::iso

// One polyMesh to write: the whole grid, or one processor's slab of it. Cells, points and faces are
// numbered here, and faces are generated on demand, cell by cell, in OpenFOAM order:
//  - cells in base-cell order (x fastest), the 8 children of a split cell consecutively;
//  - a cell owns its +x, +y, +z internal faces (the neighbour always has a higher index there), sorted
//    by neighbour, so internal faces come out upper-triangular without any global sort;
//  - boundary faces (domain sides, buildings, processor cuts) are kept per patch (O(surface) memory).
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "grid.hpp"

namespace cfdtiles::synth {

// A fine lattice point packed as I | J << 21 | K << 42.
using PointKey = uint64_t;
inline PointKey pack(int i, int j, int k) {
  return static_cast<uint64_t>(i) | static_cast<uint64_t>(j) << 21 | static_cast<uint64_t>(k) << 42;
}
inline std::array<int, 3> unpack(PointKey p) {
  return {static_cast<int>(p & 0x1FFFFF), static_cast<int>(p >> 21 & 0x1FFFFF), static_cast<int>(p >> 42)};
}

struct Face {
  int size = 0;
  std::array<PointKey, 8> points{};  // ring, right-handed about the normal (owner -> neighbour / outwards)
  int64_t owner = -1;
  int64_t neighbour = -1;        // internal faces only
  std::array<int, 3> centre2{};  // twice the face centre in fine lattice units (for processor values)
};

struct Patch {
  std::string name;
  std::string type;  // patch, wall, processor
  int neighbour_proc = -1;
  std::vector<Face> faces;
};

class SubMesh {
 public:
  // proc < 0: the whole grid. Otherwise the base cells [slab_lo, slab_hi) along axis are this processor's.
  SubMesh(const Grid& grid, int proc, int nprocs, int axis, int slab_lo, int slab_hi);

  const Grid& grid() const { return *g_; }
  int proc() const { return proc_; }
  int64_t cells() const { return n_cells_; }
  int64_t points() const { return n_points_; }
  int64_t internal_faces() const { return n_internal_; }
  int64_t face_labels() const { return n_face_labels_; }  // total points over all faces
  int64_t faces() const;
  const std::vector<Patch>& patches() const { return patches_; }
  const CellBox& box() const { return box_; }

  // Calls f(const Face&) for every internal face in file order.
  template <class F>
  void for_each_internal_face(F&& f) const;
  // Calls f(const Face&) for every face in file order: internal, then patch by patch.
  template <class F>
  void for_each_face(F&& f) const {
    for_each_internal_face(f);
    for (const Patch& p : patches_)
      for (const Face& face : p.faces) f(face);
  }
  // Calls f(lo, hi) with the fine lattice box of every cell, in cell order.
  template <class F>
  void for_each_cell(F&& f) const;
  // Calls f(x, y, z) for every point in point order.
  template <class F>
  void for_each_point(F&& f) const;

  int64_t point_id(PointKey key) const;

  // Base-cell index of each cell's parent, in cell order (for choosing NaN cells independently of slabs).
  int64_t global_base_index(int i, int j, int k) const { return static_cast<int64_t>(g_->index(i, j, k)); }

 private:
  // Emits the faces of one cell: internal ones it owns (to `internal`, unsorted) and, with kBoundary,
  // boundary ones (to `boundary`).
  template <bool kBoundary, class Internal, class Boundary>
  void cell_faces(int i, int j, int k, int child, int64_t id, Internal&& internal, Boundary&& boundary) const;
  Face make_face(int axis, int plane, int u0, int u1, int v0, int v1, bool positive) const;
  bool mine(int i, int j, int k) const { return box_.contains(i, j, k); }
  size_t base_slot(int i, int j, int k) const {  // of a base cell of the slab, in cell order
    return ((static_cast<size_t>(k - box_.lo[2]) * sy_) + (j - box_.lo[1])) * sx_ + (i - box_.lo[0]);
  }
  int64_t first_cell(int i, int j, int k) const { return first_cell_[base_slot(i, j, k)]; }
  // Calls f(i, j, k, state) for every base cell of the slab that is not removed, in cell order.
  template <class F>
  void for_each_base_cell(F&& f) const;
  // Calls f(i, j, k, child, id) for every cell in cell order: a fluid base cell once (child
  // -1), a refined one as its 8 children (child 0..7); id is the cell's number.
  template <class F>
  void for_each_cell_id(F&& f) const;
  void number_cells();
  void collect_boundary_and_points();

  const Grid* g_;
  int proc_;
  CellBox box_;
  size_t sx_ = 0, sy_ = 0, sz_ = 0;
  std::vector<int64_t> first_cell_;  // per base cell of the slab; -1 for removed
  int64_t n_cells_ = 0, n_points_ = 0, n_internal_ = 0, n_face_labels_ = 0;
  // Point ids: base lattice of the slab, then the fine points of the refinement box inside the slab.
  std::array<int, 3> rlo_{}, rhi_{};  // fine lattice box of refine-box points in this slab (closed)
  bool has_rpts_ = false;
  std::vector<int64_t> base_pid_, refine_pid_;
  std::vector<Patch> patches_;
  int patch_proc_lower_ = -1, patch_proc_upper_ = -1;  // indices into patches_
};

// ---- template implementations ----

template <class F>
void SubMesh::for_each_base_cell(F&& f) const {
  for (int k = box_.lo[2]; k < box_.hi[2]; ++k)
    for (int j = box_.lo[1]; j < box_.hi[1]; ++j)
      for (int i = box_.lo[0]; i < box_.hi[0]; ++i) {
        const CellState s = g_->at(i, j, k);
        if (s != CellState::kRemoved) f(i, j, k, s);
      }
}

template <class F>
void SubMesh::for_each_cell_id(F&& f) const {
  for_each_base_cell([&](int i, int j, int k, CellState s) {
    const int64_t first = first_cell(i, j, k);
    if (s != CellState::kRefined) {
      f(i, j, k, -1, first);
      return;
    }
    for (int ch = 0; ch < 8; ++ch) f(i, j, k, ch, first + ch);
  });
}

template <bool kBoundary, class Internal, class Boundary>
void SubMesh::cell_faces(int i, int j, int k, int child, int64_t id, Internal&& internal, Boundary&& boundary) const {
  const Grid& g = *g_;
  const std::array<int, 3> b{i, j, k};
  const std::array<int, 3> c{child & 1, child >> 1 & 1, child >> 2 & 1};
  const bool fine = child >= 0;
  std::array<int, 3> lo{}, hi{};
  for (int a = 0; a < 3; ++a) {
    lo[a] = fine ? 2 * b[a] + c[a] : 2 * b[a];
    hi[a] = fine ? lo[a] + 1 : lo[a] + 2;
  }
  for (int a = 0; a < 3; ++a) {
    const int ua = (a + 1) % 3, va = (a + 2) % 3;
    for (int side = 0; side < 2; ++side) {
      const bool positive = side == 1;
      if constexpr (!kBoundary) {
        if (!positive) continue;  // only boundary faces look backwards
      }
      const int plane = positive ? hi[a] : lo[a];
      auto own_face = [&] { return make_face(a, plane, lo[ua], hi[ua], lo[va], hi[va], positive); };
      if (fine && c[a] == (positive ? 0 : 1)) {
        // The sibling across this face: internal, owned by the lower child.
        if (positive) {
          Face f = own_face();
          f.neighbour = id + (1 << a);
          internal(f);
        }
        continue;
      }
      std::array<int, 3> nb = b;
      nb[a] += positive ? 1 : -1;
      int patch = -1;
      bool nb_refined = false;
      if (nb[a] < 0 || nb[a] >= g.n[a]) {
        patch = a == 0 ? (positive ? 1 : 0) : a == 1 ? 2 : (positive ? 3 : 4);
      } else {
        const CellState ns = g.at(nb[0], nb[1], nb[2]);
        nb_refined = ns == CellState::kRefined;
        if (ns == CellState::kRemoved) {
          patch = 5;
        } else if (!mine(nb[0], nb[1], nb[2])) {
          patch = positive ? patch_proc_upper_ : patch_proc_lower_;
        } else if (!positive) {
          continue;  // internal, owned by the lower-numbered neighbour
        }
      }
      if constexpr (!kBoundary) {
        if (patch >= 0) continue;
      }
      if (!fine && nb_refined) {
        // Coarse cell against a split one: four sub-faces, in the order of the neighbour's children (the
        // same order on both sides of a processor cut).
        for (int nc = 0; nc < 8; ++nc) {
          if ((nc >> a & 1) != (positive ? 0 : 1)) continue;
          const int cu = nc >> ua & 1, cv = nc >> va & 1;
          Face f = make_face(a, plane, lo[ua] + cu, lo[ua] + cu + 1, lo[va] + cv, lo[va] + cv + 1, positive);
          if (patch < 0) {
            f.neighbour = first_cell(nb[0], nb[1], nb[2]) + nc;
            internal(f);
          } else {
            boundary(patch, f);
          }
        }
        continue;
      }
      Face f = own_face();
      if (patch >= 0) {
        boundary(patch, f);
      } else {
        int64_t n_id = first_cell(nb[0], nb[1], nb[2]);
        if (nb_refined) n_id += child ^ (1 << a);  // the mirrored child across the face
        f.neighbour = n_id;
        internal(f);
      }
    }
  }
}

template <class F>
void SubMesh::for_each_internal_face(F&& f) const {
  std::array<Face, 12> owned;
  for_each_cell_id([&](int i, int j, int k, int child, int64_t id) {
    int count = 0;
    cell_faces<false>(
        i, j, k, child, id,
        [&](Face& face) {
          face.owner = id;
          owned[count++] = face;
        },
        [](int, const Face&) {});
    // Insertion sort of at most 12 indices, by neighbour: the upper-triangular order within a row.
    std::array<int, 12> order;
    for (int q = 0; q < count; ++q) {
      int at = q;
      while (at > 0 && owned[order[at - 1]].neighbour > owned[q].neighbour) {
        order[at] = order[at - 1];
        --at;
      }
      order[at] = q;
    }
    for (int q = 0; q < count; ++q) f(owned[order[q]]);
  });
}

template <class F>
void SubMesh::for_each_cell(F&& f) const {
  for_each_cell_id([&](int i, int j, int k, int child, int64_t) {
    const std::array<int, 3> b{i, j, k};
    if (child < 0) {
      f(std::array<int, 3>{2 * i, 2 * j, 2 * k}, std::array<int, 3>{2 * i + 2, 2 * j + 2, 2 * k + 2}, b);
      return;
    }
    const std::array<int, 3> lo{2 * i + (child & 1), 2 * j + (child >> 1 & 1), 2 * k + (child >> 2 & 1)};
    f(lo, std::array<int, 3>{lo[0] + 1, lo[1] + 1, lo[2] + 1}, b);
  });
}

template <class F>
void SubMesh::for_each_point(F&& f) const {
  const Grid& g = *g_;
  size_t q = 0;
  for (int k = box_.lo[2]; k <= box_.hi[2]; ++k)
    for (int j = box_.lo[1]; j <= box_.hi[1]; ++j)
      for (int i = box_.lo[0]; i <= box_.hi[0]; ++i, ++q)
        if (base_pid_[q] >= 0) f(g.fine[0][2 * i], g.fine[1][2 * j], g.fine[2][2 * k]);
  if (!has_rpts_) return;
  q = 0;
  for (int k = rlo_[2]; k <= rhi_[2]; ++k)
    for (int j = rlo_[1]; j <= rhi_[1]; ++j)
      for (int i = rlo_[0]; i <= rhi_[0]; ++i, ++q)
        if (refine_pid_[q] >= 0) f(g.fine[0][i], g.fine[1][j], g.fine[2][k]);
}

}  // namespace cfdtiles::synth

#include "submesh.hpp"

#include <stdexcept>

namespace cfdtiles::synth {

SubMesh::SubMesh(const Grid& grid, int proc, int nprocs, int axis, int slab_lo, int slab_hi) : g_(&grid), proc_(proc) {
  box_.hi = grid.n;
  if (proc >= 0) {
    box_.lo[axis] = slab_lo;
    box_.hi[axis] = slab_hi;
  }
  sx_ = static_cast<size_t>(box_.hi[0] - box_.lo[0]);
  sy_ = static_cast<size_t>(box_.hi[1] - box_.lo[1]);
  sz_ = static_cast<size_t>(box_.hi[2] - box_.lo[2]);
  patches_ = {{"inlet", "patch", -1, {}}, {"outlet", "patch", -1, {}}, {"sides", "patch", -1, {}},
              {"top", "patch", -1, {}},   {"ground", "wall", -1, {}},  {"buildings", "wall", -1, {}}};
  // decomposePar orders processor patches by neighbour processor.
  auto add_proc = [&](int other) {
    patches_.push_back({"procBoundary" + std::to_string(proc) + "to" + std::to_string(other), "processor", other, {}});
    return static_cast<int>(patches_.size()) - 1;
  };
  if (proc > 0) patch_proc_lower_ = add_proc(proc - 1);
  if (proc >= 0 && proc + 1 < nprocs) patch_proc_upper_ = add_proc(proc + 1);
  number_cells();
  collect_boundary_and_points();
}

int64_t SubMesh::faces() const {
  int64_t n = n_internal_;
  for (const Patch& p : patches_) n += static_cast<int64_t>(p.faces.size());
  return n;
}

void SubMesh::number_cells() {
  first_cell_.assign(sx_ * sy_ * sz_, -1);
  for_each_base_cell([&](int i, int j, int k, CellState s) {
    first_cell_[base_slot(i, j, k)] = n_cells_;
    n_cells_ += s == CellState::kRefined ? 8 : 1;
  });
  if (n_cells_ == 0) throw std::invalid_argument("processor " + std::to_string(proc_) + " would have no cells");
}

Face SubMesh::make_face(int axis, int plane, int u0, int u1, int v0, int v1, bool positive) const {
  const int ua = (axis + 1) % 3, va = (axis + 2) % 3;
  Face f;
  auto at = [&](int u, int v) {
    std::array<int, 3> x{};
    x[axis] = plane;
    x[ua] = u;
    x[va] = v;
    return x;
  };
  auto add = [&](int u, int v, bool optional) {
    const std::array<int, 3> x = at(u, v);
    if (optional && !g_->in_refine_lattice(x[0], x[1], x[2])) return;
    f.points[f.size++] = pack(x[0], x[1], x[2]);
  };
  // Counter-clockwise seen from +axis (u, v, axis right-handed). A coarse face (extent 2) also passes
  // through the mid-edge points that split neighbours created: hanging nodes, so every cell is closed.
  const bool coarse = u1 - u0 == 2;
  const int um = (u0 + u1) / 2, vm = (v0 + v1) / 2;
  add(u0, v0, false);
  if (coarse) add(um, v0, true);
  add(u1, v0, false);
  if (coarse) add(u1, vm, true);
  add(u1, v1, false);
  if (coarse) add(um, v1, true);
  add(u0, v1, false);
  if (coarse) add(u0, vm, true);
  // Pointing to -axis: OpenFOAM's reverseFace (first point kept), which is also how decomposePar writes a
  // processor face on its neighbour's side.
  if (!positive) std::reverse(f.points.begin() + 1, f.points.begin() + f.size);
  const std::array<int, 3> c = at(u0 + u1, v0 + v1);
  f.centre2 = {c[0], c[1], c[2]};
  f.centre2[axis] = 2 * plane;
  return f;
}

void SubMesh::collect_boundary_and_points() {
  const Grid& g = *g_;
  base_pid_.assign((sx_ + 1) * (sy_ + 1) * (sz_ + 1), -1);
  has_rpts_ = g.has_refine;
  for (int a = 0; a < 3 && has_rpts_; ++a) {
    rlo_[a] = std::max(2 * g.refine.lo[a], 2 * box_.lo[a]);
    rhi_[a] = std::min(2 * g.refine.hi[a], 2 * box_.hi[a]);
    has_rpts_ = rlo_[a] <= rhi_[a];
  }
  if (has_rpts_) {
    size_t n = 1;
    for (int a = 0; a < 3; ++a) n *= static_cast<size_t>(rhi_[a] - rlo_[a] + 1);
    refine_pid_.assign(n, -1);
  }
  // Marks (id 0) every point a face uses, so that points only buildings touch are not written.
  auto mark = [&](const Face& f) {
    n_face_labels_ += f.size;
    for (int q = 0; q < f.size; ++q) {
      const auto [i, j, k] = unpack(f.points[q]);
      if ((i | j | k) & 1) {
        refine_pid_[(static_cast<size_t>(k - rlo_[2]) * (rhi_[1] - rlo_[1] + 1) + (j - rlo_[1])) *
                        (rhi_[0] - rlo_[0] + 1) +
                    (i - rlo_[0])] = 0;
      } else {
        base_pid_[(static_cast<size_t>(k / 2 - box_.lo[2]) * (sy_ + 1) + (j / 2 - box_.lo[1])) * (sx_ + 1) +
                  (i / 2 - box_.lo[0])] = 0;
      }
    }
  };
  for_each_cell_id([&](int i, int j, int k, int child, int64_t id) {
    cell_faces<true>(
        i, j, k, child, id,
        [&](Face& f) {
          ++n_internal_;
          mark(f);
        },
        [&](int patch, Face& f) {
          f.owner = id;
          mark(f);
          patches_[patch].faces.push_back(f);
        });
  });
  for (int64_t& id : base_pid_)
    if (id == 0) id = n_points_++;
  for (int64_t& id : refine_pid_)
    if (id == 0) id = n_points_++;
}

int64_t SubMesh::point_id(PointKey key) const {
  const auto [i, j, k] = unpack(key);
  if ((i | j | k) & 1)
    return refine_pid_[(static_cast<size_t>(k - rlo_[2]) * (rhi_[1] - rlo_[1] + 1) + (j - rlo_[1])) *
                           (rhi_[0] - rlo_[0] + 1) +
                       (i - rlo_[0])];
  return base_pid_[(static_cast<size_t>(k / 2 - box_.lo[2]) * (sy_ + 1) + (j / 2 - box_.lo[1])) * (sx_ + 1) +
                   (i / 2 - box_.lo[0])];
}

}  // namespace cfdtiles::synth

#include "grad_pass.hpp"

#include "grad_io.hpp"
#include "grad_strategies.hpp"

namespace cfdtiles::foam {

int result_components(GradResult r, int field_components) {
  switch (r) {
    case GradResult::gradient:
      return 3 * field_components;
    case GradResult::q_criterion:
      return 1;
    case GradResult::vorticity:
      return 3;
  }
  return 1;
}

namespace {

// The window when the faces are in OpenFOAM's order and the widest span of cells it must hold
// (twice over with a limiter, which lags a span behind) fits half of what rows may use (the ring
// grows by doubling), with a chunk of faces' reach to spare: the owners of one chunk of faces are
// at most kFaceChunk cells apart, and rows are read 4096 at a time. The table otherwise, also
// when all rows fit in memory anyway.
bool use_window(const GradPass& p) {
  if (p.strategy != GradStrategy::automatic) return p.strategy == GradStrategy::window;
  const RowLayout layout(p.inputs);
  const uint64_t point_bytes = std::min<uint64_t>(static_cast<uint64_t>(p.mesh->n_points) * 24, p.memory_budget / 4);
  const uint64_t rows = row_memory(p, point_bytes) / (layout.size * sizeof(double));
  if (static_cast<uint64_t>(p.mesh->n_cells) <= rows) return false;
  const FaceOrder order = scan_face_order(p);
  const uint64_t need = static_cast<uint64_t>(order.span) * (layout.limited() ? 2 : 1) + kFaceChunk + 4096;
  return order.upper_triangular && need <= rows / 2;
}

}  // namespace

GradCells::GradCells(GradPass pass) : pass_(std::move(pass)) {
  if (pass_.mesh->n_cells == 0) return;
  windowed_ = use_window(pass_);
  impl_ = windowed_ ? make_grad_window(pass_) : make_grad_table(pass_);
}

GradCells::~GradCells() = default;

bool GradCells::next(GradChunk& chunk) {
  chunk.clear();
  chunk.values.resize(pass_.outputs.size());
  chunk.first = written_;
  while (impl_ && chunk.size() == 0)
    if (!impl_->step(chunk)) impl_.reset();
  written_ += static_cast<int64_t>(chunk.size());
  return chunk.size() > 0;
}

}  // namespace cfdtiles::foam

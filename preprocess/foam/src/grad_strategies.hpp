#pragma once
// The two ways GradCells computes gradients (see grad_pass.hpp). A strategy writes the cells it
// has finished, in order, to a CellOutput at each step.
#include <memory>

#include "grad_pass.hpp"
#include "grad_rows.hpp"

namespace cfdtiles::foam {

class CellOutput {
 public:
  CellOutput(const GradOps& ops, GradChunk& chunk) : ops_(ops), chunk_(chunk) {}
  void write(const double* row) {
    chunk_.centres.push_back(row_centre(row));
    chunk_.volumes.push_back(row[RowLayout::kVolume]);
    ops_.results(row, chunk_.values);
  }

 private:
  const GradOps& ops_;
  GradChunk& chunk_;
};

class GradStrategyImpl {
 public:
  virtual ~GradStrategyImpl() = default;
  // Does some of the work, writing the cells it finishes; false once every cell is written.
  virtual bool step(GradChunk& out) = 0;
};

// Any face order: all rows in a CellTable, passes over the faces in file order, then the cells.
std::unique_ptr<GradStrategyImpl> make_grad_table(const GradPass& pass);

// OpenFOAM's upper-triangular face order: rows of a window of cells only (those between the
// lowest cell not finished and the highest neighbour reached), boundary faces first.
std::unique_ptr<GradStrategyImpl> make_grad_window(const GradPass& pass);

// Whether the internal faces are in upper-triangular order, and the widest span between a face's
// owner and the highest neighbour of the faces up to it (the window the strategy needs).
struct FaceOrder {
  bool upper_triangular = true;
  int64_t span = 0;
};
FaceOrder scan_face_order(const GradPass& pass);

// Memory the rows may take: the budget less the points and the passes' buffers.
uint64_t row_memory(const GradPass& pass, uint64_t point_bytes);

}  // namespace cfdtiles::foam

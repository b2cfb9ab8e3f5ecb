// The general gradient strategy, for any face order: every cell's row in a CellTable (in
// memory, or mmapped with counted blocks), then the faces in file order: the gradient pass, the
// limiter pass (cellLimited schemes only); then the cells' results are written in order.
#include <algorithm>

#include "cell_table.hpp"
#include "cfdtiles/work_team.hpp"
#include "geometry.hpp"
#include "grad_io.hpp"
#include "grad_strategies.hpp"

namespace cfdtiles::foam {
namespace {

class TablePasses : public GradStrategyImpl {
 public:
  explicit TablePasses(const GradPass& p)
      : p_(p), mesh_(*p.mesh), layout_(p.inputs), ops_(p, layout_), team_(std::max(1u, p.threads)) {
    points_ = std::make_unique<PointStore>(find_file(p.mesh_dir, "points"), p.memory_budget, p.temp_dir);
    if (static_cast<int64_t>(points_->size()) != mesh_.n_points)
      throw FoamError(p.mesh_dir.string() + ": the points file changed while reading");
    table_ = std::make_unique<CellTable>(mesh_.n_cells, layout_.size, row_memory(p, points_->resident_bytes()),
                                         p.temp_dir);
  }

  bool step(GradChunk& out) override {
    if (!computed_) {
      compute();
      computed_ = true;
      points_.reset();
      return true;
    }
    CellOutput cells(ops_, out);
    const int64_t end = std::min<int64_t>(mesh_.n_cells, next_ + (1 << 14));
    for (; next_ < end; ++next_) {
      table_->touch(next_);
      cells.write(table_->row(next_));
    }
    return next_ < mesh_.n_cells;
  }

 private:
  void compute() {
    RowSource rows(p_, layout_);
    constexpr size_t kRows = 1 << 13;
    std::vector<double> buf(kRows * layout_.size);
    for (int64_t done = 0; done < mesh_.n_cells;) {
      const size_t n = static_cast<size_t>(std::min<int64_t>(static_cast<int64_t>(kRows), mesh_.n_cells - done));
      rows.next(n, buf.data());
      table_->append_rows(buf.data(), n);
      done += static_cast<int64_t>(n);
    }
    rows.finish();
    table_->finish_fill();
    face_pass(false);
    if (layout_.limited()) face_pass(true);
  }

  // Counts the map pages the chunk's faces read (not thread-safe: on this thread, before the
  // faces are computed on all). False when the counts were reset meanwhile twice over: the
  // chunk then goes face by face.
  bool touch(const FaceChunk& c) {
    for (int attempt = 0; attempt < 2; ++attempt) {
      const uint64_t pr = points_->releases(), tr = table_->releases();
      points_->touch(c.labels.data(), static_cast<size_t>(c.offsets[c.n]));
      for (size_t i = 0; i < c.n; ++i) {
        table_->touch(c.own[i]);
        if (i < c.n_internal) table_->touch(c.nei[i]);
      }
      if (points_->releases() == pr && table_->releases() == tr) return true;
    }
    return false;
  }
  void touch_face(const FaceChunk& c, size_t i) {
    points_->touch(c.labels.data() + c.offsets[i], static_cast<size_t>(c.offsets[i + 1] - c.offsets[i]));
    table_->touch(c.own[i]);
    if (i < c.n_internal) table_->touch(c.nei[i]);
  }

  void face_pass(bool limiter) {
    FaceChunks chunks(p_.mesh_dir, mesh_, 0, mesh_.n_faces);
    PatchCursor patches(mesh_);
    FaceChunk c;
    while (chunks.next(c)) {
      prepare(c, patches);
      auto compute = [&](size_t b, size_t e) { limiter ? extrapolations(c, b, e) : fluxes(c, b, e); };
      if (touch(c)) {
        team_.run(c.n, compute, 1024);
        limiter ? limit(c, 0, c.n) : add(c, 0, c.n);
      } else {
        for (size_t i = 0; i < c.n; ++i) {
          touch_face(c, i);
          compute(i, i + 1);
          limiter ? limit(c, i, i + 1) : add(c, i, i + 1);
        }
      }
    }
  }

  void prepare(const FaceChunk& c, PatchCursor& patches) {
    patch_.resize(c.n);
    for (size_t i = c.n_internal; i < c.n; ++i) patch_[i] = patches.at(c.first + static_cast<int64_t>(i), p_.mesh_dir);
    sf_.resize(c.n);
    cf_.resize(c.n);
    flux_.resize(ops_.inputs());
    other_.resize(ops_.inputs());
    has_.assign(c.n * ops_.inputs(), 1);
    for (size_t f = 0; f < ops_.inputs(); ++f) {
      flux_[f].resize(c.n * ops_.per_face(f));
      other_[f].resize(c.n * 3);
    }
  }

  void geometry(const FaceChunk& c, size_t i) {
    face_centre_area(points_->data(), c.labels.data() + c.offsets[i],
                     static_cast<size_t>(c.offsets[i + 1] - c.offsets[i]), cf_[i], sf_[i]);
  }

  // Gradient pass, any thread.
  void fluxes(const FaceChunk& c, size_t b, size_t e) {
    std::vector<double*> out(ops_.inputs());
    for (size_t i = b; i < e; ++i) {
      geometry(c, i);
      const double* ro = table_->row(c.own[i]);
      if (i < c.n_internal) {
        for (size_t f = 0; f < out.size(); ++f) out[f] = &flux_[f][i * ops_.per_face(f)];
        ops_.internal_fluxes(sf_[i], cf_[i], ro, table_->row(c.nei[i]), out);
        continue;
      }
      for (size_t f = 0; f < ops_.inputs(); ++f)
        has_[i * ops_.inputs() + f] = ops_.boundary_flux(f, patch_[i].first, patch_[i].second, sf_[i], cf_[i], ro,
                                                         &flux_[f][i * ops_.per_face(f)], &other_[f][i * 3]);
    }
  }

  // Gradient pass, this thread, face order: the sums and the limiter's min/max.
  void add(const FaceChunk& c, size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) {
      double* ro = table_->row(c.own[i]);
      for (size_t f = 0; f < ops_.inputs(); ++f) {
        const double* flux = &flux_[f][i * ops_.per_face(f)];
        if (i < c.n_internal)
          ops_.add_internal(f, ro, table_->row(c.nei[i]), flux);
        else if (has_[i * ops_.inputs() + f])
          ops_.add_boundary(f, ro, flux, &other_[f][i * 3]);
      }
    }
  }

  // Limiter pass, any thread: (Cf - C) . g of the owner, and of the neighbour.
  void extrapolations(const FaceChunk& c, size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) {
      geometry(c, i);
      for (size_t f = 0; f < ops_.inputs(); ++f) {
        if (!ops_.limited(f)) continue;
        if (i >= c.n_internal && p_.inputs[f].patches[patch_[i].first].rule == PatchValues::none) {
          has_[i * ops_.inputs() + f] = 0;
          continue;
        }
        double* ex = &flux_[f][i * ops_.per_face(f)];
        ops_.extrapolate(f, cf_[i], table_->row(c.own[i]), ex);
        if (i < c.n_internal) ops_.extrapolate(f, cf_[i], table_->row(c.nei[i]), ex + p_.inputs[f].components);
      }
    }
  }

  // Limiter pass, this thread.
  void limit(const FaceChunk& c, size_t b, size_t e) {
    for (size_t i = b; i < e; ++i)
      for (size_t f = 0; f < ops_.inputs(); ++f) {
        if (!ops_.limited(f) || !has_[i * ops_.inputs() + f]) continue;
        const double* ex = &flux_[f][i * ops_.per_face(f)];
        ops_.limit(f, table_->row(c.own[i]), ex);
        if (i < c.n_internal) ops_.limit(f, table_->row(c.nei[i]), ex + p_.inputs[f].components);
      }
  }

  const GradPass& p_;
  const MeshInfo& mesh_;
  RowLayout layout_;
  GradOps ops_;
  WorkTeam team_;
  std::unique_ptr<PointStore> points_;
  bool computed_ = false;
  int64_t next_ = 0;  // next cell to write
  std::unique_ptr<CellTable> table_;
  std::vector<std::pair<size_t, size_t>> patch_;  // per face of the chunk (boundary faces): patch, face in it
  std::vector<glm::dvec3> sf_, cf_;
  std::vector<std::vector<double>> flux_, other_;  // per input
  std::vector<uint8_t> has_;                       // [face * inputs + input]: the face has a value
};

}  // namespace

std::unique_ptr<GradStrategyImpl> make_grad_table(const GradPass& pass) { return std::make_unique<TablePasses>(pass); }

}  // namespace cfdtiles::foam

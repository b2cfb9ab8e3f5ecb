#include "grad_pass.hpp"

#include <algorithm>
#include <functional>
#include <string>

#include "cell_table.hpp"
#include "fields.hpp"
#include "geometry.hpp"
#include "grad_math.hpp"
#include "mesh_files.hpp"
#include "parallel_for.hpp"

namespace cfdtiles::foam {
namespace {

constexpr size_t kChunk = 1 << 15;
// Read buffers, chunk arrays and output buffers of a pass: not available to the cell table.
constexpr uint64_t kPassReserve = 24ull << 20;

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
  explicit RowLayout(const std::vector<GradInput>& inputs) {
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
  size_t take(size_t n) {
    size += n;
    return size - n;
  }
};

// The faces of a piece in file order with their owners and (internal faces) neighbours.
struct FaceChunk {
  int64_t first = 0;  // face index of the chunk's first face
  size_t n = 0, n_internal = 0;
  std::vector<int64_t> offsets, labels, own, nei;
};

class FaceChunks {
 public:
  FaceChunks(const std::filesystem::path& mesh_dir, const MeshInfo& mesh)
      : mesh_(mesh),
        faces_(find_file(mesh_dir, "faces"), mesh.n_points),
        owner_(find_file(mesh_dir, "owner"), Elem::label, {"labelList"}, "owner"),
        neighbour_(find_file(mesh_dir, "neighbour"), Elem::label, {"labelList"}, "neighbour") {
    if (faces_.size() != mesh.n_faces || owner_.list().size() != mesh.n_faces ||
        neighbour_.list().size() != mesh.n_internal_faces)
      throw FoamError(mesh_dir.string() + ": the polyMesh files changed while reading");
  }
  bool next(FaceChunk& c) {
    c.first = done_;
    c.n = faces_.next(kChunk, c.offsets, c.labels);
    if (c.n == 0) {
      owner_.list().finish();
      neighbour_.list().finish();
      return false;
    }
    c.own.resize(c.n);
    owner_.list().read_labels(c.own.data(), c.n, 0, mesh_.n_cells);
    c.n_internal = static_cast<size_t>(std::clamp<int64_t>(mesh_.n_internal_faces - done_, 0, static_cast<int64_t>(c.n)));
    c.nei.resize(c.n_internal);
    neighbour_.list().read_labels(c.nei.data(), c.n_internal, 0, mesh_.n_cells);
    done_ += static_cast<int64_t>(c.n);
    return true;
  }

 private:
  const MeshInfo& mesh_;
  FaceReader faces_;
  ListFile owner_, neighbour_;
  int64_t done_ = 0;
};

class Passes {
 public:
  Passes(const GradPass& p, const std::function<void(double)>& progress)
      : p_(p), mesh_(*p.mesh), layout_(p.inputs), team_(std::max(1u, p.threads)), progress_(progress) {
    points_ = std::make_unique<PointStore>(find_file(p.mesh_dir, "points"), p.memory_budget, p.temp_dir);
    if (static_cast<int64_t>(points_->size()) != mesh_.n_points)
      throw FoamError(p.mesh_dir.string() + ": the points file changed while reading");
    const uint64_t fixed = points_->resident_bytes() + kPassReserve;
    const uint64_t cap = fixed < p.memory_budget * 3 / 4 ? p.memory_budget - fixed : p.memory_budget / 4;
    table_ = std::make_unique<CellTable>(mesh_.n_cells, layout_.size, cap, p.temp_dir);
    patch_of_.reserve(mesh_.patches.size());
    for (size_t i = 0; i < mesh_.patches.size(); ++i) patch_of_.push_back(i);
    std::sort(patch_of_.begin(), patch_of_.end(), [&](size_t a, size_t b) {
      return mesh_.patches[a].start_face < mesh_.patches[b].start_face;
    });
  }

  void run() {
    fill();
    limited_ = std::any_of(p_.inputs.begin(), p_.inputs.end(), [](const GradInput& g) { return !g.limiter_k.empty(); });
    face_pass(false, 0);
    if (limited_) face_pass(true, 1);
    output();
  }

 private:
  // Rows in cell order: centre and volume from the geometry file, the fields' values, sums 0,
  // min = max = the value, limiters 1.
  void fill() {
    const auto n_cells = static_cast<size_t>(mesh_.n_cells);
    std::vector<std::unique_ptr<FieldStream>> streams;
    for (const GradInput& g : p_.inputs) streams.push_back(open_field(g.file, mesh_.n_cells));
    constexpr size_t kRows = 1 << 13;
    std::vector<double> geo(4 * kRows), rows(layout_.size * kRows), values;
    for (size_t done = 0; done < n_cells;) {
      const size_t n = std::min(kRows, n_cells - done);
      p_.geometry->read_at(done * 4 * sizeof(double), geo.data(), n * 4 * sizeof(double));
      std::fill(rows.begin(), rows.begin() + static_cast<std::ptrdiff_t>(n * layout_.size), 0.0);
      for (size_t i = 0; i < n; ++i) std::copy_n(&geo[4 * i], 4, &rows[i * layout_.size]);
      for (size_t f = 0; f < streams.size(); ++f) {
        const RowLayout::Input& l = layout_.in[f];
        const auto k = static_cast<size_t>(l.k);
        if (!streams[f]->next(values, n) || values.size() != n * k)
          throw FoamError(p_.inputs[f].file.string() + ": field ends before cell " + std::to_string(done + n));
        for (size_t i = 0; i < n; ++i) {
          double* row = &rows[i * layout_.size];
          std::copy_n(&values[i * k], k, row + l.phi);
          if (l.limiter.empty()) continue;
          std::copy_n(&values[i * k], k, row + l.min);
          std::copy_n(&values[i * k], k, row + l.max);
          for (size_t s : l.limiter) std::fill_n(row + s, k, 1.0);
        }
      }
      table_->append_rows(rows.data(), n);
      done += n;
    }
    for (size_t f = 0; f < streams.size(); ++f)
      if (streams[f]->next(values, 1))
        throw FoamError(p_.inputs[f].file.string() + ": more values than the " + std::to_string(n_cells) + " cells");
    table_->finish_fill();
  }

  // The patch of boundary face `face` (patches in face order, cursor kept between calls).
  size_t patch_at(int64_t face) {
    while (cursor_ < patch_of_.size()) {
      const Patch& pt = mesh_.patches[patch_of_[cursor_]];
      if (face < pt.start_face + pt.n_faces && face >= pt.start_face) return patch_of_[cursor_];
      if (face < pt.start_face) break;
      ++cursor_;
    }
    throw FoamError(p_.mesh_dir.string() + ": boundary face " + std::to_string(face) + " lies in no patch");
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

  void face_pass(bool limiter, int index) {
    FaceChunks chunks(p_.mesh_dir, mesh_);
    FaceChunk c;
    cursor_ = 0;
    int64_t faces = 0;
    while (chunks.next(c)) {
      prepare(c);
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
      faces += static_cast<int64_t>(c.n);
      const double passes = limited_ ? 2.0 : 1.0;
      if (progress_ && mesh_.n_faces > 0)
        progress_((index + static_cast<double>(faces) / static_cast<double>(mesh_.n_faces)) / passes);
    }
  }

  // Per-chunk arrays, and the patch of each boundary face.
  void prepare(const FaceChunk& c) {
    patch_.resize(c.n);
    for (size_t i = c.n_internal; i < c.n; ++i) patch_[i] = patch_at(c.first + static_cast<int64_t>(i));
    sf_.resize(c.n);
    cf_.resize(c.n);
    per_face_.resize(p_.inputs.size());
    other_.resize(p_.inputs.size());
    skip_.assign(c.n * p_.inputs.size(), 0);
    for (size_t f = 0; f < p_.inputs.size(); ++f) {
      const auto k = static_cast<size_t>(layout_.in[f].k);
      per_face_[f].resize(c.n * 3 * k);  // fluxes (3k) or the two extrapolations (2k)
      other_[f].resize(c.n * k);
    }
  }

  void geometry(const FaceChunk& c, size_t i) {
    face_centre_area(points_->data(), c.labels.data() + c.offsets[i], static_cast<size_t>(c.offsets[i + 1] - c.offsets[i]),
                     cf_[i], sf_[i]);
  }
  glm::dvec3 centre(const double* row) const { return {row[0], row[1], row[2]}; }

  // Pass 1, any thread: face values and fluxes; boundary faces also the value the limiter's
  // min/max see (the patch value, or the neighbour cell's across a processor patch).
  void fluxes(const FaceChunk& c, size_t b, size_t e) {
    double phi[3], tmp[3];
    for (size_t i = b; i < e; ++i) {
      geometry(c, i);
      const double* ro = table_->row(c.own[i]);
      if (i < c.n_internal) {
        const double* rn = table_->row(c.nei[i]);
        const double w = grad::owner_weight(sf_[i], cf_[i], centre(ro), centre(rn));
        for (size_t f = 0; f < p_.inputs.size(); ++f) {
          const RowLayout::Input& l = layout_.in[f];
          grad::interpolate(w, ro + l.phi, rn + l.phi, l.k, phi);
          grad::face_flux(sf_[i], phi, l.k, &per_face_[f][i * 3 * static_cast<size_t>(l.k)]);
        }
        continue;
      }
      const size_t pt = patch_[i];
      const auto local = static_cast<size_t>(c.first + static_cast<int64_t>(i) - mesh_.patches[pt].start_face);
      for (size_t f = 0; f < p_.inputs.size(); ++f) {
        const RowLayout::Input& l = layout_.in[f];
        const auto k = static_cast<size_t>(l.k);
        const PatchValues& pv = p_.inputs[f].patches[pt];
        double* other = &other_[f][i * k];
        const double* own = ro + l.phi;
        switch (pv.rule) {
          case PatchValues::none:
            skip_[i * p_.inputs.size() + f] = 1;
            continue;
          case PatchValues::given:
            std::copy_n(&pv.values[local * k], k, phi);
            break;
          case PatchValues::owner:
            std::copy_n(own, k, phi);
            break;
          case PatchValues::reflect:
            grad::reflect(sf_[i], own, phi);
            break;
          case PatchValues::zero:
            std::fill_n(phi, k, 0.0);
            break;
          case PatchValues::neighbour: {
            const double* nv = &p_.inputs[f].halo_values[pt][local * k];
            const double w = grad::owner_weight(sf_[i], cf_[i], centre(ro), p_.halo_centres[pt][local]);
            grad::interpolate_coupled(w, own, nv, l.k, tmp);
            std::copy_n(nv, k, other);
            grad::face_flux(sf_[i], tmp, l.k, &per_face_[f][i * 3 * k]);
            continue;
          }
        }
        std::copy_n(phi, k, other);
        grad::face_flux(sf_[i], phi, l.k, &per_face_[f][i * 3 * k]);
      }
    }
  }

  static void widen(double* row, const RowLayout::Input& l, const double* v) {
    for (int c = 0; c < l.k; ++c) {
      row[l.max + static_cast<size_t>(c)] = std::max(row[l.max + static_cast<size_t>(c)], v[c]);
      row[l.min + static_cast<size_t>(c)] = std::min(row[l.min + static_cast<size_t>(c)], v[c]);
    }
  }

  // Pass 1, this thread, face order: the sums and the limiter's min/max.
  void add(const FaceChunk& c, size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) {
      double* ro = table_->row(c.own[i]);
      double* rn = i < c.n_internal ? table_->row(c.nei[i]) : nullptr;
      for (size_t f = 0; f < p_.inputs.size(); ++f) {
        if (!rn && skip_[i * p_.inputs.size() + f]) continue;
        const RowLayout::Input& l = layout_.in[f];
        const size_t n = 3 * static_cast<size_t>(l.k);
        const double* flux = &per_face_[f][i * n];
        for (size_t j = 0; j < n; ++j) ro[l.sum + j] += flux[j];
        if (rn) {
          for (size_t j = 0; j < n; ++j) rn[l.sum + j] -= flux[j];
          if (!l.limiter.empty()) {
            widen(ro, l, rn + l.phi);
            widen(rn, l, ro + l.phi);
          }
        } else if (!l.limiter.empty()) {
          widen(ro, l, &other_[f][i * static_cast<size_t>(l.k)]);
        }
      }
    }
  }

  // The cell's gradient (the sum over its volume) into g (3k doubles).
  static void gradient_of(const double* row, const RowLayout::Input& l, double* g) {
    const double v = row[RowLayout::kVolume];
    for (size_t j = 0; j < 3 * static_cast<size_t>(l.k); ++j) g[j] = row[l.sum + j] / v;
  }

  // Pass 2, any thread: (Cf - C) . g of the owner (and the neighbour) per component.
  void extrapolations(const FaceChunk& c, size_t b, size_t e) {
    double g[9];
    for (size_t i = b; i < e; ++i) {
      geometry(c, i);
      const double* ro = table_->row(c.own[i]);
      const double* rn = i < c.n_internal ? table_->row(c.nei[i]) : nullptr;
      for (size_t f = 0; f < p_.inputs.size(); ++f) {
        const RowLayout::Input& l = layout_.in[f];
        if (l.limiter.empty() || (!rn && p_.inputs[f].patches[patch_[i]].rule == PatchValues::none)) continue;
        double* out = &per_face_[f][i * 3 * static_cast<size_t>(l.k)];
        gradient_of(ro, l, g);
        grad::extrapolate(cf_[i] - centre(ro), g, l.k, out);
        if (!rn) continue;
        gradient_of(rn, l, g);
        grad::extrapolate(cf_[i] - centre(rn), g, l.k, out + l.k);
      }
    }
  }

  void limit_cell(double* row, const RowLayout::Input& l, const GradInput& in, const double* extrapolated) {
    for (size_t s = 0; s < l.limiter.size(); ++s)
      for (size_t c = 0; c < static_cast<size_t>(l.k); ++c) {
        double max_delta, min_delta;
        grad::limiter_bounds(in.limiter_k[s], row[l.max + c], row[l.min + c], row[l.phi + c], max_delta, min_delta);
        grad::limit_face(row[l.limiter[s] + c], max_delta, min_delta, extrapolated[c]);
      }
  }

  // Pass 2, this thread, face order: the limiters (a minimum: the order does not matter, but
  // one thread writes them all).
  void limit(const FaceChunk& c, size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) {
      double* ro = table_->row(c.own[i]);
      double* rn = i < c.n_internal ? table_->row(c.nei[i]) : nullptr;
      for (size_t f = 0; f < p_.inputs.size(); ++f) {
        const RowLayout::Input& l = layout_.in[f];
        if (l.limiter.empty() || (!rn && p_.inputs[f].patches[patch_[i]].rule == PatchValues::none)) continue;
        const double* ex = &per_face_[f][i * 3 * static_cast<size_t>(l.k)];
        limit_cell(ro, l, p_.inputs[f], ex);
        if (rn) limit_cell(rn, l, p_.inputs[f], ex + l.k);
      }
    }
  }

  // Cells in order: the (limited) gradients and what each output makes of them.
  void output() {
    constexpr size_t kCells = 1 << 13;
    std::vector<std::vector<double>> buf(p_.outputs.size());
    double g[9];
    auto flush = [&] {
      for (size_t o = 0; o < p_.outputs.size(); ++o) {
        p_.outputs[o].out->append(buf[o].data(), buf[o].size() * sizeof(double));
        buf[o].clear();
      }
    };
    for (int64_t cell = 0; cell < mesh_.n_cells; ++cell) {
      table_->touch(cell);
      const double* row = table_->row(cell);
      for (size_t o = 0; o < p_.outputs.size(); ++o) {
        const GradOutputSpec& spec = p_.outputs[o];
        const RowLayout::Input& l = layout_.in[spec.input];
        gradient_of(row, l, g);
        if (spec.limiter >= 0) {
          const double* lim = row + l.limiter[static_cast<size_t>(spec.limiter)];
          for (int i = 0; i < 3; ++i)
            for (int j = 0; j < l.k; ++j) g[i * l.k + j] *= lim[j];
        }
        switch (spec.result) {
          case GradResult::gradient:
            buf[o].insert(buf[o].end(), g, g + 3 * l.k);
            break;
          case GradResult::q_criterion:
            buf[o].push_back(grad::q_criterion(g));
            break;
          case GradResult::vorticity: {
            double w[3];
            grad::vorticity(g, w);
            buf[o].insert(buf[o].end(), w, w + 3);
            break;
          }
        }
      }
      if ((cell + 1) % static_cast<int64_t>(kCells) == 0) flush();
    }
    flush();
  }

  const GradPass& p_;
  const MeshInfo& mesh_;
  RowLayout layout_;
  ParallelFor team_;
  const std::function<void(double)>& progress_;
  std::unique_ptr<PointStore> points_;
  std::unique_ptr<CellTable> table_;
  bool limited_ = false;
  std::vector<size_t> patch_of_;  // patch indices by start face
  size_t cursor_ = 0;
  std::vector<size_t> patch_;  // per face of the chunk: its patch (boundary faces)
  std::vector<glm::dvec3> sf_, cf_;
  std::vector<std::vector<double>> per_face_, other_;  // per input
  std::vector<uint8_t> skip_;                          // [face * inputs + input]: no value (empty patch)
};

}  // namespace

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

void run_grad_pass(const GradPass& pass, const std::function<void(double)>& progress) {
  if (pass.mesh->n_cells == 0) return;
  Passes(pass, progress).run();
}

}  // namespace cfdtiles::foam

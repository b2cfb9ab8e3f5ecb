// Derivation: the per-piece state (centres and volumes, the cells across processor patches) and
// the order of the work; the arithmetic is in grad_pass.cpp.
#include <algorithm>
#include <stdexcept>
#include <thread>

#include "cfdtiles/foam/derive.hpp"
#include "centres.hpp"
#include "grad_pass.hpp"
#include "mesh_files.hpp"
#include "patch_values.hpp"
#include "point_store.hpp"

namespace cfdtiles::foam {
namespace {

constexpr size_t kChunk = 1 << 16;

bool is_processor(const Patch& p) { return p.type == "processor"; }

// (cell, patch, face) of every face of the processor patches, by cell: what the neighbouring
// pieces need from this one, picked from streams in cell order.
struct Picks {
  struct Pick {
    int64_t cell;
    uint32_t patch;
    uint32_t face;
  };
  std::vector<Pick> list;
  size_t next = 0;
  // Calls fn(pick, index in the chunk) for the picks among cells [first, first + n).
  template <class Fn>
  void take(int64_t first, size_t n, Fn&& fn) {
    while (next < list.size() && list[next].cell < first + static_cast<int64_t>(n)) {
      fn(list[next], static_cast<size_t>(list[next].cell - first));
      ++next;
    }
  }
};

}  // namespace

struct Derivation::Impl {
  struct Input {
    std::string field;
    int k = 0;  // components; known at the first compute()
    std::vector<double> limiter_k;
  };
  struct PieceState {
    std::unique_ptr<TempFile> geometry;  // centres and volumes (cells * 4 doubles)
    bool geometry_complete = false;      // written whole (prepare(), or a first open() read to its end)
    bool exports_ready = false;          // picks and export_centres computed (a pass over the mesh)
    bool openable = false;               // wanted by the last prepare()
    Picks picks;
    std::vector<std::vector<glm::dvec3>> export_centres;                // [patch][face]
    std::vector<std::vector<std::vector<double>>> export_values;        // [input][patch][face * k]
    std::vector<std::pair<size_t, size_t>> partner;                     // [patch]: (piece, patch) across it
  };

  const Case& c;
  std::vector<DeriveRequest> requests;
  DeriveOptions opt;
  std::vector<Input> inputs;
  std::vector<std::pair<size_t, int>> request_input;  // [request]: (input, limiter index or -1)
  mutable std::vector<PieceState> pieces;
  std::string prepared_time;

  Impl(const Case& cs, std::vector<DeriveRequest> r) : c(cs), requests(std::move(r)) {
    for (const DeriveRequest& q : requests) {
      auto it = std::find_if(inputs.begin(), inputs.end(), [&](const Input& in) { return in.field == q.field; });
      if (it == inputs.end()) it = inputs.insert(inputs.end(), Input{q.field, 0, {}});
      int limiter = -1;
      if (q.scheme.limited) {
        auto k = std::find(it->limiter_k.begin(), it->limiter_k.end(), q.scheme.k);
        if (k == it->limiter_k.end()) k = it->limiter_k.insert(it->limiter_k.end(), q.scheme.k);
        limiter = static_cast<int>(k - it->limiter_k.begin());
      }
      request_input.emplace_back(static_cast<size_t>(it - inputs.begin()), limiter);
    }
    pieces.resize(c.piece_count());
    for (size_t i = 0; i < c.piece_count(); ++i) find_partners(i);
  }

  // The patch across each processor patch of piece i: in the neighbour's piece, the processor
  // patch back to i (faces in the same order on both sides).
  void find_partners(size_t i) {
    const auto& patches = c.piece(i).mesh().patches;
    PieceState& ps = pieces[i];
    ps.partner.assign(patches.size(), {SIZE_MAX, SIZE_MAX});
    for (size_t p = 0; p < patches.size(); ++p) {
      if (!is_processor(patches[p])) continue;
      const std::string where = c.piece(i).root().string() + ": processor patch '" + patches[p].name + "'";
      if (patches[p].neighbour_processor < 0) throw FoamError(where + " has no neighbProcNo");
      const auto j = static_cast<size_t>(patches[p].neighbour_processor);
      if (j >= c.piece_count()) throw FoamError(where + " names processor " + std::to_string(j) + ", which is not there");
      const auto& theirs = c.piece(j).mesh().patches;
      const std::string mirror = "procBoundary" + std::to_string(j) + "to" + std::to_string(i);
      size_t found = SIZE_MAX, candidates = 0;
      for (size_t q = 0; q < theirs.size(); ++q) {
        if (!is_processor(theirs[q]) || theirs[q].neighbour_processor != static_cast<int>(i)) continue;
        ++candidates;
        if (found == SIZE_MAX || theirs[q].name == mirror) found = q;
      }
      if (found == SIZE_MAX || (candidates > 1 && theirs[found].name != mirror))
        throw FoamError(where + ": no single processor patch back to processor " + std::to_string(i) + " in " +
                        c.piece(j).root().string());
      if (theirs[found].n_faces != patches[p].n_faces)
        throw FoamError(where + " has " + std::to_string(patches[p].n_faces) + " faces, its partner '" +
                        theirs[found].name + "' in " + c.piece(j).root().string() + " " +
                        std::to_string(theirs[found].n_faces));
      ps.partner[p] = {j, found};
    }
  }

  // The owners of the processor patches' faces (read from the owner file's boundary part).
  void read_picks(size_t i) {
    const Piece& piece = c.piece(i);
    const MeshInfo& m = piece.mesh();
    PieceState& ps = pieces[i];
    std::vector<size_t> order;
    for (size_t p = 0; p < m.patches.size(); ++p)
      if (is_processor(m.patches[p]) && m.patches[p].n_faces > 0) order.push_back(p);
    ps.export_centres.assign(m.patches.size(), {});
    if (order.empty()) return;
    std::sort(order.begin(), order.end(),
              [&](size_t a, size_t b) { return m.patches[a].start_face < m.patches[b].start_face; });
    ListFile owner(find_file(piece.root() / "constant" / "polyMesh", "owner"), Elem::label, {"labelList"}, "owner");
    int64_t at = 0;
    std::vector<int64_t> cells;
    for (size_t p : order) {
      const Patch& pt = m.patches[p];
      if (pt.start_face < at) throw FoamError(piece.root().string() + ": processor patches overlap");
      owner.list().skip(static_cast<size_t>(pt.start_face - at));
      cells.resize(static_cast<size_t>(pt.n_faces));
      owner.list().read_labels(cells.data(), cells.size(), 0, m.n_cells);
      at = pt.start_face + pt.n_faces;
      for (size_t f = 0; f < cells.size(); ++f)
        ps.picks.list.push_back({cells[f], static_cast<uint32_t>(p), static_cast<uint32_t>(f)});
      ps.export_centres[p].resize(cells.size());
    }
    std::sort(ps.picks.list.begin(), ps.picks.list.end(),
              [](const Picks::Pick& a, const Picks::Pick& b) { return a.cell < b.cell; });
  }

  // The processor patches' cell centres of piece i; with `keep` (a piece to be opened) its
  // centres and volumes into its geometry file too.
  void geometry(size_t i, bool keep, const std::function<void(int64_t)>& progress, int64_t& done) {
    const Piece& piece = c.piece(i);
    PieceState& ps = pieces[i];
    read_picks(i);
    if (keep) ps.geometry = std::make_unique<TempFile>(opt.temp_dir);
    ReadOptions ro;
    ro.memory_budget = opt.memory_budget;
    ro.threads = opt.threads;
    ro.temp_dir = opt.temp_dir;
    auto stream = piece.centres(ro);
    std::vector<glm::dvec3> centres;
    std::vector<double> rows;
    ps.picks.next = 0;
    int64_t first = 0;
    while (stream->next(centres, kChunk)) {
      const auto& vol = stream->volumes();
      if (vol.size() != centres.size()) throw FoamError(piece.root().string() + ": no cell volumes from the centre stream");
      rows.resize(4 * centres.size());
      for (size_t k = 0; k < centres.size(); ++k) {
        rows[4 * k] = centres[k].x;
        rows[4 * k + 1] = centres[k].y;
        rows[4 * k + 2] = centres[k].z;
        rows[4 * k + 3] = vol[k];
      }
      if (keep) ps.geometry->append(rows.data(), rows.size() * sizeof(double));
      ps.picks.take(first, centres.size(),
                    [&](const Picks::Pick& p, size_t k) { ps.export_centres[p.patch][p.face] = centres[k]; });
      first += static_cast<int64_t>(centres.size());
      if (progress) progress(done + first);
    }
    if (first != piece.mesh().n_cells)
      throw FoamError(piece.root().string() + ": " + std::to_string(first) + " centres for " +
                      std::to_string(piece.mesh().n_cells) + " cells");
    ps.geometry_complete = keep;
    ps.exports_ready = true;
    done += first;
  }

  // The wanted pieces (every piece for nullopt), ascending, each once.
  std::vector<size_t> wanted_list(const PieceSelection& wanted) const {
    std::vector<size_t> out;
    if (!wanted) {
      for (size_t i = 0; i < pieces.size(); ++i) out.push_back(i);
      return out;
    }
    out = *wanted;
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    if (!out.empty() && out.back() >= pieces.size())
      throw std::out_of_range("derived quantities: piece " + std::to_string(out.back()) + " wanted of a case of " +
                              std::to_string(pieces.size()) + " pieces");
    return out;
  }

  // The pieces across the processor patches of `want` (ascending): their cells are the halo.
  std::vector<size_t> across(const std::vector<size_t>& want) const {
    std::vector<size_t> out;
    for (size_t i : want)
      for (const auto& [j, patch] : pieces[i].partner)
        if (j != SIZE_MAX) out.push_back(j);
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
  }

  // The pieces whose mesh prepare(want) passes over: `want` and those across, less those
  // passed over before.
  std::vector<size_t> passes(const std::vector<size_t>& want) const {
    if (!c.decomposed()) return {};
    std::vector<size_t> all = across(want), out;
    all.insert(all.end(), want.begin(), want.end());
    std::sort(all.begin(), all.end());
    all.erase(std::unique(all.begin(), all.end()), all.end());
    for (size_t i : all)
      if (!pieces[i].exports_ready) out.push_back(i);
    return out;
  }

  // The values of every input at the processor patches' cells of piece i, at `time`.
  void export_values(size_t i, const std::string& time) {
    const Piece& piece = c.piece(i);
    PieceState& ps = pieces[i];
    ps.export_values.assign(inputs.size(), {});
    if (ps.picks.list.empty()) return;
    std::vector<double> values;
    for (size_t f = 0; f < inputs.size(); ++f) {
      const auto k = static_cast<size_t>(inputs[f].k);
      auto& out = ps.export_values[f];
      out.resize(piece.mesh().patches.size());
      for (size_t p = 0; p < out.size(); ++p) out[p].resize(ps.export_centres[p].size() * k);
      auto stream = piece.field(time, inputs[f].field);
      ps.picks.next = 0;
      while (stream->next(values, kChunk)) {
        const int64_t first = stream->first_cell();
        ps.picks.take(first, values.size() / k, [&](const Picks::Pick& p, size_t at) {
          std::copy_n(&values[at * k], k, &out[p.patch][p.face * k]);
        });
      }
    }
  }

  // Every input's class at `time` (scalar or vector cell field, the same in every piece).
  void check_inputs(const std::string& time) {
    for (Input& in : inputs) {
      for (size_t i = 0; i < c.piece_count(); ++i) {
        const auto fields = c.piece(i).fields(time);
        auto it = std::find_if(fields.begin(), fields.end(), [&](const FieldInfo& f) { return f.name == in.field; });
        const std::string where = (c.piece(i).root() / time / in.field).string();
        if (it == fields.end()) throw FoamError(where + ": no field '" + in.field + "' at time " + time);
        if (!it->readable()) throw FoamError(where + ": cannot be read: " + it->unreadable);
        if (it->cls != "volScalarField" && it->cls != "volVectorField")
          throw FoamError(where + ": a " + it->cls + "; gradients are computed of volScalarField and volVectorField");
        if (in.k != 0 && in.k != it->components)
          throw FoamError(where + ": a " + it->cls + " here, with another class at the first time");
        in.k = it->components;
      }
    }
    for (size_t r = 0; r < requests.size(); ++r)
      if (requests[r].result != GradResult::gradient && inputs[request_input[r].first].k != 3)
        throw FoamError((c.piece(0).root() / time / requests[r].field).string() +
                        ": Q and vorticity are made from a velocity (volVectorField)");
  }

  // The gradient passes of piece i at `time`: their description (the rows' sources, the
  // inputs with their boundary values, the outputs).
  GradPass describe(size_t i, const std::string& time, const DeriveOptions& o) const {
    const Piece& piece = c.piece(i);
    const PieceState& ps = pieces[i];
    GradPass gp;
    gp.mesh_dir = piece.root() / "constant" / "polyMesh";
    gp.mesh = &piece.mesh();
    gp.geometry = ps.geometry && ps.geometry_complete ? ps.geometry.get() : nullptr;
    gp.memory_budget = o.memory_budget;
    gp.threads = o.threads;
    gp.temp_dir = o.temp_dir;
    gp.strategy = o.strategy;
    const auto& patches = piece.mesh().patches;
    gp.halo_centres.resize(patches.size());
    for (size_t p = 0; p < patches.size(); ++p)
      if (ps.partner[p].first != SIZE_MAX)
        gp.halo_centres[p] = pieces[ps.partner[p].first].export_centres[ps.partner[p].second];
    for (size_t f = 0; f < inputs.size(); ++f) {
      GradInput in;
      in.components = inputs[f].k;
      in.file = find_file(piece.root() / time, inputs[f].field);
      in.patches = read_patch_values(in.file, piece.mesh(), in.components);
      in.limiter_k = inputs[f].limiter_k;
      in.halo_values.resize(patches.size());
      for (size_t p = 0; p < patches.size(); ++p) {
        if (ps.partner[p].first == SIZE_MAX) continue;
        in.halo_values[p] = in.patches[p].values.empty()
                                ? pieces[ps.partner[p].first].export_values.at(f)[ps.partner[p].second]
                                : std::move(in.patches[p].values);
      }
      gp.inputs.push_back(std::move(in));
    }
    for (size_t r = 0; r < requests.size(); ++r)
      gp.outputs.push_back({request_input[r].first, request_input[r].second, requests[r].result});
    return gp;
  }
};

namespace {

// A piece's cells from its gradient passes; the centres from a centre stream (copied to the
// piece's geometry file when asked) or from that file. The centre stream hands its internal
// faces' geometry on to the gradient window (shared_faces.hpp).
class Cells : public DerivedCells {
 public:
  Cells(GradPass pass, const DeriveOptions& o, TempFile* keep) {
    if (!pass.geometry) {
      ReadOptions ro;
      ro.memory_budget = o.memory_budget / 2;
      ro.threads = o.threads;
      ro.temp_dir = o.temp_dir;
      pass.memory_budget = o.memory_budget - ro.memory_budget;
      shared_ = std::make_unique<SharedFaces>(o.temp_dir);
      centres_ = make_centre_stream(pass.mesh_dir, *pass.mesh, ro, shared_.get());
      pass.centres = centres_.get();
      pass.shared_faces = shared_.get();
      pass.keep_geometry = keep;
    }
    cells_ = std::make_unique<GradCells>(std::move(pass));
  }
  bool next() override { return cells_->next(chunk_); }
  int64_t first_cell() const override { return chunk_.first; }
  const std::vector<glm::dvec3>& centres() const override { return chunk_.centres; }
  const std::vector<double>& volumes() const override { return chunk_.volumes; }
  const std::vector<double>& values(size_t request) const override { return chunk_.values.at(request); }

 private:
  std::unique_ptr<SharedFaces> shared_;  // outlives both of its ends
  std::unique_ptr<CentreStream> centres_;
  std::unique_ptr<GradCells> cells_;
  GradChunk chunk_;
};

}  // namespace

Derivation::Derivation(const Case& c, std::vector<DeriveRequest> requests)
    : impl_(std::make_unique<Impl>(c, std::move(requests))) {}
Derivation::~Derivation() = default;

std::vector<size_t> Derivation::prepare_pieces(const PieceSelection& wanted) const {
  return impl_->passes(impl_->wanted_list(wanted));
}

int64_t Derivation::prepare_work(const PieceSelection& wanted) const {
  int64_t cells = 0;
  for (size_t i : prepare_pieces(wanted)) cells += impl_->c.piece(i).mesh().n_cells;
  return cells;
}

void Derivation::prepare(const std::string& time, const DeriveOptions& opt, const std::function<void(int64_t)>& progress,
                         const PieceSelection& wanted) {
  Impl& d = *impl_;
  d.opt = opt;
  if (d.opt.threads == 0) d.opt.threads = std::max(1u, std::thread::hardware_concurrency());
  const std::vector<size_t> want = d.wanted_list(wanted);
  for (auto& ps : d.pieces) ps.openable = false;
  // Every piece's fields, also where this call opens none: each process of a distributed
  // build then refuses a bad case with the same message.
  d.check_inputs(time);
  d.prepared_time = time;
  if (d.c.decomposed()) {
    std::vector<bool> keep(d.pieces.size(), false);
    for (size_t i : want) keep[i] = true;
    int64_t done = 0;
    for (size_t i : d.passes(want)) d.geometry(i, keep[i], progress, done);
    for (size_t i : d.across(want)) d.export_values(i, time);
  }
  for (size_t i : want) d.pieces[i].openable = true;
}

std::unique_ptr<DerivedCells> Derivation::open(size_t piece, const std::string& time, const DeriveOptions& opt) const {
  Impl& d = *impl_;
  if (d.prepared_time != time) throw FoamError("derived quantities of time " + time + " opened before that time was prepared");
  if (piece >= d.pieces.size() || !d.pieces[piece].openable)
    throw std::logic_error("derived quantities of piece " + std::to_string(piece) + " at time " + time +
                           " opened, but prepare() was not given that piece (its halo is not computed)");
  DeriveOptions o = opt;
  if (o.threads == 0) o.threads = std::max(1u, std::thread::hardware_concurrency());
  Impl::PieceState& ps = d.pieces[piece];
  TempFile* keep = nullptr;
  if (!ps.geometry_complete && o.keep_geometry) {
    ps.geometry = std::make_unique<TempFile>(o.temp_dir);
    keep = ps.geometry.get();
  }
  auto cells = std::make_unique<Cells>(d.describe(piece, time, o), o, keep);
  // The copy is complete once this first stream has been read to its end; a later time reads it.
  if (keep) ps.geometry_complete = true;
  return cells;
}

size_t Derivation::request_count() const { return impl_->requests.size(); }

int Derivation::components(size_t request) const {
  const auto& [input, limiter] = impl_->request_input.at(request);
  return result_components(impl_->requests[request].result, impl_->inputs[input].k);
}

}  // namespace cfdtiles::foam

#include "grad_io.hpp"

#include <algorithm>
#include <string>

#include "fields.hpp"
#include "grad_strategies.hpp"

namespace cfdtiles::foam {

FaceChunks::FaceChunks(const std::filesystem::path& mesh_dir, const MeshInfo& mesh, int64_t first, int64_t last)
    : mesh_(mesh),
      faces_(find_file(mesh_dir, "faces"), mesh.n_points),
      owner_(find_file(mesh_dir, "owner"), Elem::label, {"labelList"}, "owner"),
      neighbour_(find_file(mesh_dir, "neighbour"), Elem::label, {"labelList"}, "neighbour"),
      done_(first),
      last_(last) {
  if (faces_.size() != mesh.n_faces || owner_.list().size() != mesh.n_faces ||
      neighbour_.list().size() != mesh.n_internal_faces)
    throw FoamError(mesh_dir.string() + ": the polyMesh files changed while reading");
  faces_.skip(first);
  owner_.list().skip(static_cast<size_t>(first));
  neighbour_.list().skip(static_cast<size_t>(std::min(first, mesh.n_internal_faces)));
}

bool FaceChunks::next(FaceChunk& c) {
  c.first = done_;
  const auto want = static_cast<size_t>(std::min<int64_t>(static_cast<int64_t>(kFaceChunk), last_ - done_));
  c.n = want == 0 ? 0 : faces_.next(want, c.offsets, c.labels);
  if (c.n == 0) {
    if (last_ == mesh_.n_faces) {
      faces_.next(1, c.offsets, c.labels);  // the closing checks
      owner_.list().finish();
      neighbour_.list().finish();
    }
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

RowSource::RowSource(const GradPass& p, const RowLayout& layout) : p_(p), layout_(layout) {
  for (const GradInput& g : p.inputs) streams_.push_back(open_field(g.file, p.mesh->n_cells));
  values_.resize(streams_.size());
}

void RowSource::geometry(size_t n) {
  geo_.resize(4 * n);
  if (p_.geometry) {
    p_.geometry->read_at(static_cast<uint64_t>(done_) * 4 * sizeof(double), geo_.data(), n * 4 * sizeof(double));
    return;
  }
  for (size_t i = 0; i < n; ++i) {
    if (centre_pos_ == centres_.size()) {
      centre_pos_ = 0;
      if (!p_.centres->next(centres_, std::max<size_t>(n - i, 1 << 14)) || p_.centres->volumes().size() != centres_.size())
        throw FoamError(p_.mesh_dir.string() + ": the centre stream ended before cell " + std::to_string(done_ + static_cast<int64_t>(i)) +
                        " or gave no volumes");
      volumes_ = p_.centres->volumes();
    }
    const glm::dvec3& c = centres_[centre_pos_];
    geo_[4 * i] = c.x;
    geo_[4 * i + 1] = c.y;
    geo_[4 * i + 2] = c.z;
    geo_[4 * i + 3] = volumes_[centre_pos_++];
  }
  if (p_.keep_geometry) p_.keep_geometry->append(geo_.data(), geo_.size() * sizeof(double));
}

void RowSource::next(size_t n, double* rows) {
  if (done_ + static_cast<int64_t>(n) > p_.mesh->n_cells) throw FoamError("gradient pass: rows past the last cell");
  geometry(n);
  for (size_t f = 0; f < streams_.size(); ++f) {
    const auto k = static_cast<size_t>(layout_.in[f].k);
    if (!streams_[f]->next(values_[f], n) || values_[f].size() != n * k)
      throw FoamError(p_.inputs[f].file.string() + ": field ends before cell " + std::to_string(done_ + static_cast<int64_t>(n)));
  }
  std::vector<const double*> v(streams_.size());
  for (size_t i = 0; i < n; ++i) {
    for (size_t f = 0; f < streams_.size(); ++f) v[f] = &values_[f][i * static_cast<size_t>(layout_.in[f].k)];
    layout_.init(rows + i * layout_.size, &geo_[4 * i], v);
  }
  done_ += static_cast<int64_t>(n);
}

void RowSource::finish() {
  std::vector<double> more;
  for (size_t f = 0; f < streams_.size(); ++f)
    if (streams_[f]->next(more, 1))
      throw FoamError(p_.inputs[f].file.string() + ": more values than the " + std::to_string(p_.mesh->n_cells) + " cells");
}

PatchCursor::PatchCursor(const MeshInfo& mesh) : mesh_(mesh) {
  for (size_t i = 0; i < mesh.patches.size(); ++i) by_start_.push_back(i);
  std::sort(by_start_.begin(), by_start_.end(),
            [&](size_t a, size_t b) { return mesh.patches[a].start_face < mesh.patches[b].start_face; });
}

std::pair<size_t, size_t> PatchCursor::at(int64_t face, const std::filesystem::path& where) {
  while (cursor_ < by_start_.size()) {
    const Patch& pt = mesh_.patches[by_start_[cursor_]];
    if (face >= pt.start_face && face < pt.start_face + pt.n_faces)
      return {by_start_[cursor_], static_cast<size_t>(face - pt.start_face)};
    if (face < pt.start_face) break;
    ++cursor_;
  }
  throw FoamError(where.string() + ": boundary face " + std::to_string(face) + " lies in no patch");
}

}  // namespace cfdtiles::foam

namespace cfdtiles::foam {

FaceOrder scan_face_order(const GradPass& p) {
  FaceOrder o;
  const MeshInfo& m = *p.mesh;
  ListFile owner(find_file(p.mesh_dir, "owner"), Elem::label, {"labelList"}, "owner");
  ListFile neighbour(find_file(p.mesh_dir, "neighbour"), Elem::label, {"labelList"}, "neighbour");
  std::vector<int64_t> own(kFaceChunk), nei(kFaceChunk);
  int64_t last = 0, top = 0;
  for (int64_t done = 0; done < m.n_internal_faces;) {
    const auto n = static_cast<size_t>(std::min<int64_t>(static_cast<int64_t>(kFaceChunk), m.n_internal_faces - done));
    owner.list().read_labels(own.data(), n, 0, m.n_cells);
    neighbour.list().read_labels(nei.data(), n, 0, m.n_cells);
    for (size_t i = 0; i < n; ++i) {
      if (own[i] < last || nei[i] <= own[i]) {
        o.upper_triangular = false;
        return o;
      }
      last = own[i];
      top = std::max(top, nei[i]);
      o.span = std::max(o.span, top - own[i]);
    }
    done += static_cast<int64_t>(n);
  }
  return o;
}

uint64_t row_memory(const GradPass& p, uint64_t point_bytes) {
  // Read buffers, chunk arrays and output chunks of the passes.
  constexpr uint64_t kPassReserve = 24ull << 20;
  const uint64_t fixed = point_bytes + kPassReserve;
  return fixed < p.memory_budget * 3 / 4 ? p.memory_budget - fixed : p.memory_budget / 4;
}

}  // namespace cfdtiles::foam

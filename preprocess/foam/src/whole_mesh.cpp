// Case::whole_mesh(): the counts of the mesh a decomposed case holds, without reconstructing it.
#include <algorithm>
#include <array>
#include <cstring>

#include "cfdtiles/foam/case.hpp"
#include "mesh_files.hpp"

namespace cfdtiles::foam {
namespace {

using Coord = std::array<uint64_t, 3>;  // a point's coordinates, bit for bit

// Labels of the points on the piece's processor patch faces, sorted, each once.
std::vector<int64_t> processor_points(const Piece& piece) {
  const MeshInfo& m = piece.mesh();
  std::vector<const Patch*> procs;
  for (const Patch& p : m.patches)
    if (p.type == "processor" && p.n_faces > 0) procs.push_back(&p);
  std::sort(procs.begin(), procs.end(), [](const Patch* a, const Patch* b) { return a->start_face < b->start_face; });
  std::vector<int64_t> labels, offsets, chunk;
  if (procs.empty()) return labels;
  FaceReader faces(find_file(piece.root() / "constant" / "polyMesh", "faces"), m.n_points);
  for (const Patch* p : procs) {
    if (faces.done() > p->start_face) throw FoamError(piece.root().string() + ": processor patches overlap");
    faces.skip(p->start_face - faces.done());
    for (int64_t left = p->n_faces; left > 0;) {
      const size_t n = faces.next(static_cast<size_t>(std::min<int64_t>(left, 1 << 14)), offsets, chunk);
      if (n == 0) throw FoamError(piece.root().string() + ": faces file ended inside patch '" + p->name + "'");
      labels.insert(labels.end(), chunk.begin(), chunk.begin() + offsets[n]);
      left -= static_cast<int64_t>(n);
    }
  }
  std::sort(labels.begin(), labels.end());
  labels.erase(std::unique(labels.begin(), labels.end()), labels.end());
  return labels;
}

// The coordinates of the sorted `labels`, streamed from the points file.
std::vector<Coord> coordinates(const Piece& piece, const std::vector<int64_t>& labels) {
  std::vector<Coord> out;
  if (labels.empty()) return out;
  ListFile f(find_file(piece.root() / "constant" / "polyMesh", "points"), Elem::vector, {"vectorField"}, "points");
  std::vector<double> chunk(3 * (1 << 14));
  size_t next = 0;
  for (int64_t first = 0; f.list().remaining() > 0 && next < labels.size();) {
    const auto n = static_cast<size_t>(std::min<int64_t>(f.list().remaining(), 1 << 14));
    f.list().read_scalars(chunk.data(), n);
    for (; next < labels.size() && labels[next] < first + static_cast<int64_t>(n); ++next) {
      Coord c;
      std::memcpy(c.data(), &chunk[3 * static_cast<size_t>(labels[next] - first)], sizeof c);
      out.push_back(c);
    }
    first += static_cast<int64_t>(n);
  }
  return out;
}

bool all_have_addressing(const Case& c) {
  for (size_t i = 0; i < c.piece_count(); ++i)
    if (!try_find_file(c.piece(i).root() / "constant" / "polyMesh", "pointProcAddressing")) return false;
  return true;
}

int64_t addressed_points(const Case& c) {
  int64_t top = 0;
  std::vector<int64_t> chunk(1 << 16);
  for (size_t i = 0; i < c.piece_count(); ++i) {
    ListFile f(find_file(c.piece(i).root() / "constant" / "polyMesh", "pointProcAddressing"), Elem::label,
               {"labelList"}, "pointProcAddressing");
    if (f.list().size() != c.piece(i).mesh().n_points)
      throw FoamError(c.piece(i).root().string() + ": pointProcAddressing has " + std::to_string(f.list().size()) +
                      " labels for " + std::to_string(c.piece(i).mesh().n_points) + " points");
    while (f.list().remaining() > 0) {
      const auto n = static_cast<size_t>(std::min<int64_t>(f.list().remaining(), static_cast<int64_t>(chunk.size())));
      f.list().read_labels(chunk.data(), n, 0, INT64_MAX);
      for (size_t k = 0; k < n; ++k) top = std::max(top, chunk[k] + 1);
    }
    f.list().finish();
  }
  return top;
}

}  // namespace

Case::WholeMesh Case::whole_mesh() const {
  WholeMesh w;
  w.mesh = mesh_totals();
  if (piece_count() == 1) return w;
  std::vector<Patch> kept;
  for (const Patch& p : w.mesh.patches)
    if (p.type != "processor") kept.push_back(p);
  int64_t processor_faces = 0;
  for (size_t i = 0; i < piece_count(); ++i)
    for (const Patch& p : piece(i).mesh().patches)
      if (p.type == "processor") {
        ++w.processor_patches;
        processor_faces += p.n_faces;
      }
  w.mesh.patches = std::move(kept);
  w.shared_faces = processor_faces / 2;
  w.mesh.n_faces -= w.shared_faces;
  w.mesh.n_internal_faces += w.shared_faces;
  if (all_have_addressing(*this)) {
    w.mesh.n_points = addressed_points(*this);
    w.shared_points_from = "pointProcAddressing";
    return w;
  }
  std::vector<Coord> all;
  int64_t counted = 0;  // processor patch points as the pieces count them
  for (size_t i = 0; i < piece_count(); ++i) {
    const auto labels = processor_points(piece(i));
    counted += static_cast<int64_t>(labels.size());
    auto coords = coordinates(piece(i), labels);
    all.insert(all.end(), coords.begin(), coords.end());
  }
  std::sort(all.begin(), all.end());
  all.erase(std::unique(all.begin(), all.end()), all.end());
  w.mesh.n_points -= counted - static_cast<int64_t>(all.size());
  w.shared_points_from = "processor patches";
  return w;
}

}  // namespace cfdtiles::foam

#include "piece.hpp"

#include <algorithm>
#include <glm/common.hpp>
#include <limits>

#include "centres.hpp"
#include "fields.hpp"
#include "mesh_files.hpp"
#include "point_store.hpp"

namespace cfdtiles::foam {
namespace {

// Faces of the selected patches, streamed from the faces file with the points in a store.
class PatchFaceStreamImpl : public PatchFaceStream {
 public:
  PatchFaceStreamImpl(const std::filesystem::path& mesh_dir, const MeshInfo& mesh, std::vector<size_t> patches)
      : mesh_(mesh), faces_(find_file(mesh_dir, "faces"), mesh.n_points) {
    for (size_t p : patches) {
      if (p >= mesh.patches.size())
        throw FoamError(mesh_dir.string() + ": patch index " + std::to_string(p) + " out of range, the mesh has " +
                        std::to_string(mesh.patches.size()) + " patches");
      if (mesh.patches[p].n_faces > 0) selected_.push_back(p);
    }
    std::sort(selected_.begin(), selected_.end(),
              [&](size_t a, size_t b) { return mesh.patches[a].start_face < mesh.patches[b].start_face; });
    // Points past 64 MiB stay in a map whose touched pages are counted (touch() below) and
    // dropped past the cap: wall faces reach points all over the file.
    if (!selected_.empty()) points_ = std::make_unique<PointStore>(find_file(mesh_dir, "points"), 256ull << 20, "");
  }

  bool next(std::vector<glm::dvec3>& points, size_t& patch_index) override {
    for (;;) {
      if (sel_ == selected_.size()) return false;
      const Patch& p = mesh_.patches[selected_[sel_]];
      if (face_ >= p.start_face + p.n_faces) {
        ++sel_;
        continue;
      }
      if (pos_ == chunk_n_) {
        // Jump to the patch: a binary faceCompactList skips the faces before it by length
        // instead of reading them (they are all internal faces for the first patch).
        if (faces_.done() < p.start_face) faces_.skip(p.start_face - faces_.done());
        chunk_first_ = faces_.done();
        chunk_n_ = faces_.next(1 << 14, offsets_, labels_);
        pos_ = 0;
        if (chunk_n_ == 0) throw FoamError("faces file ended before patch '" + p.name + "'");
      }
      face_ = chunk_first_ + static_cast<int64_t>(pos_);
      size_t i = pos_++;
      if (face_ < p.start_face) continue;
      points.clear();
      points_->touch(labels_.data() + offsets_[i], static_cast<size_t>(offsets_[i + 1] - offsets_[i]));
      for (int64_t k = offsets_[i]; k < offsets_[i + 1]; ++k)
        points.push_back(points_->data()[labels_[static_cast<size_t>(k)]]);
      patch_index = selected_[sel_];
      ++face_;
      return true;
    }
  }

 private:
  const MeshInfo& mesh_;
  FaceReader faces_;
  std::vector<size_t> selected_;
  std::unique_ptr<PointStore> points_;
  size_t sel_ = 0;
  int64_t face_ = 0;  // next face index of interest
  std::vector<int64_t> offsets_, labels_;
  int64_t chunk_first_ = 0;
  size_t chunk_n_ = 0;
  size_t pos_ = 0;
};

class FoamPiece : public Piece {
 public:
  explicit FoamPiece(std::filesystem::path root)
      : root_(std::move(root)), mesh_dir_(root_ / "constant" / "polyMesh"), mesh_(read_mesh_info(mesh_dir_)) {}

  const std::filesystem::path& root() const override { return root_; }
  const MeshInfo& mesh() const override { return mesh_; }

  Bounds point_bounds() const override {
    ListFile f(find_file(mesh_dir_, "points"), Elem::vector, {"vectorField"}, "points");
    Bounds b;
    b.min = glm::dvec3(std::numeric_limits<double>::infinity());
    b.max = -b.min;
    std::vector<glm::dvec3> chunk(1 << 16);
    while (f.list().remaining() > 0) {
      size_t n = static_cast<size_t>(std::min<int64_t>(f.list().remaining(), static_cast<int64_t>(chunk.size())));
      f.list().read_scalars(&chunk[0].x, n);
      for (size_t i = 0; i < n; ++i) {
        b.min = glm::min(b.min, chunk[i]);
        b.max = glm::max(b.max, chunk[i]);
      }
    }
    f.list().finish();
    return b;
  }

  std::vector<FieldInfo> fields(const std::string& time) const override { return list_fields(time_dir(time)); }

  std::unique_ptr<CentreStream> centres(const ReadOptions& opt) const override {
    return make_centre_stream(mesh_dir_, mesh_, opt);
  }

  std::unique_ptr<FieldStream> field(const std::string& time, const std::string& name) const override {
    auto file = try_find_file(time_dir(time), name);
    if (!file) {
      std::string names;
      for (const auto& f : fields(time)) names += (names.empty() ? "" : ", ") + f.name;
      throw FoamError((time_dir(time) / name).string() + ": no field '" + name + "' at time " + time +
                      " (fields there: " + (names.empty() ? "none" : names) + ")");
    }
    return open_field(*file, mesh_.n_cells);
  }

  std::unique_ptr<PatchFaceStream> patch_faces(const std::vector<size_t>& patch_indices) const override {
    return std::make_unique<PatchFaceStreamImpl>(mesh_dir_, mesh_, patch_indices);
  }

 private:
  std::filesystem::path time_dir(const std::string& time) const {
    auto d = root_ / time;
    std::error_code ec;
    if (time.empty() || !std::filesystem::is_directory(on_disk(d), ec))
      throw FoamError(d.string() + ": no time directory '" + time + "'");
    return d;
  }

  std::filesystem::path root_;
  std::filesystem::path mesh_dir_;
  MeshInfo mesh_;
};

}  // namespace

std::shared_ptr<Piece> open_piece(const std::filesystem::path& root) { return std::make_shared<FoamPiece>(root); }

}  // namespace cfdtiles::foam

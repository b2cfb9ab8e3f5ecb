#pragma once
// The internal faces of a piece (faces, owner, neighbour) read chunk by chunk on a thread of
// their own, one chunk ahead of the consumer: the ordered centre stream computes geometry and
// records of chunk k while chunk k+1 is read and converted (copying and converting the labels
// was a sixth of its time). Two chunk slots alternate; the labels are range-checked by the
// list readers as before, and a reader error reaches the consumer at the chunk it belongs to.
#include <condition_variable>
#include <exception>
#include <filesystem>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "cfdtiles/foam/case.hpp"
#include "mesh_files.hpp"

namespace cfdtiles::foam {

struct FaceChunk {
  std::vector<int64_t> offsets, labels;  // CSR, as FaceReader::next gives them
  std::vector<int64_t> own, nei;
  size_t n = 0;  // faces; 0 = no more internal faces
};

class InternalFaceLoader {
 public:
  InternalFaceLoader(const std::filesystem::path& mesh_dir, const MeshInfo& mesh, size_t chunk)
      : mesh_dir_(mesh_dir),
        mesh_(mesh),
        chunk_(chunk),
        faces_(find_file(mesh_dir, "faces"), mesh.n_points),
        owner_(find_file(mesh_dir, "owner"), Elem::label, {"labelList"}, "owner"),
        neighbour_(find_file(mesh_dir, "neighbour"), Elem::label, {"labelList"}, "neighbour") {
    if (faces_.size() != mesh_.n_faces || owner_.list().size() != mesh_.n_faces ||
        neighbour_.list().size() != mesh_.n_internal_faces)
      throw FoamError(mesh_dir_.string() + ": the polyMesh files changed while reading");
    thread_ = std::thread([this] { run(); });
  }
  ~InternalFaceLoader() {
    {
      std::lock_guard lock(mu_);
      stop_ = true;
    }
    changed_.notify_all();
    thread_.join();
  }
  InternalFaceLoader(const InternalFaceLoader&) = delete;
  InternalFaceLoader& operator=(const InternalFaceLoader&) = delete;

  // The next chunk (n == 0 once all internal faces were handed out); valid until the next call.
  const FaceChunk& next() {
    std::unique_lock lock(mu_);
    if (held_) {  // the slot handed out last time may be refilled now
      filled_[cur_] = false;
      cur_ ^= 1;
      held_ = false;
      changed_.notify_all();
    }
    changed_.wait(lock, [&] { return filled_[cur_]; });
    if (error_[cur_]) std::rethrow_exception(error_[cur_]);
    held_ = true;
    return slot_[cur_];
  }

 private:
  void run() {
    int64_t done = 0;
    for (int s = 0;; s ^= 1) {
      {
        std::unique_lock lock(mu_);
        changed_.wait(lock, [&] { return stop_ || !filled_[s]; });
        if (stop_) return;
      }
      FaceChunk& c = slot_[s];
      std::exception_ptr err;
      try {
        fill(c, done);
      } catch (...) {
        err = std::current_exception();
      }
      std::lock_guard lock(mu_);
      error_[s] = err;
      filled_[s] = true;
      changed_.notify_all();
      if (err || c.n == 0) return;  // the end (or an error) is the last thing handed out
      done += static_cast<int64_t>(c.n);
    }
  }

  void fill(FaceChunk& c, int64_t done) {
    c.n = static_cast<size_t>(std::min<int64_t>(static_cast<int64_t>(chunk_), mesh_.n_internal_faces - done));
    if (c.n == 0) {
      neighbour_.list().finish();
      return;
    }
    if (faces_.next(c.n, c.offsets, c.labels) != c.n)
      throw FoamError(mesh_dir_.string() + ": the faces file changed while reading");
    c.own.resize(c.n);
    c.nei.resize(c.n);
    owner_.list().read_labels(c.own.data(), c.n, 0, mesh_.n_cells);
    neighbour_.list().read_labels(c.nei.data(), c.n, 0, mesh_.n_cells);
  }

  std::filesystem::path mesh_dir_;
  const MeshInfo& mesh_;
  size_t chunk_;
  FaceReader faces_;
  ListFile owner_, neighbour_;
  std::mutex mu_;
  std::condition_variable changed_;
  FaceChunk slot_[2];
  bool filled_[2] = {false, false};
  std::exception_ptr error_[2];
  int cur_ = 0;
  bool held_ = false;
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace cfdtiles::foam

#pragma once
// The faces' geometry (centre, area vector) and cells as the ordered centre stream computes
// them, handed on in its order (the boundary faces first, then the internal ones in face order)
// to the gradient window, which needs the same values a little later (it runs behind the
// centre stream, whose centres its weights use): each face's centre and area are computed
// once, and the gradient pass reads neither the faces file nor the points.
//
// Producer: the ordered centre stream (centres_ordered.cpp) attaches a reader (reads one more
// chunk of faces, pushing it here) and pushes every chunk it reads, once the consumer has
// asked for them (enable()): before that, and for any other consumer, nothing is kept.
// Consumer: pop() takes the chunks in order, reading ahead through the producer when none is
// queued. Memory: the queue holds the boundary faces at the start, then the faces between the
// gradient pass and the centre stream (about a cell range of the stream and the window's
// span); past the cap the consumer gives (what it no longer holds for the faces) chunks go to
// a temp file, read back in order.
#include <cstdint>
#include <deque>
#include <filesystem>
#include <functional>
#include <glm/vec3.hpp>
#include <memory>
#include <vector>

#include "point_store.hpp"

namespace cfdtiles::foam {

struct SharedFace {
  glm::dvec3 centre;
  glm::dvec3 area;  // OpenFOAM's Sf: pointing out of the owner
  int64_t own;
  int64_t nei;  // -1 for a boundary face
};
static_assert(sizeof(SharedFace) == 64, "the spill file and the memory cap assume 64 B per face");

class SharedFaces {
 public:
  explicit SharedFaces(std::filesystem::path temp_dir) : temp_dir_(std::move(temp_dir)) {}

  // Producer side. A reader returns false once every face was pushed; nullptr
  // detaches it (the producer is gone).
  void attach(std::function<bool()> read_more) { read_more_ = std::move(read_more); }
  bool available() const { return static_cast<bool>(read_more_); }
  bool enabled() const { return enabled_; }
  void push(const SharedFace* faces, size_t n);

  // Consumer side: from now on the producer pushes its chunks, up to `memory_cap` bytes of them
  // in memory.
  void enable(uint64_t memory_cap) {
    enabled_ = true;
    cap_ = memory_cap;
  }
  // The next chunk as the producer read it; false once all were taken.
  bool pop(std::vector<SharedFace>& out);
  uint64_t peak_bytes() const { return peak_; }  // most bytes held in memory at once

 private:
  struct Entry {
    std::vector<SharedFace> faces;  // in memory, or empty with the chunk in the spill file
    uint64_t offset = 0;
    size_t n = 0;
  };
  uint64_t cap_ = 0;
  std::filesystem::path temp_dir_;
  std::function<bool()> read_more_;
  bool enabled_ = false;
  std::deque<Entry> queue_;
  uint64_t bytes_ = 0, peak_ = 0;
  std::unique_ptr<TempFile> spill_;
  size_t spilled_ = 0;  // entries in the queue that lie in the spill file
};

}  // namespace cfdtiles::foam

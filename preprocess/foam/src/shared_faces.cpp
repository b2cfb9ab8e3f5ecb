#include "shared_faces.hpp"

#include <algorithm>

namespace cfdtiles::foam {

void SharedFaces::push(const SharedFace* faces, size_t n) {
  if (!enabled_ || n == 0) return;
  Entry e;
  e.n = n;
  const uint64_t bytes = n * sizeof(SharedFace);
  // A chunk that fits goes to memory even behind spilled ones: pop() keeps the queue's order
  // whichever place each chunk lies in.
  if (bytes_ + bytes <= cap_) {
    e.faces.assign(faces, faces + n);
    bytes_ += bytes;
    peak_ = std::max(peak_, bytes_);
  } else {
    if (!spill_) spill_ = std::make_unique<TempFile>(temp_dir_);
    e.offset = spill_->size();
    spill_->append(faces, bytes);
    ++spilled_;
  }
  queue_.push_back(std::move(e));
}

bool SharedFaces::pop(std::vector<SharedFace>& out) {
  while (queue_.empty())
    if (!read_more_ || !read_more_()) return false;
  Entry& e = queue_.front();
  if (e.faces.empty()) {
    out.resize(e.n);
    spill_->read_at(e.offset, out.data(), e.n * sizeof(SharedFace));
    // The file is rewound once nothing in it is queued any more.
    if (--spilled_ == 0) spill_->clear();
  } else {
    bytes_ -= e.n * sizeof(SharedFace);
    out.swap(e.faces);
  }
  queue_.pop_front();
  return true;
}

}  // namespace cfdtiles::foam

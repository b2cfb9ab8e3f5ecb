#pragma once
// One piece's DerivedCells read by several consumers in step (each derived quantity's
// FieldStream, and the centre stream of the build's first time): the cells computed are kept
// until every consumer has taken them.
#include <deque>
#include <memory>

#include "cfdtiles/foam/derive.hpp"

namespace cfdtiles::foam {

class SharedCells {
 public:
  SharedCells(std::unique_ptr<DerivedCells> cells, size_t requests) : cells_(std::move(cells)), requests_(requests) {}
  size_t subscribe() {
    positions_.push_back(0);
    return positions_.size() - 1;
  }
  int64_t position(size_t reader) const { return positions_[reader]; }
  // Up to max cells from the reader's position on, appended: the centres and volumes if given,
  // and the values of `request` (SIZE_MAX: none). Returns the cells given (0 at the end).
  size_t read(size_t reader, size_t max, std::vector<glm::dvec3>* centres, std::vector<double>* volumes,
              size_t request, std::vector<double>* values);

 private:
  struct Chunk {
    int64_t first = 0;
    std::vector<glm::dvec3> centres;
    std::vector<double> volumes;
    std::vector<std::vector<double>> values;  // per request
    int64_t end() const { return first + static_cast<int64_t>(centres.size()); }
  };
  const Chunk* chunk_at(int64_t cell);

  std::unique_ptr<DerivedCells> cells_;
  size_t requests_;
  std::deque<Chunk> chunks_;
  std::vector<int64_t> positions_;  // per reader: the next cell it takes
  bool ended_ = false;
};

// The values of `request` (`info.components` per cell), and the centres and volumes.
std::unique_ptr<FieldStream> derived_values(std::shared_ptr<SharedCells> shared, size_t request, FieldInfo info);
std::unique_ptr<CentreStream> derived_centres(std::shared_ptr<SharedCells> shared);

}  // namespace cfdtiles::foam

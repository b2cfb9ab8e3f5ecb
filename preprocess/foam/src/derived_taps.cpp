#include "derived_taps.hpp"

#include <algorithm>

namespace cfdtiles::foam {

const SharedCells::Chunk* SharedCells::chunk_at(int64_t cell) {
  for (;;) {
    for (const Chunk& c : chunks_)
      if (cell >= c.first && cell < c.end()) return &c;
    if (ended_ || !cells_->next()) {
      ended_ = true;
      return nullptr;
    }
    Chunk c;
    c.first = cells_->first_cell();
    c.centres = cells_->centres();
    c.volumes = cells_->volumes();
    for (size_t r = 0; r < requests_; ++r) c.values.push_back(cells_->values(r));
    chunks_.push_back(std::move(c));
    // Chunks every reader has passed are dropped.
    const int64_t slowest = *std::min_element(positions_.begin(), positions_.end());
    while (!chunks_.empty() && chunks_.front().end() <= slowest) chunks_.pop_front();
  }
}

size_t SharedCells::read(size_t reader, size_t max, std::vector<glm::dvec3>* centres, std::vector<double>* volumes,
                         size_t request, std::vector<double>* values) {
  size_t given = 0;
  while (given < max) {
    const int64_t at = positions_[reader];
    const Chunk* c = chunk_at(at);
    if (!c) break;
    const auto off = static_cast<size_t>(at - c->first);
    const size_t n = std::min(max - given, c->centres.size() - off);
    if (centres) centres->insert(centres->end(), c->centres.begin() + off, c->centres.begin() + off + n);
    if (volumes) volumes->insert(volumes->end(), c->volumes.begin() + off, c->volumes.begin() + off + n);
    if (values) {
      const std::vector<double>& v = c->values[request];
      const size_t k = v.size() / c->centres.size();
      values->insert(values->end(), v.begin() + off * k, v.begin() + (off + n) * k);
    }
    positions_[reader] += static_cast<int64_t>(n);
    given += n;
  }
  return given;
}

namespace {

class ValuesTap : public FieldStream {
 public:
  ValuesTap(std::shared_ptr<SharedCells> s, size_t request, FieldInfo info)
      : shared_(std::move(s)), reader_(shared_->subscribe()), request_(request), info_(std::move(info)) {}
  bool next(std::vector<double>& out, size_t max_cells) override {
    out.clear();
    first_ = shared_->position(reader_);
    return shared_->read(reader_, std::max<size_t>(1, max_cells), nullptr, nullptr, request_, &out) > 0;
  }
  int64_t first_cell() const override { return first_; }
  const FieldInfo& info() const override { return info_; }

 private:
  std::shared_ptr<SharedCells> shared_;
  size_t reader_, request_;
  FieldInfo info_;
  int64_t first_ = 0;
};

class CentresTap : public CentreStream {
 public:
  explicit CentresTap(std::shared_ptr<SharedCells> s) : shared_(std::move(s)), reader_(shared_->subscribe()) {}
  bool next(std::vector<glm::dvec3>& out, size_t max_cells) override {
    out.clear();
    volumes_.clear();
    first_ = shared_->position(reader_);
    return shared_->read(reader_, std::max<size_t>(1, max_cells), &out, &volumes_, SIZE_MAX, nullptr) > 0;
  }
  int64_t first_cell() const override { return first_; }
  const std::vector<double>& volumes() const override { return volumes_; }

 private:
  std::shared_ptr<SharedCells> shared_;
  size_t reader_;
  std::vector<double> volumes_;
  int64_t first_ = 0;
};

}  // namespace

std::unique_ptr<FieldStream> derived_values(std::shared_ptr<SharedCells> shared, size_t request, FieldInfo info) {
  return std::make_unique<ValuesTap>(std::move(shared), request, std::move(info));
}

std::unique_ptr<CentreStream> derived_centres(std::shared_ptr<SharedCells> shared) {
  return std::make_unique<CentresTap>(std::move(shared));
}

}  // namespace cfdtiles::foam

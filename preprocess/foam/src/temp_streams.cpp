#include "temp_streams.hpp"

#include <algorithm>

namespace cfdtiles::foam {
namespace {

class TempValues : public FieldStream {
 public:
  TempValues(const TempFile& f, int64_t n, FieldInfo info) : file_(f), n_(n), info_(std::move(info)) {
    if (file_.size() != static_cast<uint64_t>(n_) * static_cast<uint64_t>(info_.components) * sizeof(double))
      throw FoamError(info_.file.string() + ": derived values of " + info_.name + " hold " + std::to_string(file_.size()) +
                      " bytes for " + std::to_string(n_) + " cells");
  }
  bool next(std::vector<double>& out, size_t max_cells) override {
    const auto k = static_cast<size_t>(info_.components);
    const size_t n = static_cast<size_t>(std::min<int64_t>(static_cast<int64_t>(std::max<size_t>(1, max_cells)), n_ - done_));
    if (n == 0) {
      out.clear();
      return false;
    }
    out.resize(n * k);
    file_.read_at(static_cast<uint64_t>(done_) * k * sizeof(double), out.data(), n * k * sizeof(double));
    first_ = done_;
    done_ += static_cast<int64_t>(n);
    return true;
  }
  int64_t first_cell() const override { return first_; }
  const FieldInfo& info() const override { return info_; }

 private:
  const TempFile& file_;
  int64_t n_;
  FieldInfo info_;
  int64_t done_ = 0, first_ = 0;
};

class TempCentres : public CentreStream {
 public:
  TempCentres(const TempFile& f, int64_t n) : file_(f), n_(n) {}
  bool next(std::vector<glm::dvec3>& out, size_t max_cells) override {
    const size_t n = static_cast<size_t>(std::min<int64_t>(static_cast<int64_t>(std::max<size_t>(1, max_cells)), n_ - done_));
    out.clear();
    volumes_.clear();
    if (n == 0) return false;
    rows_.resize(4 * n);
    file_.read_at(static_cast<uint64_t>(done_) * 4 * sizeof(double), rows_.data(), rows_.size() * sizeof(double));
    out.resize(n);
    volumes_.resize(n);
    for (size_t i = 0; i < n; ++i) {
      out[i] = {rows_[4 * i], rows_[4 * i + 1], rows_[4 * i + 2]};
      volumes_[i] = rows_[4 * i + 3];
    }
    first_ = done_;
    done_ += static_cast<int64_t>(n);
    return true;
  }
  int64_t first_cell() const override { return first_; }
  const std::vector<double>& volumes() const override { return volumes_; }

 private:
  const TempFile& file_;
  int64_t n_;
  int64_t done_ = 0, first_ = 0;
  std::vector<double> rows_, volumes_;
};

}  // namespace

std::unique_ptr<FieldStream> open_temp_values(const TempFile& file, int64_t n_cells, FieldInfo info) {
  return std::make_unique<TempValues>(file, n_cells, std::move(info));
}

std::unique_ptr<CentreStream> open_temp_centres(const TempFile& file, int64_t n_cells) {
  return std::make_unique<TempCentres>(file, n_cells);
}

}  // namespace cfdtiles::foam

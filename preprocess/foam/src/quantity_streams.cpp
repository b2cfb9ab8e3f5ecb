// A component or the magnitude of a field's values, as a FieldStream.
#include <cmath>

#include "cfdtiles/foam/quantities.hpp"

namespace cfdtiles::foam {
namespace {

class Selected : public FieldStream {
 public:
  Selected(std::unique_ptr<FieldStream> in, const QuantityDef& d) : in_(std::move(in)), def_(d), info_(in_->info()) {
    info_.components = 1;
    weights_ = magnitude_weights(d.value_type, d.value_components);
  }
  bool next(std::vector<double>& out, size_t max_cells) override {
    if (!in_->next(buf_, max_cells)) {
      out.clear();
      return false;
    }
    const auto k = static_cast<size_t>(def_.value_components);
    const size_t n = buf_.size() / k;
    out.resize(n);
    for (size_t i = 0; i < n; ++i) {
      const double* v = &buf_[i * k];
      if (def_.magnitude) {
        double s = 0;
        if (def_.component >= 0) {
          s = v[def_.component] * v[def_.component];
        } else {
          for (size_t c = 0; c < k; ++c) s += weights_[c] * (v[c] * v[c]);
        }
        out[i] = std::sqrt(s);
      } else {
        out[i] = v[def_.component];
      }
    }
    return true;
  }
  int64_t first_cell() const override { return in_->first_cell(); }
  const FieldInfo& info() const override { return info_; }

 private:
  std::unique_ptr<FieldStream> in_;
  const QuantityDef& def_;
  FieldInfo info_;
  std::vector<double> weights_;
  std::vector<double> buf_;
};

}  // namespace

std::vector<double> magnitude_weights(const std::string& value_type, int components) {
  if (value_type == "symmTensor") return {1, 2, 2, 1, 2, 1};
  if (value_type == "sphericalTensor") return {3};
  return std::vector<double>(static_cast<size_t>(components), 1.0);
}

std::unique_ptr<FieldStream> select_components(std::unique_ptr<FieldStream> in, const QuantityDef& def) {
  return std::make_unique<Selected>(std::move(in), def);
}

}  // namespace cfdtiles::foam

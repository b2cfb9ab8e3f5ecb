#include "cfdtiles/accuracy/error_stats.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "cfdtiles/numeric.hpp"

namespace cfdtiles::accuracy {

void CompensatedSum::add(double x) { neumaier_add(sum_, comp_, x); }

void CompensatedSum::add(const CompensatedSum& o) {
  add(o.sum_);
  add(o.comp_);
}

void ErrorHistogram::add(double r) {
  int bin;
  if (!(r > 0)) {
    bin = 0;  // exact zero (negative or NaN never reach here: callers pass |error|)
  } else {
    const double e = std::log10(r);
    if (e < kLowestExp) {
      bin = 1;
    } else if (e >= kHighestExp) {
      bin = kBins - 1;
    } else {
      // Bin 2 + k covers [10^(lo + k/B), 10^(lo + (k+1)/B)); its upper edge bounds the value.
      const int k = static_cast<int>(std::floor((e - kLowestExp) * kBinsPerDecade));
      bin = std::clamp(2 + k, 2, kBins - 2);
    }
  }
  ++bins_[bin];
  ++count_;
}

void ErrorHistogram::add(const ErrorHistogram& o) {
  for (int i = 0; i < kBins; ++i) bins_[i] += o.bins_[i];
  count_ += o.count_;
}

double ErrorHistogram::quantile(double q) const {
  if (count_ == 0) return 0;
  const auto rank = std::max<int64_t>(1, static_cast<int64_t>(std::ceil(q * static_cast<double>(count_))));
  int64_t seen = 0;
  for (int b = 0; b < kBins; ++b) {
    seen += bins_[b];
    if (seen < rank) continue;
    if (b == 0) return 0;
    if (b == 1) return std::pow(10.0, kLowestExp);
    if (b == kBins - 1) return std::numeric_limits<double>::infinity();
    return std::pow(10.0, kLowestExp + static_cast<double>(b - 1) / kBinsPerDecade);
  }
  return std::numeric_limits<double>::infinity();
}

ErrorStats::ErrorStats(double scale, double rel_eps) : scale_(scale > 0 ? scale : 1), rel_eps_(rel_eps) {}

void ErrorStats::add(double sampled, double original) { add_error(std::fabs(sampled - original), std::fabs(original)); }

void ErrorStats::add_error(double err, double reference) {
  if (!std::isfinite(err)) {
    ++non_finite_;
    return;
  }
  ++count_;
  abs_sum_.add(err);
  sq_sum_.add(err * err);
  max_abs_ = std::max(max_abs_, err);
  hist_.add(err / scale_);
  if (reference > 0 && reference >= rel_eps_) {
    ++rel_count_;
    rel_sum_.add(err / reference);
  } else {
    ++rel_excluded_;
  }
}

void ErrorStats::add(const ErrorStats& o) {
  count_ += o.count_;
  rel_count_ += o.rel_count_;
  rel_excluded_ += o.rel_excluded_;
  non_finite_ += o.non_finite_;
  abs_sum_.add(o.abs_sum_);
  sq_sum_.add(o.sq_sum_);
  rel_sum_.add(o.rel_sum_);
  max_abs_ = std::max(max_abs_, o.max_abs_);
  hist_.add(o.hist_);
}

ErrorSummary ErrorStats::summary(double range) const {
  ErrorSummary s;
  s.count = count_;
  s.rel_count = rel_count_;
  s.rel_excluded = rel_excluded_;
  s.non_finite = non_finite_;
  s.max_abs = max_abs_;
  if (count_ > 0) {
    const double n = static_cast<double>(count_);
    s.mae = abs_sum_.value() / n;
    s.rmse = std::sqrt(std::max(0.0, sq_sum_.value()) / n);
    s.p99_abs = std::min(max_abs_, hist_.quantile(0.99) * scale_);
  }
  if (rel_count_ > 0) s.mean_rel = rel_sum_.value() / static_cast<double>(rel_count_);
  if (range > 0) {
    s.nrmse = s.rmse / range;
  } else if (s.rmse == 0) {
    s.nrmse = 0;  // a constant field reproduced exactly: nothing to divide
  } else {
    s.nrmse_defined = false;
    s.nrmse = s.rmse / scale_;
  }
  return s;
}

}  // namespace cfdtiles::accuracy

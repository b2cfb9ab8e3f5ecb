#pragma once
// Error statistics of sampled values against original cell values, in bounded memory.
//
// One ErrorStats holds one (metric, LoD, sampling method, region class) cell of the report.
// Sums are compensated (Neumaier) doubles so that 10^8 small errors on top of large ones do
// not vanish; the 99th percentile comes from a fixed log-spaced histogram of |error| / scale,
// so no error is stored.
#include <array>
#include <cstdint>

namespace cfdtiles::accuracy {

// Neumaier's compensated sum: exact to ~1 ulp of the result whatever the order of terms.
class CompensatedSum {
 public:
  void add(double x);
  void add(const CompensatedSum& o);
  double value() const { return sum_ + comp_; }

 private:
  double sum_ = 0, comp_ = 0;
};

// Histogram of |error| / scale on log-spaced bins: bin 0 holds exact zeros, bin 1 everything
// in (0, kLowest), then kBinsPerDecade bins per decade up to kHighest, the last bin the rest.
// A percentile read from it is the upper edge of its bin: an upper bound that is at most
// 10^(1/kBinsPerDecade) - 1 = 4.7 % above the true value (exact for 0).
class ErrorHistogram {
 public:
  static constexpr int kBinsPerDecade = 50;
  static constexpr int kLowestExp = -16;  // kLowest = 1e-16
  static constexpr int kHighestExp = 4;   // kHighest = 1e4
  static constexpr int kBins = 2 + kBinsPerDecade * (kHighestExp - kLowestExp) + 1;

  void add(double relative_error);  // |error| / scale, >= 0
  void add(const ErrorHistogram& o);
  // Smallest bin upper edge e such that at least q * count values are <= e (nearest rank).
  // Returns 0 when count is 0. Infinity when the rank falls in the overflow bin.
  double quantile(double q) const;
  int64_t count() const { return count_; }

 private:
  std::array<int64_t, kBins> bins_{};
  int64_t count_ = 0;
};

struct ErrorSummary {
  int64_t count = 0;  // cells compared
  double mae = 0;     // mean |new - old|
  double rmse = 0;
  double nrmse = 0;           // rmse / range; 0 when range is 0 and all errors are 0
  bool nrmse_defined = true;  // false: range 0 but some error was not 0 (nrmse reported as rmse / scale)
  double max_abs = 0;
  double p99_abs = 0;        // upper bound within 4.7 %, never above max_abs
  double mean_rel = 0;       // mean |new - old| / |old| over cells with |old| >= eps
  int64_t rel_count = 0;     // cells in mean_rel
  int64_t rel_excluded = 0;  // cells with |old| < eps (or old == 0)
  int64_t non_finite = 0;    // samples that were NaN/Inf (counted, not in the sums)
};

class ErrorStats {
 public:
  // scale: the field range (histogram unit); rel_eps: |old| below it is left out of mean_rel.
  ErrorStats() = default;
  ErrorStats(double scale, double rel_eps);
  void add(double sampled, double original);
  // Error of a quantity that is not a plain difference (e.g. the norm of a vector
  // difference): `abs_error` >= 0 and the reference magnitude |old| for the relative error.
  void add_error(double abs_error, double reference);
  void add(const ErrorStats& o);  // same scale and eps expected
  ErrorSummary summary(double range) const;

 private:
  double scale_ = 1, rel_eps_ = 0;
  int64_t count_ = 0, rel_count_ = 0, rel_excluded_ = 0, non_finite_ = 0;
  CompensatedSum abs_sum_, sq_sum_, rel_sum_;
  double max_abs_ = 0;
  ErrorHistogram hist_;
};

}  // namespace cfdtiles::accuracy

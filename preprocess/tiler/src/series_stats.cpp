#include "cfdtiles/tiler/series_stats.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>

namespace cfdtiles::build {
namespace {

void widen(std::vector<double>& lo, std::vector<double>& hi, const std::vector<double>& add_lo,
           const std::vector<double>& add_hi) {
  for (size_t k = 0; k < lo.size() && k < add_lo.size(); ++k) {
    lo[k] = std::min(lo[k], add_lo[k]);
    hi[k] = std::max(hi[k], add_hi[k]);
  }
}

// The ids in `a` that are not in `b` (both ascending), as text for a message.
std::string missing_ids(const std::vector<int64_t>& a, const std::vector<int64_t>& b) {
  std::string out;
  size_t j = 0, shown = 0;
  for (int64_t id : a) {
    while (j < b.size() && b[j] < id) ++j;
    if (j < b.size() && b[j] == id) continue;
    if (++shown <= 8) out += (out.empty() ? "" : ", ") + std::to_string(id);
  }
  if (shown > 8) out += " and " + std::to_string(shown - 8) + " more";
  return out;
}

}  // namespace

SeriesStats::SeriesStats(const Manifest& base) : times_(base.times), regions_(base.regions) {
  for (const Quantity& q : base.quantities)
    if (q.kind != "flags") ranges_.push_back(q.time_ranges);
}

void SeriesStats::check_regions(const std::string& name, const std::vector<int64_t>& ids) const {
  if (times_.empty()) return;
  std::vector<int64_t> have;
  for (const Region& r : regions_) have.push_back(r.id);
  if (have == ids) return;
  const std::string lost = missing_ids(have, ids), gained = missing_ids(ids, have);
  throw std::runtime_error("time " + name + " has cells in other regions than time " + times_.front() +
                           (lost.empty() ? "" : "; no valid cell at " + name + " in region(s) " + lost) +
                           (gained.empty() ? "" : "; cells at " + name + " only in region(s) " + gained) +
                           " (every time of a dataset has the same regions: NaN/Inf cells dropped with "
                           "--skip-invalid can empty a region, and --append needs the same mesh)");
}

void SeriesStats::add_time(const std::string& name, const std::vector<std::vector<double>>& min,
                           const std::vector<std::vector<double>>& max, const std::vector<int64_t>& invalid,
                           std::vector<Region> regions) {
  if (min.size() != ranges_.size() || max.size() != ranges_.size() || invalid.size() != ranges_.size())
    throw std::logic_error("series: time " + name + " has another number of quantities");
  std::vector<int64_t> ids;
  for (const Region& r : regions) ids.push_back(r.id);
  check_regions(name, ids);
  if (times_.empty()) {
    regions_ = std::move(regions);
  } else {
    for (size_t i = 0; i < regions_.size(); ++i) {
      for (size_t q = 0; q < regions_[i].tiles.size(); ++q) {
        RegionTiles& acc = regions_[i].tiles[q];
        const RegionTiles& add = regions[i].tiles.at(q);
        for (size_t l = 0; l < acc.bytes.size(); ++l) {
          acc.bytes[l] += add.bytes.at(l);
          if (l < acc.min.size()) widen(acc.min[l], acc.max[l], add.min.at(l), add.max.at(l));
          if (l < acc.inferred.size()) acc.inferred[l] = std::max(acc.inferred[l], add.inferred.at(l));
        }
      }
    }
  }
  times_.push_back(name);
  for (size_t q = 0; q < ranges_.size(); ++q) ranges_[q].push_back(TimeRange{min[q], max[q], invalid[q]});
}

void SeriesStats::fill(Manifest& m) const {
  m.times = times_;
  m.source_time = times_.empty() ? std::string() : times_.front();
  m.regions = regions_;
  size_t v = 0;
  for (Quantity& q : m.quantities) {
    if (q.kind == "flags") continue;
    const auto& ranges = ranges_.at(v++);
    q.time_ranges = ranges;
    const double inf = std::numeric_limits<double>::infinity();
    const size_t k = ranges.empty() ? 0 : ranges.front().min.size();
    q.min.assign(k, inf);
    q.max.assign(k, -inf);
    q.invalid_cells = 0;
    for (const TimeRange& t : ranges) {
      widen(q.min, q.max, t.min, t.max);
      q.invalid_cells += t.invalid_cells;
    }
  }
}

}  // namespace cfdtiles::build

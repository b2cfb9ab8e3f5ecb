#pragma once
// What the manifest says about a dataset over all its times, gathered time by time: per
// quantity the range of each time (and hence of all), per region the tiles' figures over all
// times (bytes summed, min/max widened, inferred voxels: the most of any time). So the
// manifest's regions do not grow with the number of times; per-time, per-tile figures are in
// the index entries.
#include <cstdint>
#include <string>
#include <vector>

#include "cfdtiles/manifest.hpp"

namespace cfdtiles::build {

class SeriesStats {
 public:
  explicit SeriesStats(size_t quantities) : ranges_(quantities) {}
  // Continues the series of an existing dataset (--append).
  explicit SeriesStats(const Manifest& base);

  // One more time: per value quantity its min/max ({v} or {x, y, z, |v|}) and NaN/Inf
  // cells, and its regions' manifest entries (ascending id). Every time must have the same
  // regions; the first time's give the regions' cell counts.
  void add_time(const std::string& name, const std::vector<std::vector<double>>& min,
                const std::vector<std::vector<double>>& max, const std::vector<int64_t>& invalid,
                std::vector<Region> regions);

  // Throws, naming the regions that differ, unless the regions with cells at time `name`
  // (ascending ids) are those of the times so far (nothing to compare with before the first).
  void check_regions(const std::string& name, const std::vector<int64_t>& ids) const;

  const std::vector<std::string>& times() const { return times_; }
  const std::vector<Region>& regions() const { return regions_; }
  // Sets m.times, m.source_time, m.regions and each value quantity's min, max,
  // invalid_cells and time_ranges (m.quantities must already list the quantities).
  void fill(Manifest& m) const;

 private:
  std::vector<std::string> times_;
  std::vector<std::vector<TimeRange>> ranges_;  // [quantity][time]
  std::vector<Region> regions_;
};

}  // namespace cfdtiles::build

// The summary `build` prints when a dataset is written (also the distributed build's).
#include "build_summary.hpp"

#include <cstdio>

#include "cfdtiles/foam/case.hpp"
#include "cfdtiles/tiler/progress.hpp"

namespace cfdtiles::cli {
using namespace cfdtiles::build;

namespace {
// "0.1 .. 0.9" for a summary line.
std::string span_text(const std::vector<std::string>& times) {
  if (times.empty()) return "none";
  return times.size() == 1 ? times.front() : times.front() + " .. " + times.back();
}
}  // namespace

void print_up_to_date(const BuildOptions& o, const TimePlan& plan, const std::filesystem::path& case_dir) {
  std::printf("%s is up to date: it holds every time of %s up to %s\n", o.out.c_str(), case_dir.c_str(),
              o.append->times.back().c_str());
  if (!plan.before_end.empty())
    std::printf("  not added %s: before the dataset's last time (rebuild with --force to include them)\n",
                foam::Case::list_text(plan.before_end).c_str());
}

void print_summary(const BuildResult& r, const BuildOptions& o, const TimePlan& plan) {
  const double t = r.seconds_total;
  std::printf("built %s\n", r.out.c_str());
  std::printf("  cells     %lld read, %lld binned, %lld skipped (NaN/Inf), %lld outside bounds\n",
              static_cast<long long>(r.cells), static_cast<long long>(r.cells_binned),
              static_cast<long long>(r.cells_skipped), static_cast<long long>(r.cells_outside));
  std::printf("  times     %zu built (%s)", r.times_built.size(), span_text(r.times_built).c_str());
  if (r.times_kept > 0) std::printf(", %zu kept from the dataset", r.times_kept);
  if (r.seconds_per_time.size() > 1) {
    double rest = 0;
    for (size_t i = 1; i < r.seconds_per_time.size(); ++i) rest += r.seconds_per_time[i];
    std::printf("; first %s, then %s per time", human_seconds(r.seconds_per_time.front()).c_str(),
                human_seconds(rest / static_cast<double>(r.seconds_per_time.size() - 1)).c_str());
  }
  std::printf("\n");
  for (const auto& s : plan.skipped) std::printf("  skipped   time %s\n", s.c_str());
  if (!plan.before_end.empty())
    std::printf("  not added %s: before the dataset's last time (rebuild with --force to include them)\n",
                foam::Case::list_text(plan.before_end).c_str());
  std::printf("  regions   %lld (%lld non-empty, %lld empty), LoD 0-%d, halo %d, %llu tiles\n",
              static_cast<long long>(r.regions), static_cast<long long>(r.regions_nonempty),
              static_cast<long long>(r.regions - r.regions_nonempty), o.max_lod, o.halo,
              static_cast<unsigned long long>(r.tiles));
  std::printf("  input     %s   output %s   reduction %.1f %%\n",
              human_bytes(static_cast<double>(r.input_bytes)).c_str(),
              human_bytes(static_cast<double>(r.output_bytes)).c_str(), r.reduction_percent());
  if (r.seconds_derive > 0) std::printf("  derive    %s (derived quantities on the mesh)\n", human_seconds(r.seconds_derive).c_str());
  std::printf("  time      read %s  bin %s  lod %s  write %s  geometry %s  total %s  (%scells/s)\n",
              human_seconds(r.seconds_read).c_str(), human_seconds(r.seconds_bin).c_str(),
              human_seconds(r.seconds_lod).c_str(), human_seconds(r.seconds_write).c_str(),
              human_seconds(r.seconds_geometry).c_str(), human_seconds(t).c_str(),
              human_count(t > 0 ? static_cast<double>(r.cells) * static_cast<double>(r.times_built.size()) / t : 0)
                  .c_str());
  std::printf("  memory    peak RSS %s (budget %s), %d read / %d LoD threads, scratch %s\n",
              human_bytes(static_cast<double>(r.peak_rss)).c_str(),
              human_bytes(static_cast<double>(o.memory_budget)).c_str(), r.read_threads, r.lod_threads,
              human_bytes(static_cast<double>(r.bucket_bytes)).c_str());
  if (r.triangles > 0)
    std::printf("  geometry  %lld triangles, %s\n", static_cast<long long>(r.triangles),
                human_bytes(static_cast<double>(r.geometry_bytes)).c_str());
}

}  // namespace cfdtiles::cli

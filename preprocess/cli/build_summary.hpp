#pragma once
// The lines `build` prints about the dataset it wrote: cells, times, regions, bytes and the
// reduction (thesis Table 4.3), the phases' times (Fig. 4.1), memory.
#include <filesystem>

#include "cfdtiles/tiler/build_pipeline.hpp"
#include "cfdtiles/tiler/time_plan.hpp"

namespace cfdtiles::cli {

void print_summary(const build::BuildResult& r, const build::BuildOptions& o, const build::TimePlan& plan);
// What --append says when the case has no time after the dataset's last (nothing is built).
void print_up_to_date(const build::BuildOptions& o, const build::TimePlan& plan, const std::filesystem::path& case_dir);

}  // namespace cfdtiles::cli

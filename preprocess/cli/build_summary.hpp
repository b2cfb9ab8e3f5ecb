#pragma once
// The lines `build` prints about the dataset it wrote: cells, times, regions, bytes and the
// reduction (thesis Table 4.3), the phases' times (Fig. 4.1), memory.
#include "cfdtiles/tiler/build_pipeline.hpp"
#include "cfdtiles/tiler/time_plan.hpp"

namespace cfdtiles::cli {

void print_summary(const build::BuildResult& r, const build::BuildOptions& o, const build::TimePlan& plan);

}  // namespace cfdtiles::cli

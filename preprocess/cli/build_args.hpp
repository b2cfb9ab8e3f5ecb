#pragma once
// The `build` command line in typed form: BuildOptions plus what chooses the times and
// fields. With --append the dataset at OUT supplies every setting it was built with; the
// command line may repeat them, but not change them.
#include <optional>
#include <string>

#include "args.hpp"
#include "cfdtiles/tiler/options.hpp"
#include "cfdtiles/tiler/time_plan.hpp"

namespace cfdtiles::cli {

struct BuildCommand {
  build::BuildOptions options;
  build::TimeRequest times;
  std::string case_dir;
};

// UsageError for malformed or contradicting options; std::runtime_error when --append finds
// no dataset (or a damaged one) at OUT.
BuildCommand parse_build_command(const Args& a);

// The options of `build` (also those of the distributed build, cfdtiles-preprocess-mpi build).
void declare_build_options(Args& a);

}  // namespace cfdtiles::cli

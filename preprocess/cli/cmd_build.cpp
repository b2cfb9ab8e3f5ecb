// `cfdtiles-preprocess build CASE OUT ...`: the LoD tile builder. Parses the options
// (build_args), opens the case with the streaming reader, chooses the times (time_plan) and
// runs the pipeline of preprocess/tiler; prints a summary (thesis Table 4.3 reduction,
// Fig. 4.1 phases, the times built).
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <thread>

#include "build_args.hpp"
#include "build_summary.hpp"
#include "cfdtiles/tiler/build_pipeline.hpp"
#include "cfdtiles/tiler/cancel.hpp"
#include "cfdtiles/tiler/foam_source.hpp"
#include "cfdtiles/tiler/progress.hpp"
#include "cfdtiles/tiler/time_plan.hpp"
#include "command.hpp"

namespace cfdtiles::cli {
namespace {
namespace fs = std::filesystem;
using namespace cfdtiles::build;

const char* kDescription =
    "Turns the OpenFOAM case CASE (reconstructed or processorN/) into the dataset directory OUT:\n"
    "regions of about M metres, LoDs 0..L (2^L voxels per axis), tiles in OUT/tiles.pack,\n"
    "OUT/tiles.idx, OUT/manifest.json, wall patches in OUT/geometry.glb. One dataset holds\n"
    "every chosen time: the mesh is read and the cells located once, then each time's fields.\n"
    "  cfdtiles-preprocess build CASE OUT --region-size M --max-lod L [options]\n"
    "  cfdtiles-preprocess build CASE OUT --append [--times SELECTION] [options]";

int run(const Args& a) {
  BuildCommand cmd = parse_build_command(a);
  const BuildOptions& o = cmd.options;

  install_cancel_handlers();
  const foam::Case c = foam::Case::open(cmd.case_dir);
  const TimePlan plan = plan_times(c, cmd.times);
  if (plan.times.empty()) {  // --append with nothing new
    print_up_to_date(o, plan, c.dir());
    return 0;
  }
  std::vector<std::string> read;
  for (const auto& f : plan.quantities->input_fields()) read.push_back(f.first);
  for (const auto& s : plan.quantities->skipped()) std::printf("  not built %s\n", s.c_str());
  const SourceInfo info = describe_source(c, plan.times, read, !o.bounds.has_value() && !o.append);
  FoamCellSource cells(c, plan.times, *plan.quantities,
                       o.centres == "vertex" ? foam::CentreMethod::vertex_average : foam::CentreMethod::openfoam,
                       o.weights == "volume", o.temp_dir);
  FoamWallSource walls(c);
  const BuildResult r = run_build(cells, &walls, info, o);
  if (r.cancelled) {
    std::cerr << "cfdtiles-preprocess build: interrupted; nothing was written at " << o.out.string() << "\n";
    return 130;
  }
  print_summary(r, o, plan);
  return 0;
}

const Registration reg{"build", "build the LoD tile dataset of an OpenFOAM case", kDescription, declare_build_options,
                       run};

}  // namespace
}  // namespace cfdtiles::cli

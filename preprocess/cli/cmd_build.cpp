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

void declare(Args& a) {
  a.positional("CASE", "the OpenFOAM case directory")
      .positional("OUT", "the dataset directory to write")
      .value("region-size", "M", "requested region edge in metres (> 0)")
      .value("max-lod", "L", "finest LoD, 0..9")
      .value("fields", "p,U",
             "quantities to build (default: every readable volScalarField and volVectorField of the first "
             "chosen time); every chosen time must have the fields they read. Besides fields: components U.x, "
             "R.xy, magnitudes mag(U), and derived on the mesh: Q, vorticity, grad(p) (and their components "
             "and magnitudes: vorticity.z, mag(grad(p)))")
      .value("grad-scheme", "S",
             "gradient scheme of every derived quantity instead of the case's gradSchemes: \"Gauss linear\" "
             "or \"cellLimited Gauss linear K\"")
      .value("weights", "W",
             "voxel means by cell count (count, the default) or weighted by the cells' volumes (volume)")
      .value("times", "SELECTION",
             "all | latest (default) | T1,T2,... | FROM:TO (numbers, inclusive; \"0.5:\" and \":2\" leave an "
             "end open); times without fields are left out of all and FROM:TO")
      .value("time", "T", "one time directory (the same as --times T)")
      .flag("skip-incomplete-times", "leave out a time that lacks a field (reported) instead of failing")
      .flag("append",
            "add the times of CASE that come after OUT's last one (default: all of them, or those of --times) "
            "to the dataset OUT, whose settings are used; its tiles are kept as they are, and OUT is replaced "
            "in one rename when the new dataset is complete")
      .value("bounds", "x0,y0,z0,x1,y1,z1",
             "study area (default: bounding box of the mesh points); cells whose centre is outside are dropped")
      .value("memory-budget", "SIZE",
             "peak memory of the build's own buffers (default 512M; e.g. 1GiB), whatever the number of times")
      .value("threads", "N", "worker threads (default: hardware threads); output is identical")
      .value("encoding", "E", "f32 (default, exact means), f16, q16, q8")
      .flag("shuffle",
            "byte-shuffle values before zstd (off by default: on real tiles it made packs ~20% larger, "
            "windAroundBuildings f32/q16)")
      .flag("no-shuffle", "the default, stated explicitly")
      .flag("no-predict",
            "store every voxel of every tile (format version 1's tiles); by default a tile of LoD >= 1 stores "
            "only what its parent tile and flags do not say, where at least 35 % of its voxels are inferred (lossless; about a third of the bytes on large graded cases)")
      .value("zstd-level", "K", "1..22 (default 3)")
      .value("halo", "0|1", "one-voxel halo copied from neighbouring regions (default 1)")
      .value("centres", "openfoam|vertex", "cell centre definition (default openfoam)")
      .value("temp-dir", "DIR", "scratch files (default: inside OUT.tmp-<pid>)")
      .flag("skip-invalid", "drop cells with NaN/Inf values instead of failing")
      .flag("force", "replace an existing dataset at OUT")
      .flag("quiet", "no progress output");
}

// "0.1 .. 0.9" for a summary line.
std::string span_text(const std::vector<std::string>& times) {
  if (times.empty()) return "none";
  return times.size() == 1 ? times.front() : times.front() + " .. " + times.back();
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

int run(const Args& a) {
  BuildCommand cmd = parse_build_command(a);
  const BuildOptions& o = cmd.options;

  install_cancel_handlers();
  const foam::Case c = foam::Case::open(cmd.case_dir);
  const TimePlan plan = plan_times(c, cmd.times);
  if (plan.times.empty()) {  // --append with nothing new
    std::printf("%s is up to date: it holds every time of %s up to %s\n", o.out.c_str(), c.dir().c_str(),
                o.append->times.back().c_str());
    if (!plan.before_end.empty())
      std::printf("  not added %s: before the dataset's last time (rebuild with --force to include them)\n",
                  foam::Case::list_text(plan.before_end).c_str());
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

const Registration reg{"build", "build the LoD tile dataset of an OpenFOAM case", kDescription, declare, run};

}  // namespace
}  // namespace cfdtiles::cli

// `cfdtiles-preprocess build CASE OUT ...`: the LoD tile builder (issue 3). Parses the
// options, opens the case with the streaming reader and runs the pipeline of
// preprocess/build; prints a summary (thesis Table 4.3 reduction, Fig. 4.1 phases).
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <thread>

#include "args.hpp"
#include "cfdtiles/build/build_pipeline.hpp"
#include "cfdtiles/build/cancel.hpp"
#include "cfdtiles/build/foam_source.hpp"
#include "cfdtiles/build/progress.hpp"
#include "command.hpp"

namespace cfdtiles::cli {
namespace {
namespace fs = std::filesystem;
using namespace cfdtiles::build;

const char* kUsage =
    "usage: cfdtiles-preprocess build CASE OUT --region-size M --max-lod L [options]\n"
    "\n"
    "Turns the OpenFOAM case CASE (reconstructed or processorN/) into the dataset directory OUT:\n"
    "regions of about M metres, LoDs 0..L (2^L voxels per axis), tiles in OUT/tiles.pack,\n"
    "OUT/tiles.idx, OUT/manifest.json, wall patches in OUT/geometry.glb.\n"
    "\n"
    "  --region-size M       requested region edge in metres (> 0)\n"
    "  --max-lod L           finest LoD, 0..9\n"
    "  --fields p,U          fields to build (default: every volScalarField/volVectorField)\n"
    "  --time T              time directory (default: the latest with fields)\n"
    "  --bounds x0,y0,z0,x1,y1,z1  study area (default: bounding box of the mesh points);\n"
    "                        cells whose centre is outside are dropped\n"
    "  --memory-budget SIZE  peak memory of the build's own buffers (default 512M)\n"
    "  --threads N           worker threads (default: hardware threads); output is identical\n"
    "  --encoding E          f32 (default, exact means), f16, q16, q8\n"
    "  --shuffle             byte-shuffle values before zstd (off by default: on real\n"
    "                        tiles it made packs ~20% larger, windAroundBuildings f32/q16);\n"
    "  --no-shuffle          the default, stated explicitly\n"
    "  --zstd-level K        1..22 (default 3)\n"
    "  --halo 0|1            one-voxel halo copied from neighbouring regions (default 1)\n"
    "  --centres openfoam|vertex  cell centre definition (default openfoam)\n"
    "  --temp-dir DIR        scratch files (default: inside OUT.tmp-<pid>)\n"
    "  --skip-invalid        drop cells with NaN/Inf values instead of failing\n"
    "  --force               replace an existing dataset at OUT\n"
    "  --quiet               no progress output\n";

Box parse_bounds(const std::string& text) {
  std::vector<double> v;
  size_t start = 0;
  while (start <= text.size()) {
    size_t comma = text.find(',', start);
    if (comma == std::string::npos) comma = text.size();
    v.push_back(parse_double("bounds", text.substr(start, comma - start)));
    start = comma + 1;
  }
  if (v.size() != 6) throw UsageError("option --bounds needs 6 numbers xmin,ymin,zmin,xmax,ymax,zmax");
  Box b{{v[0], v[1], v[2]}, {v[3], v[4], v[5]}};
  for (int a = 0; a < 3; ++a)
    if (!(b.min[a] <= b.max[a])) throw UsageError("option --bounds: min > max on axis " + std::string(1, "xyz"[a]));
  return b;
}

BuildOptions parse_options(const Args& a) {
  BuildOptions o;
  o.out = a.positionals()[1];
  const auto m = a.get_double("region-size");
  if (!m) throw UsageError("--region-size M is required");
  if (!(*m > 0)) throw UsageError("option --region-size: must be > 0, got " + *a.get("region-size"));
  o.region_size = *m;
  const auto lod = a.get_int("max-lod");
  if (!lod) throw UsageError("--max-lod L is required");
  if (*lod < 0 || *lod > kMaxLod)
    throw UsageError("option --max-lod: must be 0.." + std::to_string(kMaxLod) + ", got " + std::to_string(*lod));
  o.max_lod = static_cast<int>(*lod);
  o.halo = static_cast<int>(a.get_int("halo").value_or(1));
  if (o.halo != 0 && o.halo != 1) throw UsageError("option --halo: must be 0 or 1");
  if (auto b = a.get("bounds")) o.bounds = parse_bounds(*b);
  if (auto e = a.get("encoding")) {
    auto enc = parse_encoding(*e);
    if (!enc || *enc == Encoding::u8) throw UsageError("option --encoding: '" + *e + "' is not f32, f16, q16 or q8");
    o.encoding = *enc;
  }
  o.shuffle = a.flag("shuffle") && !a.flag("no-shuffle");
  o.zstd_level = static_cast<int>(a.get_int("zstd-level").value_or(3));
  if (o.zstd_level < 1 || o.zstd_level > 22) throw UsageError("option --zstd-level: must be 1..22");
  const int64_t threads = a.get_int("threads").value_or(0);
  if (threads < 0 || threads > 1024) throw UsageError("option --threads: must be 1..1024");
  o.threads = static_cast<int>(threads);
  o.memory_budget = a.get_bytes("memory-budget").value_or(512ull << 20);
  if (o.memory_budget < (16ull << 20)) throw UsageError("option --memory-budget: at least 16M");
  o.force = a.flag("force");
  o.skip_invalid = a.flag("skip-invalid");
  if (auto t = a.get("temp-dir")) o.temp_dir = *t;
  o.progress = !a.flag("quiet");
  return o;
}

int run(std::span<const std::string> argv) {
  Args a(argv,
         {"region-size", "max-lod", "fields", "time", "memory-budget", "threads", "encoding", "halo", "zstd-level",
          "bounds", "centres", "temp-dir"},
         {"shuffle", "no-shuffle", "force", "skip-invalid", "quiet"});
  if (a.positionals().size() != 2) throw UsageError("expected CASE and OUT");
  BuildOptions o = parse_options(a);
  const std::string centres = a.get_or("centres", "openfoam");
  if (centres != "openfoam" && centres != "vertex") throw UsageError("option --centres: openfoam or vertex");
  // Refuse an existing OUT before the (possibly long) reading starts.
  std::error_code ec;
  if (fs::exists(o.out, ec) && !o.force) throw std::runtime_error(o.out.string() + " already exists (use --force)");

  install_cancel_handlers();
  const foam::Case c = foam::Case::open(a.positionals()[0]);
  const std::string time = c.resolve_time(a.get("time"));
  const auto fields = select_fields(c, time, a.get_list("fields"));
  const SourceInfo info = describe_source(c, time, fields, !o.bounds.has_value());
  FoamCellSource cells(c, time, fields,
                       centres == "vertex" ? foam::CentreMethod::vertex_average : foam::CentreMethod::openfoam,
                       o.temp_dir);
  FoamWallSource walls(c);
  const BuildResult r = run_build(cells, &walls, info, o);
  if (r.cancelled) {
    std::cerr << "cfdtiles-preprocess build: interrupted; nothing was written at " << o.out.string() << "\n";
    return 130;
  }
  const double t = r.seconds_total;
  std::printf("built %s\n", r.out.c_str());
  std::printf("  cells     %lld read, %lld binned, %lld skipped (NaN/Inf), %lld outside bounds\n",
              static_cast<long long>(r.cells), static_cast<long long>(r.cells_binned),
              static_cast<long long>(r.cells_skipped), static_cast<long long>(r.cells_outside));
  std::printf("  regions   %lld (%lld non-empty, %lld empty), LoD 0-%d, halo %d, %llu tiles\n",
              static_cast<long long>(r.regions), static_cast<long long>(r.regions_nonempty),
              static_cast<long long>(r.regions - r.regions_nonempty), o.max_lod, o.halo,
              static_cast<unsigned long long>(r.tiles));
  std::printf("  input     %s   output %s   reduction %.1f %%\n",
              human_bytes(static_cast<double>(r.input_bytes)).c_str(),
              human_bytes(static_cast<double>(r.output_bytes)).c_str(), r.reduction_percent());
  std::printf("  time      read %s  bin %s  lod %s  write %s  geometry %s  total %s  (%scells/s)\n",
              human_seconds(r.seconds_read).c_str(), human_seconds(r.seconds_bin).c_str(),
              human_seconds(r.seconds_lod).c_str(), human_seconds(r.seconds_write).c_str(),
              human_seconds(r.seconds_geometry).c_str(), human_seconds(t).c_str(),
              human_count(t > 0 ? static_cast<double>(r.cells) / t : 0).c_str());
  std::printf("  memory    peak RSS %s (budget %s), %d read / %d LoD threads, scratch %s\n",
              human_bytes(static_cast<double>(r.peak_rss)).c_str(),
              human_bytes(static_cast<double>(o.memory_budget)).c_str(), r.read_threads, r.lod_threads,
              human_bytes(static_cast<double>(r.bucket_bytes)).c_str());
  if (r.triangles > 0)
    std::printf("  geometry  %lld triangles, %s\n", static_cast<long long>(r.triangles),
                human_bytes(static_cast<double>(r.geometry_bytes)).c_str());
  return 0;
}

const Registration reg{"build", "build the LoD tile dataset of an OpenFOAM case", kUsage, run};

}  // namespace
}  // namespace cfdtiles::cli

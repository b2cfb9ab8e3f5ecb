#include "build_args.hpp"

#include <filesystem>

#include "cfdtiles/tiler/append_base.hpp"
#include "cfdtiles/foam/derive.hpp"
#include "command.hpp"

namespace cfdtiles::cli {
namespace {
namespace fs = std::filesystem;
using namespace cfdtiles::build;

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

// The options that shape the tiles, from the command line; required unless --append takes
// them from the dataset.
void parse_shape(const Args& a, BuildOptions& o, bool required) {
  if (const auto m = a.get_double("region-size")) {
    if (!(*m > 0)) throw UsageError("option --region-size: must be > 0, got " + *a.get("region-size"));
    o.region_size = *m;
  } else if (required) {
    throw UsageError("--region-size M is required");
  }
  if (const auto lod = a.get_int("max-lod")) {
    if (*lod < 0 || *lod > kMaxLod)
      throw UsageError("option --max-lod: must be 0.." + std::to_string(kMaxLod) + ", got " + std::to_string(*lod));
    o.max_lod = static_cast<int>(*lod);
  } else if (required) {
    throw UsageError("--max-lod L is required");
  }
  o.halo = static_cast<int>(a.get_int("halo").value_or(1));
  if (o.halo != 0 && o.halo != 1) throw UsageError("option --halo: must be 0 or 1");
  if (auto b = a.get("bounds")) o.bounds = parse_bounds(*b);
  if (auto e = a.get("encoding")) {
    auto enc = parse_encoding(*e);
    if (!enc || *enc == Encoding::u8) throw UsageError("option --encoding: '" + *e + "' is not f32, f16, q16 or q8");
    o.encoding = *enc;
  }
  o.shuffle = a.flag("shuffle") && !a.flag("no-shuffle");
  o.predict = !a.flag("no-predict");
  o.zstd_level = static_cast<int>(a.get_int("zstd-level").value_or(3));
  if (o.zstd_level < 1 || o.zstd_level > 22) throw UsageError("option --zstd-level: must be 1..22");
  o.centres = a.get_or("centres", "openfoam");
  if (o.centres != "openfoam" && o.centres != "vertex") throw UsageError("option --centres: openfoam or vertex");
  o.weights = a.get_or("weights", "count");
  if (o.weights != "count" && o.weights != "volume") throw UsageError("option --weights: count or volume");
  if (o.weights == "volume" && o.centres == "vertex")
    throw UsageError("--weights volume needs OpenFOAM's cell volumes, which come with --centres openfoam");
  if (auto g = a.get("grad-scheme")) {
    if (!foam::parse_grad_scheme(*g))
      throw UsageError("option --grad-scheme: '" + *g + "' is not \"Gauss linear\" or \"cellLimited Gauss linear K\" (0 <= K <= 1)");
    o.grad_scheme = *g;
  }
}

// --append: every shaping option comes from the dataset; one given on the command line must
// agree with it.
void take_from_dataset(const Args& a, const Manifest& m, BuildOptions& o, TimeRequest& t) {
  auto differs = [&](const std::string& option, const std::string& dataset) {
    throw UsageError("--append: option --" + option + " " + *a.get(option) + " differs from the dataset's " + dataset);
  };
  if (a.get("region-size") && o.region_size != m.grid.requested_size)
    differs("region-size", std::to_string(m.grid.requested_size));
  if (a.get("max-lod") && o.max_lod != m.max_lod) differs("max-lod", std::to_string(m.max_lod));
  if (a.get("halo") && o.halo != m.halo) differs("halo", std::to_string(m.halo));
  if (a.get("bounds")) throw UsageError("--append: the dataset's study area is used; leave out --bounds");
  const Quantity& first = m.quantities.front();
  if (a.get("encoding") && o.encoding != first.encoding) differs("encoding", std::string(encoding_name(first.encoding)));
  if ((a.flag("shuffle") || a.flag("no-shuffle")) && o.shuffle != first.shuffle)
    throw UsageError(std::string("--append: the dataset's tiles are ") + (first.shuffle ? "" : "not ") + "shuffled");
  const nlohmann::json opts = m.build.is_object() ? m.build.value("options", nlohmann::json::object())
                                                  : nlohmann::json::object();
  const std::string centres = opts.is_object() ? opts.value("centres", "openfoam") : "openfoam";
  if (a.get("centres") && o.centres != centres) differs("centres", centres);
  const std::string weights = opts.is_object() ? opts.value("weights", "count") : "count";
  if (a.get("weights") && o.weights != weights) differs("weights", weights);
  std::optional<std::string> grad_scheme;
  if (opts.is_object() && opts.contains("grad_scheme") && opts["grad_scheme"].is_string())
    grad_scheme = opts["grad_scheme"].get<std::string>();
  if (a.get("grad-scheme") && o.grad_scheme != grad_scheme) differs("grad-scheme", grad_scheme.value_or("(the case's)"));
  std::vector<std::string> names;
  for (const Quantity& q : m.quantities)
    if (q.kind != "flags") names.push_back(q.name);
  if (!t.fields.empty() && t.fields != names)
    throw UsageError("--append: option --fields differs from the dataset's quantities");
  o.region_size = m.grid.requested_size;
  o.max_lod = m.max_lod;
  o.halo = m.halo;
  o.encoding = first.encoding;
  o.shuffle = first.shuffle;
  o.predict = first.predicted;
  o.centres = centres;
  o.weights = weights;
  o.grad_scheme = grad_scheme;
  t.grad_scheme = grad_scheme;
  if (!a.get("zstd-level") && opts.is_object() && opts.value("zstd_level", 0) >= 1)
    o.zstd_level = opts.value("zstd_level", 3);
  if (opts.is_object() && opts.value("bounds_given", false)) o.bounds = m.grid.bounds;  // drop cells outside, as before
  t.fields = names;
  t.existing = m.times;
  o.append = m;
}

}  // namespace

BuildCommand parse_build_command(const Args& a) {
  if (a.positionals().size() != 2) throw UsageError("expected CASE and OUT");
  BuildCommand cmd;
  cmd.case_dir = a.positionals()[0];
  BuildOptions& o = cmd.options;
  TimeRequest& t = cmd.times;
  o.out = a.positionals()[1];
  const bool append = a.flag("append");
  if (append && a.flag("force")) throw UsageError("--append extends OUT, --force rebuilds it: give one of them");
  parse_shape(a, o, !append);
  const int64_t threads = a.get_int("threads").value_or(0);
  if (threads < 0 || threads > 1024) throw UsageError("option --threads: must be 1..1024");
  o.threads = static_cast<int>(threads);
  o.memory_budget = a.get_bytes("memory-budget").value_or(512ull << 20);
  if (o.memory_budget < (16ull << 20)) throw UsageError("option --memory-budget: at least 16M");
  o.force = a.flag("force");
  o.skip_invalid = a.flag("skip-invalid");
  if (auto dir = a.get("temp-dir")) o.temp_dir = *dir;
  o.progress = !a.flag("quiet");

  const auto one = a.get("time"), many = a.get("times");
  if (one && many) throw UsageError("--time T and --times SELECTION: give one of them");
  if (one && (one->find(',') != std::string::npos || one->find(':') != std::string::npos || *one == "all"))
    throw UsageError("option --time takes one time; use --times for a list or range");
  t.selection = one ? *one : many ? *many : "latest";
  t.selection_given = one || many;
  t.fields = a.get_list("fields");
  t.grad_scheme = o.grad_scheme;
  t.skip_incomplete = a.flag("skip-incomplete-times");

  std::error_code ec;
  const bool exists = fs::exists(o.out, ec);
  if (append) {
    if (!exists)
      throw std::runtime_error(o.out.string() + ": no dataset to extend (build it first, without --append)");
    take_from_dataset(a, read_dataset_manifest(o.out), o, t);
  } else if (exists && !o.force) {
    // Refused before the (possibly long) reading starts.
    throw std::runtime_error(o.out.string() + " already exists (use --force to rebuild it, or --append to add times)");
  }
  return cmd;
}

void declare_build_options(Args& a) {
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
            "only what its parent tile and flags do not say, where that costs a client fewer bytes than the "
            "dense tile (lossless; about a third of the bytes on large graded cases)")
      .value("zstd-level", "K", "1..22 (default 3)")
      .value("halo", "0|1", "one-voxel halo copied from neighbouring regions (default 1)")
      .value("centres", "openfoam|vertex", "cell centre definition (default openfoam)")
      .value("temp-dir", "DIR", "scratch files (default: inside OUT.tmp-<pid>)")
      .flag("skip-invalid", "drop cells with NaN/Inf values instead of failing")
      .flag("force", "replace an existing dataset at OUT")
      .flag("quiet", "no progress output");
}

}  // namespace cfdtiles::cli

// `cfdtiles-preprocess isosurface DATASET --quantity Q --value V --lod D ... -o out.glb`: an
// iso-surface of a built dataset as binary glTF (isosurface/). The server's /isosurface
// endpoint gives the same bytes for the same arguments.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <thread>
#include <unistd.h>

#include "args.hpp"
#include "cfdtiles/isosurface/extract.hpp"
#include "cfdtiles/isosurface/iso_glb.hpp"
#include "cfdtiles/isosurface/request.hpp"
#include "command.hpp"

namespace cfdtiles::cli {
namespace {
namespace fs = std::filesystem;

const char* kDescription =
    "Writes the surface where quantity Q (a vector: its magnitude) equals V at LoD D as binary\n"
    "glTF: marching cubes over the voxel centres, welded across regions, normals from the\n"
    "field's gradient, positions float32 relative to the node's translation (the dataset's\n"
    "origin). The surface ends at the domain's boundary and at regions without data.";

void declare(Args& a) {
  a.positional("DATASET", "the dataset directory")
      .value("quantity", "Q", "the quantity (required)")
      .value("value", "V", "the iso-value (required)")
      .value("lod", "D", "the LoD (required)")
      .value("time", "T", "a name of the manifest's times (default: the first)")
      .value("bounds", "B", "only the cubes whose voxel centres lie in the box x0,y0,z0,x1,y1,z1 (dataset coordinates)")
      .value("color-by", "NAME",
             "a second quantity's value at each vertex (attribute _VALUE, its range in the primitive's "
             "extras.colorRange)")
      .value("threads", "N", "regions meshed at once (default: the CPU count; the output is the same)")
      .value("max-triangles", "N", "stop with exit 1 when the surface has more (default: no limit)")
      .value("output", "F", "the file to write, required (written to F.tmp-<pid>, then renamed)", "o");
}

std::string param_option(iso::IsoParam p) {
  switch (p) {
    case iso::IsoParam::quantity: return "--quantity";
    case iso::IsoParam::value: return "--value";
    case iso::IsoParam::lod: return "--lod";
    case iso::IsoParam::time: return "--time";
    case iso::IsoParam::bounds: return "--bounds";
    case iso::IsoParam::color_by: return "--color-by";
  }
  return "?";
}

int run(const Args& a) {
  if (a.positionals().size() != 1) throw UsageError("expected the dataset directory DATASET");
  const auto quantity = a.get("quantity");
  const auto value = a.get_double("value");
  const auto lod = a.get_int("lod");
  const auto output = a.get("output");
  if (!quantity) throw UsageError("--quantity Q is required");
  if (!value) throw UsageError("--value V is required");
  if (!lod) throw UsageError("--lod D is required");
  if (!output) throw UsageError("-o OUT.glb is required");
  iso::IsoRequest req;
  req.quantity = *quantity;
  req.value = *value;
  if (*lod < 0 || *lod > 30) throw UsageError("--lod: " + std::to_string(*lod) + " is not a LoD");
  req.lod = static_cast<int>(*lod);
  req.time = a.get("time");
  req.color_by = a.get("color-by");
  if (auto b = a.get("bounds")) {
    req.bounds = iso::parse_bounds(*b);
    if (!req.bounds) throw UsageError("--bounds: expected six finite numbers x0,y0,z0,x1,y1,z1 with x0<=x1, y0<=y1, z0<=z1");
  }
  iso::ExtractOptions opt;
  opt.threads = static_cast<int>(a.get_int("threads").value_or(std::max(1u, std::thread::hardware_concurrency())));
  if (opt.threads < 1) throw UsageError("--threads: must be at least 1");
  if (auto mt = a.get_int("max-triangles")) {
    if (*mt < 1) throw UsageError("--max-triangles: must be at least 1");
    opt.max_triangles = static_cast<uint64_t>(*mt);
  }

  const fs::path dir = a.positionals()[0];
  std::string error;
  auto m = read_manifest_file((dir / "manifest.json").string(), error);
  if (!m) throw std::runtime_error(error);
  auto pack = PackReader::open(dir, error);
  if (!pack) throw std::runtime_error(error);
  iso::IsoError why;
  const auto resolved = iso::resolve(*m, req, why);
  if (!resolved) throw UsageError(param_option(why.param) + ": " + why.message);

  const auto t0 = std::chrono::steady_clock::now();
  const iso::ExtractResult r = iso::extract(*m, *pack, *resolved, opt);
  if (r.status == iso::ExtractStatus::too_many_triangles)
    throw std::runtime_error("the surface has more than " + std::to_string(opt.max_triangles) +
                             " triangles (--max-triangles); at least " + std::to_string(r.triangles_at_least));
  if (r.status != iso::ExtractStatus::ok) throw std::runtime_error(r.error.empty() ? "extraction failed" : r.error);
  const std::string bytes = iso::iso_glb(*m, *resolved, r);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  const fs::path out = *output;
  const fs::path tmp = out.string() + ".tmp-" + std::to_string(::getpid());
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    f.close();
    if (!f) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw std::runtime_error("cannot write " + tmp.string());
    }
  }
  std::error_code ec;
  fs::rename(tmp, out, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw std::runtime_error("cannot rename " + tmp.string() + " to " + out.string() + ": " + ec.message());
  }
  std::fprintf(stderr, "isosurface: %zu triangles, %zu vertices, %d regions meshed, %zu bytes, %.3f s -> %s\n",
               r.mesh.triangle_count(), r.mesh.vertex_count(), static_cast<int>(r.regions_meshed), bytes.size(),
               seconds, out.string().c_str());
  return 0;
}

const Registration reg{"isosurface", "write an iso-surface of a dataset as binary glTF", kDescription, declare, run};

}  // namespace
}  // namespace cfdtiles::cli

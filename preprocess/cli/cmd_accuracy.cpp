// `cfdtiles-preprocess accuracy CASE OUT [OUT...]`: the error of every LoD of one or more
// datasets against every cell of the case they were built from (docs/accuracy.md).
#include <fstream>
#include <iostream>
#include <stdexcept>

#include "args.hpp"
#include "cfdtiles/accuracy/evaluate.hpp"
#include "cfdtiles/accuracy/report.hpp"
#include "command.hpp"

namespace cfdtiles::cli {
namespace {

const char* kDescription =
    "Samples every LoD of each dataset OUT at every cell centre of CASE (nearest voxel;\n"
    "trilinear with the halo, flag-aware: inferred voxels left out, weights renormalised; and\n"
    "trilinear_plain, all 8 voxels as a GPU LINEAR sampler) and reports, per field and vector\n"
    "magnitude, LoD and region class (dense/sparse): MAE, RMSE, NRMSE, max, p99 and the mean\n"
    "relative error. Several OUTs (e.g. one per encoding) are compared in one pass over the case.";

void declare(Args& a) {
  a.positional("CASE", "the OpenFOAM case the datasets were built from")
      .positional("OUT...", "one or more dataset directories")
      .value("json", "FILE", "write the full report as JSON")
      .value("markdown", "FILE", "write the Markdown table (default: print it)")
      .value("svg", "FILE", "write the plot: NRMSE and bytes against LoD, one line per dataset")
      .value("time", "T", "time directory (default: the one the first dataset was built from)")
      .value("rel-eps", "X", "relative error leaves out cells with |value| < X * range (default 1e-6)")
      .value("cache", "SIZE", "byte cap of the decoded-tile LRU, all datasets together (default 512M)")
      .value("centres", "M", "openfoam | vertex: must match the build's --centres (default openfoam)");
}

void write_file(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
  f.close();
  if (!f) throw std::runtime_error(path + ": cannot write");
}

int run(const Args& args) {
  const auto pos = args.positionals();
  if (pos.size() < 2) throw UsageError("expected CASE and at least one dataset OUT");
  accuracy::Options opt;
  opt.time = args.get("time");
  if (auto e = args.get_double("rel-eps")) {
    if (*e < 0) throw UsageError("option --rel-eps: must be >= 0");
    opt.rel_eps = *e;
  }
  if (auto c = args.get_bytes("cache")) opt.cache_bytes = *c;
  const std::string centres = args.get_or("centres", "openfoam");
  if (centres == "openfoam")
    opt.centres = foam::CentreMethod::openfoam;
  else if (centres == "vertex" || centres == "vertex-average")
    opt.centres = foam::CentreMethod::vertex_average;
  else
    throw UsageError("option --centres: expected openfoam or vertex, got '" + centres + "'");

  std::vector<std::filesystem::path> datasets(pos.begin() + 1, pos.end());
  const accuracy::Report report = accuracy::evaluate(pos[0], datasets, opt);

  if (auto j = args.get("json")) write_file(*j, accuracy::report_json(report).dump(1) + "\n");
  if (auto s = args.get("svg")) write_file(*s, accuracy::report_svg(report));
  const std::string md = accuracy::report_markdown(report);
  if (auto m = args.get("markdown"))
    write_file(*m, md);
  else
    std::cout << md;
  std::cerr << "accuracy: " << report.cells << " cells x " << datasets.size() << " dataset(s) in " << report.seconds
            << " s\n";
  return 0;
}

const Registration reg{"accuracy", "error of every LoD against every cell of the case", kDescription, declare, run};

}  // namespace
}  // namespace cfdtiles::cli

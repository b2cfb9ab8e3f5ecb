// `cfdtiles-preprocess sample OUT --quantity Q [--lod D] [--time T] [--interpolation I] [--points FILE]`:
// a dataset's values at given points, with the accuracy tool's samplers.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

#include "args.hpp"
#include "cfdtiles/accuracy/point_sampler.hpp"
#include "command.hpp"

namespace cfdtiles::cli {
namespace {

const char* kDescription =
    "Reads points, one per line as 'x y z' (spaces or commas; '#' starts a comment), and prints\n"
    "for each one line with the value of Q there (a vector's components on one line), 17\n"
    "significant digits; 'nan' where the point is outside the study area or in an empty region.\n"
    "  cfdtiles-preprocess sample OUT --quantity Q [options] < points";

void declare(Args& a) {
  a.positional("OUT", "the dataset directory")
      .value("quantity", "Q", "the quantity sampled (required)")
      .value("lod", "D", "the LoD sampled (default: the finest)")
      .value("time", "T", "a name of the manifest's times (default: the first)")
      .value("interpolation", "I",
             "nearest | linear | flag-aware (default linear: trilinear with the halo; flag-aware leaves out "
             "inferred voxels where it can)")
      .value("points", "FILE", "read the points from FILE instead of standard input")
      .value("cache", "SIZE", "byte cap of the decoded tiles kept (default 256M)");
}

std::vector<glm::dvec3> read_points(std::istream& in, const std::string& what) {
  std::vector<glm::dvec3> pts;
  std::string line;
  for (size_t n = 1; std::getline(in, line); ++n) {
    if (auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    for (char& c : line)
      if (c == ',' || c == '\t' || c == '\r') c = ' ';
    std::istringstream s(line);
    std::string token;
    std::vector<double> xyz;
    while (s >> token) xyz.push_back(parse_double("points", token));
    if (xyz.empty()) continue;
    if (xyz.size() != 3)
      throw UsageError(what + ":" + std::to_string(n) + ": expected 3 coordinates, got " + std::to_string(xyz.size()));
    pts.emplace_back(xyz[0], xyz[1], xyz[2]);
  }
  return pts;
}

int run(const Args& a) {
  if (a.positionals().size() != 1) throw UsageError("expected the dataset directory OUT");
  const auto quantity = a.get("quantity");
  if (!quantity) throw UsageError("--quantity Q is required");
  const auto method = accuracy::parse_interpolation(a.get_or("interpolation", "linear"));
  if (!method) throw UsageError("option --interpolation: expected nearest, linear or flag-aware");
  accuracy::PointSampler sampler(a.positionals()[0], a.get_bytes("cache").value_or(256ull << 20));
  const Manifest& m = sampler.manifest();
  accuracy::PointSampler::Query q;
  q.interpolation = *method;
  q.quantity = m.quantity_index(*quantity);
  if (q.quantity < 0 || *quantity == "_flags") {
    std::string names;
    for (const auto& x : m.quantities)
      if (x.kind != "flags") names += (names.empty() ? "" : ", ") + x.name;
    throw UsageError("dataset has no quantity '" + *quantity + "'; it has " + names);
  }
  if (auto lod = a.get_int("lod")) {
    if (*lod < 0 || *lod > m.max_lod)
      throw UsageError("option --lod: " + std::to_string(*lod) + " is not in 0.." + std::to_string(m.max_lod));
    q.lod = static_cast<int>(*lod);
  }
  if (auto t = a.get("time")) {
    const int64_t ti = m.time_index(*t);
    if (ti < 0) {
      std::string names;
      for (const auto& x : m.times) names += " " + x;
      throw UsageError("option --time: dataset has no time '" + *t + "'; times:" + names);
    }
    q.time = static_cast<uint32_t>(ti);
  }
  std::vector<glm::dvec3> pts;
  if (auto file = a.get("points"); file && *file != "-") {
    std::ifstream f(*file);
    if (!f) throw std::runtime_error(*file + ": cannot open");
    pts = read_points(f, *file);
  } else {
    pts = read_points(std::cin, "standard input");
  }
  std::vector<double> out;
  sampler.sample(q, pts, out);
  const size_t comps = m.quantities[static_cast<size_t>(q.quantity)].components;
  std::string text;
  char buf[32];
  for (size_t i = 0; i < pts.size(); ++i) {
    for (size_t c = 0; c < comps; ++c) {
      const double v = out[i * comps + c];
      std::snprintf(buf, sizeof buf, "%.17g", v);
      text += (c ? " " : "");
      text += std::isnan(v) ? "nan" : buf;
    }
    text += '\n';
  }
  std::cout << text;
  return 0;
}

const Registration reg{"sample", "a dataset's values at given points (the accuracy tool's samplers)", kDescription,
                       declare, run};

}  // namespace
}  // namespace cfdtiles::cli

// Benchmark of `cfdtiles-preprocess build`. For each generated case (cells x format)
// it runs the build as a child process, measures wall time and peak RSS (wait4), and reads
// the per-phase seconds from the manifest's "build" section.
//
//   bench_build [--work DIR] [--cells 1000000,8000000] [--formats binary,ascii]
//               [--region-size M] [--max-lod L] [--memory-budget 512M] [--threads N] [--keep]
//
// Goals (2-core machine): >= 2 M cells/s end to end on binary input with LoDs 0-5,
// peak RSS <= 512 MiB, RSS flat (+-20 %) from 1 M to 8 M cells.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bench_util.hpp"

namespace fs = std::filesystem;

namespace {

using cfdtiles::bench::Child;
using cfdtiles::bench::run;
using cfdtiles::bench::slurp;
using cfdtiles::bench::split;

double mcps(double cells, double s) { return s > 0 ? cells / s / 1e6 : 0; }

}  // namespace

int main(int argc, char** argv) {
  const cfdtiles::bench::Args options(
      argc, argv, {"work", "cells", "formats", "region-size", "max-lod", "memory-budget", "threads"}, {"keep"},
      "usage: bench_build [--work DIR] [--cells N,N] [--formats binary,ascii] [--region-size M]\n"
      "                   [--max-lod L] [--memory-budget SIZE] [--threads N] [--keep]\n");
  const fs::path work = options.get("work", (fs::temp_directory_path() / "cfdtiles-bench-build").string());
  const std::string cells_list = options.get("cells", "1000000,8000000"), formats = options.get("formats", "binary,ascii"),
                    region = options.get("region-size", "50"), lod = options.get("max-lod", "5"),
                    budget = options.get("memory-budget", "512M"), threads = options.get("threads", "");
  const bool keep = options.flag("keep");
  fs::create_directories(work);
  const char* head = "%-30s %9s %8s | %7s %7s %7s %7s | %10s %8s | %8s %8s %7s | %9s\n";
  std::printf(head, "case", "cells", "wall s", "read", "bin", "lod", "write", "end-to-end", "per CPU-s", "in MB",
              "out MB", "out/in", "peak RSS");
  std::printf(head, "", "", "", "Mc/s", "Mc/s", "Mc/s", "Mc/s", "Mc/s", "Mc/CPU-s", "", "", "", "MiB");
  struct Case {
    std::string name;
    fs::path dir;
    std::vector<std::string> fields;
  };
  std::vector<Case> cases;
  for (const auto& n : split(cells_list))
    for (const auto& f : split(formats)) {
      Case c{f + "-" + n, work / (f + "-" + n), {}};
      if (!fs::exists(c.dir / "system")) {
        const Child s = run({"cfdtiles-synth", c.dir.string(), "--target-cells", n, "--format", f, "--buildings", "4",
                             "--quiet", "--force"},
                            work / "synth.log");
        if (s.status != 0) {
          std::cerr << "synth failed for " << c.name << ":\n" << slurp(work / "synth.log");
          return 1;
        }
        std::fprintf(stderr, "synth %s: %.1f s\n", c.name.c_str(), s.seconds);
      }
      cases.push_back(c);
    }
  const fs::path tar = fs::path(CFDTILES_TESTDATA) / "windAroundBuildings.tar.zst";
  if (fs::exists(tar)) {
    if (!fs::exists(work / "windAroundBuildings"))
      run({"/usr/bin/tar", "--zstd", "-xf", tar.string(), "-C", work.string()}, work / "tar.log");
    cases.push_back(Case{"windAroundBuildings (ascii.gz)", work / "windAroundBuildings", {"--fields", "p,U"}});
  }
  int failures = 0;
  for (const auto& c : cases) {
    const fs::path out = work / (c.name + ".ds");
    std::vector<std::string> args{"cfdtiles-preprocess", "build", c.dir.string(), out.string(),
                                  "--region-size",       region,  "--max-lod",    lod,
                                  "--memory-budget",     budget,  "--force",      "--quiet"};
    if (!threads.empty()) args.insert(args.end(), {"--threads", threads});
    args.insert(args.end(), c.fields.begin(), c.fields.end());
    const Child b = run(args, work / "build.log");
    if (b.status != 0) {
      std::cerr << "build failed for " << c.name << ":\n" << slurp(work / "build.log");
      ++failures;
      continue;
    }
    const auto m = nlohmann::json::parse(slurp(out / "manifest.json"));
    const double cells = m["source"]["cells"].get<double>();
    const auto& s = m["build"]["seconds"];
    const double in = m["source"]["input_bytes"].get<double>(), outb = m["build"]["output_bytes"].get<double>();
    std::printf("%-30s %9.0f %8.2f | %7.2f %7.2f %7.2f %7.2f | %10.2f %8.2f | %8.1f %8.1f %7.3f | %9.1f\n",
                c.name.c_str(), cells, b.seconds, mcps(cells, s["read"]), mcps(cells, s["bin"]), mcps(cells, s["lod"]),
                mcps(cells, s["write"]), mcps(cells, b.seconds), mcps(cells, b.cpu_seconds), in / 1e6, outb / 1e6,
                in > 0 ? outb / in : 0, b.peak_rss / 1048576.0);
    std::fflush(stdout);
    if (!keep) fs::remove_all(out);
  }
  std::printf(
      "\nphase rates are cells / phase seconds (manifest build.seconds); end-to-end includes process start,\n"
      "point bounds, geometry and manifest; per CPU-s = cells / (user + system seconds) of the build process,\n"
      "the figure to trust when other jobs share the cores. Goals: >= 2 Mc/s end to end (binary), peak RSS\n"
      "<= 512 MiB, RSS flat from 1 M to 8 M cells.\n");
  return failures == 0 ? 0 : 1;
}

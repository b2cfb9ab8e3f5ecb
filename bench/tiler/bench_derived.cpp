// Benchmark of derived quantities: `cfdtiles-preprocess build --fields p,U` against
// `--fields p,U,Q,vorticity` of one generated case (cfdtiles-synth --target-cells N, binary,
// with buildings and a refined box, so that the mesh has polyhedra), alternated --runs times.
// Prints each run and the medians: wall and CPU seconds, peak RSS, and what Q and vorticity add
// as a fraction of the p,U build.
//
//   bench_derived [--work DIR] [--cells 8000000] [--runs 3] [--region-size 50] [--max-lod 5]
//                 [--memory-budget 512M] [--threads N] [--weights count]
//
// Goal: Q + vorticity add <= 1.0 x the p,U build.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "bench_util.hpp"

namespace fs = std::filesystem;
using cfdtiles::bench::Child;
using cfdtiles::bench::median;
using cfdtiles::bench::run;
using cfdtiles::bench::slurp;

int main(int argc, char** argv) {
  const cfdtiles::bench::Args options(
      argc, argv, {"work", "cells", "runs", "region-size", "max-lod", "memory-budget", "threads", "weights"}, {},
      "usage: bench_derived [--work DIR] [--cells N] [--runs R] [--region-size M] [--max-lod L]\n"
      "                     [--memory-budget SIZE] [--threads N] [--weights count|volume]\n");
  const fs::path work = options.get("work", (fs::temp_directory_path() / "cfdtiles-bench-derived").string());
  const std::string cells = options.get("cells", "8000000"), region = options.get("region-size", "50"),
                    lod = options.get("max-lod", "5"), budget = options.get("memory-budget", "512M"),
                    threads = options.get("threads", ""), weights = options.get("weights", "count");
  const int runs = options.get_int("runs", 3);
  if (runs < 1) {
    std::cerr << "bench_derived: --runs >= 1\n";
    return 2;
  }
  fs::create_directories(work);
  const fs::path c = work / ("binary-" + cells);
  if (!fs::exists(c / "system")) {
    const Child s = run({"cfdtiles-synth", c.string(), "--target-cells", cells, "--buildings", "4", "--refine-box",
                         "auto", "--quiet", "--force"},
                        work / "synth.log");
    if (s.status != 0) {
      std::cerr << "synth failed:\n" << slurp(work / "synth.log");
      return 1;
    }
    std::fprintf(stderr, "synth %s: %.1f s\n", c.filename().c_str(), s.seconds);
  }
  auto build = [&](const std::string& fields) {
    std::vector<std::string> args{"cfdtiles-preprocess", "build", c.string(), (work / "out.ds").string(), "--fields",
                                  fields, "--region-size", region, "--max-lod", lod, "--memory-budget", budget,
                                  "--weights", weights, "--force", "--quiet"};
    if (!threads.empty()) args.insert(args.end(), {"--threads", threads});
    const Child b = run(args, work / "build.log");
    if (b.status != 0) {
      std::cerr << "build failed:\n" << slurp(work / "build.log");
      std::exit(1);
    }
    return b;
  };

  std::printf("%s cells (binary, buildings, refined box; region %s m, LoD 0-%s, budget %s, weights %s), %d runs\n",
              cells.c_str(), region.c_str(), lod.c_str(), budget.c_str(), weights.c_str(), runs);
  const char* head = "%-4s %9s %9s %8s | %9s %9s %8s | %9s %9s\n";
  std::printf(head, "run", "p,U s", "CPU s", "RSS MiB", "+Q,w s", "CPU s", "RSS MiB", "added", "CPU added");
  const char* row = "%-4s %9.2f %9.2f %8.1f | %9.2f %9.2f %8.1f | %8.3fx %8.3fx\n";
  std::vector<double> base_s, base_cpu, der_s, der_cpu, added, added_cpu;
  long base_rss = 0, der_rss = 0;
  for (int r = 0; r < runs; ++r) {
    const Child a = build("p,U");
    const Child b = build("p,U,Q,vorticity");
    base_s.push_back(a.seconds);
    base_cpu.push_back(a.cpu_seconds);
    der_s.push_back(b.seconds);
    der_cpu.push_back(b.cpu_seconds);
    added.push_back((b.seconds - a.seconds) / a.seconds);
    added_cpu.push_back((b.cpu_seconds - a.cpu_seconds) / a.cpu_seconds);
    base_rss = std::max(base_rss, a.peak_rss);
    der_rss = std::max(der_rss, b.peak_rss);
    std::printf(row, std::to_string(r + 1).c_str(), a.seconds, a.cpu_seconds, a.peak_rss / 1048576.0, b.seconds,
                b.cpu_seconds, b.peak_rss / 1048576.0, added.back(), added_cpu.back());
    std::fflush(stdout);
  }
  std::printf(row, "med", median(base_s), median(base_cpu), base_rss / 1048576.0, median(der_s), median(der_cpu),
              der_rss / 1048576.0, median(added), median(added_cpu));
  std::printf(
      "\nadded = (p,U,Q,vorticity - p,U) / p,U in wall seconds (goal <= 1.0); CPU added: the same in CPU seconds\n"
      "(user + system of the build), the figure to trust when other jobs share the cores. RSS: the largest peak.\n");
  fs::remove_all(work / "out.ds");
  return 0;
}

// Benchmark of a time series: N times in one `cfdtiles-preprocess build --times all` against N
// separate builds (`--time T` each) of a generated case of --cells cells with N times
// (cfdtiles-synth --times N, binary). Runs are alternated (one series build, then the N single
// builds) --runs times; prints each run and the medians, the cost of each extra time as a
// fraction of one single-time build, and the peak RSS of the series build against that of one
// time and --memory-budget.
//
//   bench_times [--work DIR] [--cells 1000000] [--times 10] [--runs 3] [--region-size 50]
//               [--max-lod 5] [--memory-budget 512M] [--threads N]
//
// Goals: each extra time <= 0.5 x the first time's build; peak RSS within --memory-budget,
// whatever the number of times.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bench_util.hpp"
#include "cfdtiles/byte_size.hpp"

namespace fs = std::filesystem;
using cfdtiles::bench::Child;
using cfdtiles::bench::median;
using cfdtiles::bench::run;
using cfdtiles::bench::slurp;

int main(int argc, char** argv) {
  const cfdtiles::bench::Args options(
      argc, argv, {"work", "cells", "times", "runs", "region-size", "max-lod", "memory-budget", "threads"}, {},
      "usage: bench_times [--work DIR] [--cells N] [--times N] [--runs R] [--region-size M]\n"
      "                   [--max-lod L] [--memory-budget SIZE] [--threads N]\n");
  const fs::path work = options.get("work", (fs::temp_directory_path() / "cfdtiles-bench-times").string());
  const std::string cells = options.get("cells", "1000000"), region = options.get("region-size", "50"),
                    lod = options.get("max-lod", "5"), budget = options.get("memory-budget", "512M"),
                    threads = options.get("threads", "");
  const int times = options.get_int("times", 10), runs = options.get_int("runs", 3);
  if (times < 2 || runs < 1) {
    std::cerr << "bench_times: --times >= 2 and --runs >= 1\n";
    return 2;
  }
  fs::create_directories(work);
  const fs::path c = work / ("binary-" + cells + "-" + std::to_string(times) + "t");
  if (!fs::exists(c / "system")) {
    const Child s = run({"cfdtiles-synth", c.string(), "--target-cells", cells, "--buildings", "4", "--times",
                         std::to_string(times), "--quiet", "--force"},
                        work / "synth.log");
    if (s.status != 0) {
      std::cerr << "synth failed:\n" << slurp(work / "synth.log");
      return 1;
    }
    std::fprintf(stderr, "synth %s: %.1f s\n", c.filename().c_str(), s.seconds);
  }
  std::vector<std::string> common{"--region-size", region, "--max-lod", lod, "--memory-budget", budget, "--force",
                                  "--quiet"};
  if (!threads.empty()) common.insert(common.end(), {"--threads", threads});
  auto build = [&](const fs::path& out, std::vector<std::string> extra) {
    std::vector<std::string> args{"cfdtiles-preprocess", "build", c.string(), out.string()};
    args.insert(args.end(), common.begin(), common.end());
    args.insert(args.end(), extra.begin(), extra.end());
    const Child b = run(args, work / "build.log");
    if (b.status != 0) {
      std::cerr << "build failed:\n" << slurp(work / "build.log");
      std::exit(1);
    }
    return b;
  };

  std::printf("%d times of %s cells (binary, region %s m, LoD 0-%s, budget %s), %d alternating runs\n", times,
              cells.c_str(), region.c_str(), lod.c_str(), budget.c_str(), runs);
  const char* head = "%-4s %9s %9s %8s | %9s %9s %8s | %9s %9s | %9s %9s %9s\n";
  std::printf(head, "run", "series s", "CPU s", "RSS MiB", "singles s", "CPU s", "max RSS", "first s", "extra s",
              "extra/1st", "CPU ratio", "vs N sep.");
  std::vector<double> series_s, series_cpu, singles_s, singles_cpu, first_s, extra_s, ratio_v, cpu_ratio_v, speedup_v;
  long series_rss = 0, single_rss = 0;
  std::vector<double> per_time_median;
  for (int r = 0; r < runs; ++r) {
    const Child s = build(work / "series.ds", {"--times", "all"});
    const auto m = nlohmann::json::parse(slurp(work / "series.ds" / "manifest.json"));
    const auto names = m["times"].get<std::vector<std::string>>();
    const auto per_time = m["build"]["times"]["seconds"].get<std::vector<double>>();
    if (static_cast<int>(names.size()) != times) {
      std::cerr << "the series build holds " << names.size() << " times, expected " << times << "\n";
      return 1;
    }
    double walls = 0, cpus = 0;
    long rss = 0;
    for (size_t t = 0; t < names.size(); ++t) {
      const Child one = build(work / "single.ds", {"--time", names[t]});
      walls += one.seconds;
      cpus += one.cpu_seconds;
      rss = std::max(rss, one.peak_rss);
    }
    // The first time's build: the mean single build (every single build reads the mesh again).
    const double one_build = walls / times;
    const double extra = (s.seconds - one_build) / (times - 1);
    const double one_cpu = cpus / times, extra_cpu = (s.cpu_seconds - one_cpu) / (times - 1);
    series_s.push_back(s.seconds);
    series_cpu.push_back(s.cpu_seconds);
    singles_s.push_back(walls);
    singles_cpu.push_back(cpus);
    first_s.push_back(one_build);
    extra_s.push_back(extra);
    ratio_v.push_back(extra / one_build);
    cpu_ratio_v.push_back(extra_cpu / one_cpu);
    speedup_v.push_back(walls / s.seconds);
    series_rss = std::max(series_rss, s.peak_rss);
    single_rss = std::max(single_rss, rss);
    if (per_time_median.empty()) per_time_median.assign(per_time.size(), 0);
    for (size_t t = 0; t < per_time.size(); ++t) per_time_median[t] += per_time[t] / runs;
    std::printf("%-4d %9.2f %9.2f %8.1f | %9.2f %9.2f %8.1f | %9.2f %9.2f | %9.3f %9.3f %8.2fx\n", r + 1, s.seconds,
                s.cpu_seconds, s.peak_rss / 1048576.0, walls, cpus, rss / 1048576.0, one_build, extra,
                extra / one_build, extra_cpu / one_cpu, walls / s.seconds);
    std::fflush(stdout);
  }
  std::printf("%-4s %9.2f %9.2f %8.1f | %9.2f %9.2f %8.1f | %9.2f %9.2f | %9.3f %9.3f %8.2fx\n", "med",
              median(series_s), median(series_cpu), series_rss / 1048576.0, median(singles_s), median(singles_cpu),
              single_rss / 1048576.0, median(first_s), median(extra_s), median(ratio_v), median(cpu_ratio_v),
              median(speedup_v));
  std::printf("\nper-time seconds inside the series build (manifest build.times.seconds, mean of the runs):");
  for (double v : per_time_median) std::printf(" %.3f", v);
  std::printf(
      "\nseries s: one build of all %d times; singles s: the %d builds of one time each (max RSS: the largest);\n"
      "first s: their mean (one time's build, mesh included); extra s = (series - first) / (N - 1): what each\n"
      "time after the first costs; extra/1st: goal <= 0.5; CPU ratio: the same in CPU seconds (user + system of\n"
      "the children), the figure to trust when other jobs share the cores. RSS MiB: peak RSS of the series build\n"
      "(budget %s = %.0f MiB, goal: within it and no higher than one time's).\n",
      times, times, budget.c_str(), static_cast<double>(cfdtiles::parse_byte_size(budget).value_or(0)) / 1048576.0);
  fs::remove_all(work / "series.ds");
  fs::remove_all(work / "single.ds");
  return 0;
}

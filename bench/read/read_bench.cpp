// cfdtiles-bench-read CASE [--time T] [--budget MiB] [--threads N] [--vertex-average]
// Reads every piece of an OpenFOAM case the way the preprocessor does: cell centres, then
// every volScalarField/volVectorField of the time, all streamed in chunks. Prints the time
// per stage, cells/s and the peak RSS, so the reader's speed and memory bound can be checked.
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>

#include "cfdtiles/foam/case.hpp"

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

long peak_rss_mib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: cfdtiles-bench-read CASE [--time T] [--budget MiB] [--threads N] [--vertex-average]\n";
    return 2;
  }
  std::optional<std::string> time;
  cfdtiles::foam::ReadOptions opt;
  for (int i = 2; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--time" && i + 1 < argc) {
      time = argv[++i];
    } else if (a == "--budget" && i + 1 < argc) {
      opt.memory_budget = std::strtoull(argv[++i], nullptr, 10) << 20;
    } else if (a == "--threads" && i + 1 < argc) {
      opt.threads = static_cast<unsigned>(std::strtoul(argv[++i], nullptr, 10));
    } else if (a == "--vertex-average") {
      opt.centres = cfdtiles::foam::CentreMethod::vertex_average;
    } else {
      std::cerr << "unknown argument " << a << "\n";
      return 2;
    }
  }
  try {
    auto t0 = std::chrono::steady_clock::now();
    auto c = cfdtiles::foam::Case::open(argv[1]);
    std::string t = c.resolve_time(time);
    double t_open = seconds_since(t0);
    long rss_open = peak_rss_mib();
    int64_t cells = 0;
    double checksum = 0;
    auto t1 = std::chrono::steady_clock::now();
    std::vector<glm::dvec3> centres;
    for (size_t p = 0; p < c.piece_count(); ++p) {
      auto s = c.piece(p).centres(opt);
      while (s->next(centres, 1 << 16)) {
        cells += static_cast<int64_t>(centres.size());
        for (const auto& v : centres) checksum += v.x + v.y + v.z;
      }
    }
    double t_centres = seconds_since(t1);
    long rss_centres = peak_rss_mib();
    auto t2 = std::chrono::steady_clock::now();
    std::vector<double> values;
    size_t n_fields = 0;
    for (size_t p = 0; p < c.piece_count(); ++p) {
      for (const auto& f : c.piece(p).fields(t)) {
        auto s = c.piece(p).field(t, f.name);
        while (s->next(values, 1 << 16))
          for (double v : values) checksum += v;
        if (p == 0) ++n_fields;
      }
    }
    double t_fields = seconds_since(t2);
    double total = seconds_since(t0);
    std::printf("case        %s (%zu piece(s), time %s, %zu fields)\n", argv[1], c.piece_count(), t.c_str(), n_fields);
    std::printf("cells       %lld\n", static_cast<long long>(cells));
    std::printf("open        %.3f s  (peak RSS so far %ld MiB)\n", t_open, rss_open);
    std::printf("centres     %.3f s  (%.2f M cells/s; peak RSS so far %ld MiB)\n", t_centres, cells / t_centres / 1e6,
                rss_centres);
    std::printf("fields      %.3f s\n", t_fields);
    std::printf("total       %.3f s  (%.2f M cells/s incl. fields)\n", total, cells / total / 1e6);
    std::printf("peak RSS    %ld MiB  (budget %llu MiB)\n", peak_rss_mib(),
                static_cast<unsigned long long>(opt.memory_budget >> 20));
    std::printf("checksum    %.17g\n", checksum);
  } catch (const std::exception& e) {
    std::cerr << "cfdtiles-bench-read: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

// Command-line options of cfdtiles-synth and their parser.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace cfdtiles::synth {

struct Options {
  std::string out_dir;
  std::array<int, 3> cells{20, 16, 10};
  std::optional<int64_t> target_cells;
  std::array<double, 3> origin{0.0, 0.0, 0.0};
  std::array<double, 3> size{200.0, 160.0, 100.0};
  std::array<double, 3> grading{1.0, 1.0, 1.0};
  std::array<double, 3> offset{0.0, 0.0, 0.0};
  int buildings = 0;
  uint64_t seed = 1;
  // Refinement box in the --origin frame (without --offset): x0,y0,z0,x1,y1,z1.
  std::optional<std::array<double, 6>> refine_box;
  bool refine_auto = false;  // --refine-box auto: middle third in x and y, lower half in z
  bool binary = true;
  int label_bits = 32;
  int scalar_bits = 64;
  int precision = 0;  // ASCII significant digits; 0 = shortest round-trip representation
  bool gzip = false;
  int gzip_level = 1;
  int decompose = 0;  // 0 or 1: not decomposed
  std::string time = "1";
  int times = 1;  // --times N: time directories time, time+1, ..., each with its own fields
  bool zero_dir = false;
  bool fields = true;
  int64_t nan_cells = 0;
  int threads = 0;  // 0 = hardware concurrency
  bool force = false;
  bool quiet = false;
  bool help = false;
};

// The name of the k-th time directory: --time + k, as OpenFOAM would write it (shortest form).
std::string time_name(const Options& o, int k);

// Parses argv (CLI11, as every command: cfdtiles/cli_app.hpp); throws cli::UsageError with a
// message naming the option on bad input.
Options parse_options(const std::vector<std::string>& args);

// The --help text, formulas included.
std::string usage_text();

}  // namespace cfdtiles::synth

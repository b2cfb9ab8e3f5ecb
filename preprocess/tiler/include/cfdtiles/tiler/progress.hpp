#pragma once
// Progress on stderr: a redrawn bar with phase, rate and ETA on a terminal (isatty), plain
// lines every few seconds otherwise (logs, CI). Called from one thread.
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>

#include "cfdtiles/text_format.hpp"

namespace cfdtiles::build {

class Progress {
 public:
  explicit Progress(bool enabled, std::FILE* out = stderr);
  void begin(const std::string& phase, uint64_t total, const std::string& unit);
  void update(uint64_t done);  // throttled
  void end();                  // final line of the phase
  void note(const std::string& line);
  // Put before every phase's line (the time being built, "time 0.5 (3/10) ").
  void set_prefix(const std::string& prefix) { prefix_ = prefix; }

 private:
  void draw(bool final);
  bool enabled_, tty_;
  std::FILE* out_;
  std::string prefix_, phase_, unit_;
  uint64_t total_ = 0, done_ = 0;
  std::chrono::steady_clock::time_point start_, last_;
};

// "1.23 M", "456 k" for rates and counts; "12.3 MiB" for bytes; "1m 05s" for durations.
std::string human_count(double v);
using cfdtiles::human_bytes;  // shared/include/cfdtiles/text_format.hpp
std::string human_seconds(double s);

}  // namespace cfdtiles::build

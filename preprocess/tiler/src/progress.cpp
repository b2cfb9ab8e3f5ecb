#include "cfdtiles/tiler/progress.hpp"

#include <unistd.h>

#include <cmath>

namespace cfdtiles::build {
namespace {
using clock = std::chrono::steady_clock;
double seconds_since(clock::time_point t) { return std::chrono::duration<double>(clock::now() - t).count(); }
}  // namespace

std::string human_count(double v) {
  char buf[32];
  if (v >= 1e9)
    std::snprintf(buf, sizeof buf, "%.2f G", v / 1e9);
  else if (v >= 1e6)
    std::snprintf(buf, sizeof buf, "%.2f M", v / 1e6);
  else if (v >= 1e3)
    std::snprintf(buf, sizeof buf, "%.1f k", v / 1e3);
  else
    std::snprintf(buf, sizeof buf, "%.0f ", v);
  return buf;
}

std::string human_seconds(double s) {
  char buf[32];
  if (!std::isfinite(s) || s < 0) return "?";
  if (s < 60)
    std::snprintf(buf, sizeof buf, "%.1fs", s);
  else
    std::snprintf(buf, sizeof buf, "%dm %02ds", static_cast<int>(s / 60), static_cast<int>(std::fmod(s, 60)));
  return buf;
}

Progress::Progress(bool enabled, std::FILE* out)
    : enabled_(enabled), tty_(enabled && ::isatty(::fileno(out))), out_(out) {}

void Progress::begin(const std::string& phase, uint64_t total, const std::string& unit) {
  phase_ = phase;
  unit_ = unit;
  total_ = total;
  done_ = 0;
  start_ = last_ = clock::now();
}

void Progress::update(uint64_t done) {
  done_ = done;
  if (!enabled_) return;
  const double since = seconds_since(last_);
  if (since < (tty_ ? 0.1 : 5.0)) return;
  last_ = clock::now();
  draw(false);
}

void Progress::end() {
  if (total_ > 0) done_ = std::max(done_, total_);
  if (enabled_) draw(true);
}

void Progress::note(const std::string& line) {
  if (enabled_) std::fprintf(out_, "%s\n", line.c_str());
}

void Progress::draw(bool final) {
  const double t = seconds_since(start_);
  const double rate = t > 0 ? static_cast<double>(done_) / t : 0;
  const double frac = total_ > 0 ? std::min(1.0, static_cast<double>(done_) / static_cast<double>(total_)) : 0;
  const double eta = rate > 0 && total_ > done_ ? static_cast<double>(total_ - done_) / rate : 0;
  std::string line = prefix_ + phase_;
  line.push_back(' ');
  if (tty_ && total_ > 0) {
    constexpr size_t width = 28;
    const auto full = static_cast<size_t>(frac * width);
    line.push_back('[');
    line.append(full, '#');
    line.append(width - full, '.');
    line.append("] ");
  }
  const std::string when = final ? "in " + human_seconds(t) : "ETA " + human_seconds(eta);
  char buf[160];
  if (total_ > 0)
    std::snprintf(buf, sizeof buf, "%3.0f%%  %s/%s %s  %s%s/s  %s", frac * 100,
                  human_count(static_cast<double>(done_)).c_str(), human_count(static_cast<double>(total_)).c_str(),
                  unit_.c_str(), human_count(rate).c_str(), unit_.c_str(), when.c_str());
  else  // total unknown: count and rate only
    std::snprintf(buf, sizeof buf, "%s%s  %s%s/s%s%s", human_count(static_cast<double>(done_)).c_str(), unit_.c_str(),
                  human_count(rate).c_str(), unit_.c_str(), final ? "  in " : "",
                  final ? human_seconds(t).c_str() : "");
  line.append(buf);
  if (tty_)
    std::fprintf(out_, "\r\033[K%s%s", line.c_str(), final ? "\n" : "");
  else
    std::fprintf(out_, "%s\n", line.c_str());
  std::fflush(out_);
}

}  // namespace cfdtiles::build

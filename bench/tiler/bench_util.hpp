#pragma once
// What the build benchmarks share: their command line (CLI11, as every command's), a
// program of the build run as a child process (output to a log file) with its wall and CPU
// seconds and peak RSS (wait4), and small text helpers.
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "cfdtiles/cli_app.hpp"

namespace cfdtiles::bench {

struct Child {
  int status = -1;
  double seconds = 0;      // wall
  double cpu_seconds = 0;  // user + system: meaningful even when other jobs share the cores
  long peak_rss = 0;
};

// argv[0]: an absolute path or a program in CFDTILES_BIN_DIR.
inline Child run(std::vector<std::string> argv, const std::filesystem::path& log) {
  if (argv[0].front() != '/') argv[0] = std::string(CFDTILES_BIN_DIR) + "/" + argv[0];
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    std::vector<char*> args;
    for (auto& a : argv) args.push_back(a.data());
    args.push_back(nullptr);
    ::execv(args[0], args.data());
    ::_exit(127);
  }
  int status = 0;
  struct rusage ru {};
  ::wait4(pid, &status, 0, &ru);
  Child c;
  c.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  c.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  c.peak_rss = ru.ru_maxrss * 1024L;
  c.cpu_seconds = static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
                  static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec) / 1e6;
  return c;
}

// "--name value" (or "--name=value") for the names in `valued`, "--name" for those in `flags`,
// parsed as every command does (cfdtiles/cli_app.hpp); --help prints the options, anything else
// prints the error and exits 2.
class Args {
 public:
  Args(int argc, char** argv, const std::set<std::string>& valued, const std::set<std::string>& flags,
       const char* usage)
      : app_(usage, argc > 0 ? argv[0] : "bench") {
    cli::configure(app_);
    for (const auto& name : valued) app_.add_option("--" + name, values_[name]);
    for (const auto& name : flags) app_.add_flag("--" + name);
    try {
      if (!cli::parse(app_, std::vector<std::string>(argv + std::min(argc, 1), argv + argc))) {
        std::cout << app_.help();
        std::exit(0);
      }
    } catch (const cli::UsageError& e) {
      std::cerr << e.what() << "\n" << app_.help();
      std::exit(2);
    }
  }
  std::string get(const std::string& name, const std::string& fallback) const {
    return app_.count("--" + name) ? values_.at(name) : fallback;
  }
  int get_int(const std::string& name, int fallback) const {
    return app_.count("--" + name) ? std::atoi(values_.at(name).c_str()) : fallback;
  }
  bool flag(const std::string& name) const { return app_.count("--" + name) > 0; }

 private:
  CLI::App app_;
  std::map<std::string, std::string> values_;  // CLI11 writes here; std::map keeps addresses
};

inline double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n == 0 ? 0 : n % 2 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
}

inline std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string item; std::getline(in, item, ',');) out.push_back(item);
  return out;
}

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace cfdtiles::bench

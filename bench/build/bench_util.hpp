#pragma once
// What the build benchmarks share: their command line (--name value options and flags), a
// program of the build run as a child process (output to a log file) with its wall and CPU
// seconds and peak RSS (wait4), and small text helpers.
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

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

// "--name value" for the names in `valued`, "--name" for those in `flags`; anything else
// prints `usage` and exits 2.
class Args {
 public:
  Args(int argc, char** argv, const std::set<std::string>& valued, const std::set<std::string>& flags,
       const char* usage) {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      const std::string name = a.rfind("--", 0) == 0 ? a.substr(2) : std::string();
      if (flags.count(name)) {
        flags_.insert(name);
      } else if (valued.count(name) && i + 1 < argc) {
        values_[name] = argv[++i];
      } else {
        std::cerr << usage;
        std::exit(2);
      }
    }
  }
  std::string get(const std::string& name, const std::string& fallback) const {
    auto it = values_.find(name);
    return it == values_.end() ? fallback : it->second;
  }
  int get_int(const std::string& name, int fallback) const {
    auto it = values_.find(name);
    return it == values_.end() ? fallback : std::atoi(it->second.c_str());
  }
  bool flag(const std::string& name) const { return flags_.count(name) > 0; }

 private:
  std::map<std::string, std::string> values_;
  std::set<std::string> flags_;
};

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

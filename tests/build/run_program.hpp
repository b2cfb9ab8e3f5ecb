#pragma once
// Runs a program of the build as a child process for the CLI tests: stdout and stderr go to
// files in `logs`, and the outcome carries them with the exit status and the peak RSS.
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "test_cells.hpp"

namespace cfdtiles::build {

struct Outcome {
  int status = -1;
  std::string out, err;
  long peak_rss = 0;
};

// Runs a program: argv[0] is an absolute path or the name of a program in CFDTILES_BIN_DIR.
// on_start(pid) runs in the parent after the fork (used to send SIGINT).
inline Outcome run(std::vector<std::string> argv, const std::filesystem::path& logs,
                   const std::function<void(pid_t)>& on_start = {}) {
  if (argv[0].front() != '/') argv[0] = std::string(CFDTILES_BIN_DIR) + "/" + argv[0];
  const std::filesystem::path out = logs / "stdout.txt", err = logs / "stderr.txt";
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int o = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int e = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(o, 1);
    ::dup2(e, 2);
    std::vector<char*> args;
    for (auto& a : argv) args.push_back(a.data());
    args.push_back(nullptr);
    ::execv(args[0], args.data());
    ::_exit(127);
  }
  if (on_start) on_start(pid);
  int status = 0;
  struct rusage ru {};
  ::wait4(pid, &status, 0, &ru);
  Outcome r;
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = testing::read_file(out);
  r.err = testing::read_file(err);
  r.peak_rss = ru.ru_maxrss * 1024L;
  return r;
}

}  // namespace cfdtiles::build

#pragma once
// The one way tests start processes: a program of the build (or any path) as a child, its
// stdout and stderr in files, waited for with a deadline, killed when the test is done with
// it; and, for the tests that need a pipe or a redirection, a shell command line.
#include <sys/types.h>

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace cfdtiles::testing {

std::filesystem::path bin(const std::string& name);  // CFDTILES_BIN_DIR/name

std::string read_text(const std::filesystem::path& p);

class Child {
 public:
  // argv[0] is a path, or the name of a program in CFDTILES_BIN_DIR. stdout and stderr go to
  // log_prefix.out and log_prefix.err, stdin comes from stdin_file.
  Child(std::vector<std::string> argv, const std::filesystem::path& log_prefix,
        const std::filesystem::path& stdin_file = "/dev/null");
  ~Child();  // SIGKILL + reap if still running
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;
  pid_t pid() const { return pid_; }
  // Exit status, 128+signal when killed by one, -1 if still running after timeout_ms.
  int wait(int timeout_ms);
  bool running();
  void kill(int sig);
  std::string out() const;
  std::string err() const;
  const std::filesystem::path& log_prefix() const { return log_; }
  long peak_rss() const { return peak_rss_; }  // bytes, once it has exited

 private:
  pid_t pid_ = -1;
  int status_ = -1;
  long peak_rss_ = 0;
  std::filesystem::path log_;
};

struct Outcome {
  int status = -1;  // exit status, 128+signal, -1 when killed at the deadline
  std::string out, err;
  long peak_rss = 0;
};

struct RunOptions {
  std::filesystem::path log_prefix;  // empty: a private temporary one, removed after
  std::filesystem::path stdin_file = "/dev/null";
  int timeout_ms = 600000;
  std::function<void(pid_t)> on_start;  // runs once the child exists (e.g. to signal it)
};

// Runs to completion (killed at the deadline).
Outcome run(std::vector<std::string> argv, const RunOptions& options = {});

// `/bin/sh -c command` to completion: for pipes, redirections and shell-quoted argument lists.
Outcome run_shell(const std::string& command, const RunOptions& options = {});

// Runs `body` in a forked copy of the test process and waits: its return value as the exit
// status (128+signal when one killed it) and its peak RSS, apart from the test's own memory.
Outcome run_in_child(const std::function<int()>& body);

}  // namespace cfdtiles::testing

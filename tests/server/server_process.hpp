#pragma once
// Runs the real cfdtiles-serve binary (a testing::Child, tests/support/subprocess.hpp) on an
// ephemeral port and reads the port from its "listening on http://HOST:PORT/" line.
#include <sys/types.h>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "subprocess.hpp"

namespace cfdtiles::test {

std::filesystem::path serve_binary();  // CFDTILES_BIN_DIR/cfdtiles-serve

class ServerProcess {
 public:
  // Starts `cfdtiles-serve --port 0 ARGS...`; throws std::runtime_error (with its stderr) if
  // it exits or prints no port within 10 s.
  explicit ServerProcess(const std::vector<std::string>& args);
  ~ServerProcess();  // SIGKILL if still running
  ServerProcess(const ServerProcess&) = delete;
  ServerProcess& operator=(const ServerProcess&) = delete;
  uint16_t port() const { return port_; }
  pid_t pid() const { return stopped_ ? -1 : child_->pid(); }
  // Sends `sig` and waits up to timeout_ms: the exit status (>= 0), 128+signal if killed
  // by one, or -1 if it did not exit (it is then killed).
  int stop(int sig, int timeout_ms = 10000);
  std::string stderr_text() const;

 private:
  std::filesystem::path log_;
  std::unique_ptr<cfdtiles::testing::Child> child_;
  bool stopped_ = false;
  uint16_t port_ = 0;
};

// Runs cfdtiles-serve with ARGS to completion (it is expected to refuse to start): exit
// status and stderr. Killed (status -1) if still running after timeout_ms.
struct RunResult {
  int status = -1;
  std::string stderr_text;
  std::string stdout_text;
};
RunResult run_serve(const std::vector<std::string>& args, int timeout_ms = 10000);

}  // namespace cfdtiles::test

#pragma once
// Runs a program of the build as a child process for the CLI tests (tests/support/
// subprocess.hpp): stdout and stderr go to files in `logs`, and the outcome carries them with
// the exit status and the peak RSS.
#include <sys/types.h>

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "subprocess.hpp"
#include "test_cells.hpp"

namespace cfdtiles::build {

using cfdtiles::testing::Outcome;

// Runs a program: argv[0] is an absolute path or the name of a program in CFDTILES_BIN_DIR.
// on_start(pid) runs in the parent once the child exists (used to send SIGINT).
inline Outcome run(std::vector<std::string> argv, const std::filesystem::path& logs,
                   const std::function<void(pid_t)>& on_start = {}) {
  cfdtiles::testing::RunOptions o;
  o.log_prefix = logs / "run";
  o.on_start = on_start;
  return cfdtiles::testing::run(std::move(argv), o);
}

}  // namespace cfdtiles::build

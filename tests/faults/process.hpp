#pragma once
// Child processes for the fault tests (tests/support/subprocess.hpp) and the synth + build
// commands the tests share.
#include <filesystem>
#include <string>
#include <vector>

#include "subprocess.hpp"

namespace cfdtiles::faults {

using cfdtiles::testing::bin;
using cfdtiles::testing::Child;
using cfdtiles::testing::read_text;

// Runs to completion (killed after timeout_ms): exit status; output in log_prefix.*.
inline int run(const std::vector<std::string>& argv, const std::filesystem::path& log_prefix, int timeout_ms = 60000) {
  cfdtiles::testing::RunOptions o;
  o.log_prefix = log_prefix;
  o.timeout_ms = timeout_ms;
  return cfdtiles::testing::run(argv, o).status;
}

// cfdtiles-preprocess build CASE OUT with the arguments every fault test uses.
std::vector<std::string> build_argv(const std::filesystem::path& case_dir, const std::filesystem::path& out,
                                    const std::vector<std::string>& extra = {}, int max_lod = 3);

}  // namespace cfdtiles::faults

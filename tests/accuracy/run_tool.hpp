#pragma once
// Helpers for tests that run the real binaries (cfdtiles-synth, cfdtiles-preprocess) from
// CFDTILES_BIN_DIR in a private temporary directory.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

namespace cfdtiles::testing {

struct ToolResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr together
};

// Runs `CFDTILES_BIN_DIR/<tool> <args>` through the shell (args are pasted as is).
ToolResult run_tool(const std::string& tool, const std::string& args);

// A fresh directory under the system temp dir, removed when the object dies.
class TempDir {
 public:
  explicit TempDir(const std::string& tag);
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& s) const { return path_ / s; }

 private:
  std::filesystem::path path_;
};

nlohmann::json read_json(const std::filesystem::path& file);

// 'path' for the shell (paths here never contain a quote).
std::string shell_quote(const std::filesystem::path& p);

// `cfdtiles-synth DIR -q --force ARGS`; throws std::runtime_error with the output on failure.
void synth_case(const std::filesystem::path& dir, const std::string& args);
// `cfdtiles-preprocess build CASE OUT --force ARGS` (progress off); returns the result, not checked.
ToolResult build_dataset(const std::filesystem::path& case_dir, const std::filesystem::path& out,
                         const std::string& args);
// `cfdtiles-preprocess accuracy CASE OUT... --json FILE`; returns the parsed JSON, throws on failure.
nlohmann::json run_accuracy(const std::filesystem::path& case_dir, const std::string& datasets,
                            const std::filesystem::path& json_file, const std::string& extra = "");

// Summary of one metric/LoD/method/class from an accuracy JSON of a single dataset.
const nlohmann::json& accuracy_entry(const nlohmann::json& report, const std::string& metric, int lod,
                                     const std::string& method = "trilinear", const std::string& cls = "all",
                                     size_t dataset = 0);

}  // namespace cfdtiles::testing

#include "run_tool.hpp"

#include <unistd.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <stdexcept>

#include "subprocess.hpp"

namespace cfdtiles::testing {

ToolResult run_tool(const std::string& tool, const std::string& args) {
  const Outcome o = run_shell(bin(tool).string() + " " + args + " 2>&1");
  return ToolResult{o.status, o.out};
}

TempDir::TempDir(const std::string& tag) {
  static int counter = 0;
  path_ = std::filesystem::temp_directory_path() /
          ("cfdtiles-acc-" + tag + "-" + std::to_string(getpid()) + "-" + std::to_string(counter++));
  std::filesystem::remove_all(path_);
  std::filesystem::create_directories(path_);
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

nlohmann::json read_json(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error(file.string() + ": cannot open");
  return nlohmann::json::parse(in);
}

// Built by appending: GCC 12 -O3 warns falsely (-Wrestrict) on "'" + s.
std::string shell_quote(const std::filesystem::path& p) {
  std::string q(1, '\'');
  q += p.string();
  q += '\'';
  return q;
}

void synth_case(const std::filesystem::path& dir, const std::string& args) {
  const ToolResult r = run_tool("cfdtiles-synth", shell_quote(dir) + " -q --force " + args);
  if (r.exit_code != 0) throw std::runtime_error("cfdtiles-synth " + args + " failed:\n" + r.output);
}

ToolResult build_dataset(const std::filesystem::path& case_dir, const std::filesystem::path& out,
                         const std::string& args) {
  return run_tool("cfdtiles-preprocess",
                  "build " + shell_quote(case_dir) + " " + shell_quote(out) + " --force --quiet " + args);
}

nlohmann::json run_accuracy(const std::filesystem::path& case_dir, const std::string& datasets,
                            const std::filesystem::path& json_file, const std::string& extra) {
  const ToolResult r = run_tool("cfdtiles-preprocess", "accuracy " + shell_quote(case_dir) + " " + datasets +
                                                           " --json " + shell_quote(json_file) + " --markdown " +
                                                           shell_quote(json_file.string() + ".md") + " " + extra);
  if (r.exit_code != 0) throw std::runtime_error("accuracy failed:\n" + r.output);
  return read_json(json_file);
}

const nlohmann::json& accuracy_entry(const nlohmann::json& report, const std::string& metric, int lod,
                                     const std::string& method, const std::string& cls, size_t dataset) {
  for (const auto& m : report.at("datasets").at(dataset).at("metrics"))
    if (m.at("name") == metric) return m.at("lods").at(lod).at(method).at(cls);
  throw std::runtime_error("accuracy report has no metric " + metric);
}

}  // namespace cfdtiles::testing

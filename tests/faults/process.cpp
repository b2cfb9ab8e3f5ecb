#include "process.hpp"

namespace cfdtiles::faults {

std::vector<std::string> build_argv(const std::filesystem::path& case_dir, const std::filesystem::path& out,
                                    const std::vector<std::string>& extra, int max_lod) {
  std::vector<std::string> a{bin("cfdtiles-preprocess").string(),
                             "build",
                             case_dir.string(),
                             out.string(),
                             "--region-size",
                             "25",
                             "--max-lod",
                             std::to_string(max_lod),
                             "--threads",
                             "2"};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

}  // namespace cfdtiles::faults

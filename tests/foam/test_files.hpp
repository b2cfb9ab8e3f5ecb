#pragma once
// Small helpers for the reader tests: a temp directory that cleans up after itself, and
// writing plain or gzip files.
#include <zlib.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <string>

namespace cfdtiles::foam::testing {

class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    path_ =
        std::filesystem::temp_directory_path() / ("cfdtiles-foam-test-" + std::to_string(rd()) + std::to_string(rd()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& s) const { return path_ / s; }

 private:
  std::filesystem::path path_;
};

inline void write_file(const std::filesystem::path& p, const std::string& bytes, bool gz = false) {
  std::filesystem::create_directories(p.parent_path());
  if (gz) {
    gzFile f = gzopen((p.string() + ".gz").c_str(), "wb");
    gzwrite(f, bytes.data(), static_cast<unsigned>(bytes.size()));
    gzclose(f);
    return;
  }
  std::ofstream(p, std::ios::binary) << bytes;
}

}  // namespace cfdtiles::foam::testing

#pragma once
// Static files from the web root (--web). Paths arrive already split and percent-decoded
// (split_path refuses '..', '.', encoded '/', '\\', NUL); here the joined path is resolved
// with realpath and must still lie under the canonical root, so a symlink cannot lead out
// of it. Dot files are not served and directories are never listed.
#include <ctime>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "cfdtiles/server/body.hpp"

namespace cfdtiles::server {

// MIME type from the file name's extension (application/octet-stream when unknown).
std::string_view mime_type(std::string_view filename);

struct StaticFile {
  std::shared_ptr<const FileHandle> file;
  uint64_t size = 0;
  std::time_t mtime = 0;
  std::string etag;  // "\"<mtime ns hex>-<size hex>\""
  std::string_view mime;
};

struct StaticLookup {
  enum Kind { found, redirect, missing } kind = missing;
  StaticFile file;  // when found
};

class StaticFiles {
 public:
  // nullopt + error if root is not a readable directory.
  static std::optional<StaticFiles> open(const std::filesystem::path& root, std::string& error);
  // segments: from split_path ("" last = trailing slash). `redirect` means a directory was
  // named without its trailing slash.
  StaticLookup find(const std::vector<std::string>& segments) const;
  const std::string& root() const { return root_; }

 private:
  std::string root_;  // canonical, no trailing '/'
};

}  // namespace cfdtiles::server

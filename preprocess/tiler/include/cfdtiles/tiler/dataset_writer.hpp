#pragma once
// The dataset directory's life cycle: everything is written into OUT.tmp-<pid>/ (a sibling
// of OUT, so the final rename is atomic); commit() renames it to OUT. Until then the
// destructor removes the temporary directory, so an exception, a full disk or an
// interrupted run leaves nothing that looks like a dataset. An existing OUT is replaced only
// with `force`, and only if it is a dataset (has manifest.json) or an empty directory; while
// a build is to replace it, it holds a lock on it (flock), so a second build (a concurrent
// --append, whose result would otherwise drop the first one's times) is refused.
#include <cstdint>
#include <filesystem>
#include <string>

namespace cfdtiles::build {

class DatasetWriter {
 public:
  DatasetWriter(const std::filesystem::path& out, bool force);
  ~DatasetWriter();
  DatasetWriter(const DatasetWriter&) = delete;
  DatasetWriter& operator=(const DatasetWriter&) = delete;

  const std::filesystem::path& out() const { return out_; }
  const std::filesystem::path& temp_dir() const { return temp_; }
  // Writes `name` (e.g. manifest.json) into the temporary directory and fsyncs it.
  void write_file(const std::string& name, const std::string& text);
  // Moves the temporary directory into place (replacing an old dataset when forced).
  void commit();

 private:
  std::filesystem::path out_, temp_;
  bool force_;
  bool committed_ = false;
  int lock_fd_ = -1;  // OUT, flock'ed while this writer is to replace it
};

}  // namespace cfdtiles::build

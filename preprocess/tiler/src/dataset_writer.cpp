#include "cfdtiles/tiler/dataset_writer.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <stdio.h>  // renameat2, RENAME_EXCHANGE (glibc >= 2.28)
#include <unistd.h>

#include <signal.h>

#include <cerrno>
#include <charconv>
#include <span>
#include <stdexcept>
#include <system_error>

#include "cfdtiles/tiler/scratch_file.hpp"

namespace cfdtiles::build {
namespace fs = std::filesystem;
namespace {

fs::path normalised(const fs::path& p) {
  fs::path n = fs::absolute(p).lexically_normal();
  if (n.filename().empty()) n = n.parent_path();  // "out/" -> "out"
  return n;
}

bool replaceable(const fs::path& p) {
  std::error_code ec;
  if (!fs::is_directory(p, ec)) return false;
  return fs::exists(p / "manifest.json", ec) || fs::is_empty(p, ec);
}

void fsync_dir(const fs::path& dir) {
  int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;  // best effort: the rename itself already happened
  ::fsync(fd);
  ::close(fd);
}

// A build killed with SIGKILL cannot clean up: its OUT.tmp-<pid> (or OUT.old-<pid>) stays
// beside OUT, possibly holding gigabytes of scratch. The next build of the same OUT removes
// those whose process no longer exists (same host assumed, as for the pid in the name).
void remove_orphans(const fs::path& out) {
  std::error_code ec;
  const std::string stem = out.filename().string();
  for (const auto& entry : fs::directory_iterator(out.parent_path(), ec)) {
    const std::string name = entry.path().filename().string();
    for (const char* tag : {".tmp-", ".old-"}) {
      const std::string prefix = stem + tag;
      if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) continue;
      long pid = 0;
      const char* b = name.data() + prefix.size();
      const char* e = name.data() + name.size();
      auto [p, err] = std::from_chars(b, e, pid);
      if (err != std::errc() || p != e || pid <= 0) continue;
      if (::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH) {
        // An OUT.old-<pid> with no OUT is the old dataset of a swap killed half-way: restore it.
        if (tag[1] == 'o' && !fs::exists(fs::symlink_status(out, ec))) {
          fs::rename(entry.path(), out, ec);
          if (!ec) continue;
        }
        fs::remove_all(entry.path(), ec);
      }
    }
  }
}

}  // namespace

DatasetWriter::DatasetWriter(const fs::path& out, bool force) : out_(normalised(out)), force_(force) {
  remove_orphans(out_);  // first: it may restore OUT from a swap killed half-way
  std::error_code ec;
  if (fs::exists(fs::symlink_status(out_, ec))) {
    if (!force_) throw std::runtime_error(out_.string() + " already exists (use --force to replace it)");
    if (!replaceable(out_))
      throw std::runtime_error("refusing to replace " + out_.string() +
                               ": it is not a cfdtiles dataset (no manifest.json) and not an empty directory");
    lock_fd_ = ::open(out_.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (lock_fd_ >= 0 && ::flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
      ::close(lock_fd_);
      lock_fd_ = -1;
      throw std::runtime_error(out_.string() + " is being replaced by another build; run again when it has finished");
    }
  }
  temp_ = out_;
  temp_ += ".tmp-" + std::to_string(::getpid());
  fs::remove_all(temp_, ec);  // a leftover of a crashed run with a recycled pid
  if (!fs::create_directory(temp_, ec) || ec)
    throw std::runtime_error("cannot create the output directory " + temp_.string() + ": " +
                             (ec ? ec.message() : std::string("it exists")));
}

DatasetWriter::~DatasetWriter() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(temp_, ec);
  }
  if (lock_fd_ >= 0) ::close(lock_fd_);  // releases the flock
}

void DatasetWriter::write_file(const std::string& name, const std::string& text) {
  ScratchFile f(temp_ / name, ScratchFile::Mode::create);
  f.write(std::span(reinterpret_cast<const uint8_t*>(text.data()), text.size()));
  f.fsync();
  f.close();
}

void DatasetWriter::commit() {
  fsync_dir(temp_);
  std::error_code ec;
  if (fs::exists(fs::symlink_status(out_, ec))) {
    if (!force_ || !replaceable(out_))
      throw std::runtime_error(out_.string() + " appeared while building; not replaced");
    // One atomic exchange: at every instant OUT is either the old or the new dataset, even
    // under kill -9. Afterwards temp_ holds the old dataset, which is removed.
    if (::renameat2(AT_FDCWD, temp_.c_str(), AT_FDCWD, out_.c_str(), RENAME_EXCHANGE) == 0) {
      committed_ = true;
      fs::remove_all(temp_, ec);
      fsync_dir(out_.parent_path());
      return;
    }
    // The file system cannot exchange (EINVAL): two renames, with OUT.old-<pid> in between
    // (remove_orphans() restores it if a kill falls between them).
    fs::path old = out_;
    old += ".old-" + std::to_string(::getpid());
    fs::remove_all(old, ec);
    fs::rename(out_, old, ec);
    if (ec) throw std::runtime_error("cannot move the old dataset " + out_.string() + " aside: " + ec.message());
    fs::rename(temp_, out_, ec);
    if (ec) {
      std::error_code ec2;
      fs::rename(old, out_, ec2);  // put the old dataset back
      throw std::runtime_error("cannot rename " + temp_.string() + " to " + out_.string() + ": " + ec.message());
    }
    committed_ = true;
    fs::remove_all(old, ec);
  } else {
    fs::rename(temp_, out_, ec);
    if (ec) throw std::runtime_error("cannot rename " + temp_.string() + " to " + out_.string() + ": " + ec.message());
    committed_ = true;
  }
  fsync_dir(out_.parent_path());
}

}  // namespace cfdtiles::build

#include "cfdtiles/tiler/scratch_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <string>
#include <system_error>

#include "cfdtiles/fd_io.hpp"

namespace cfdtiles::build {

void throw_file_error(int err, const char* what, const std::filesystem::path& path) {
  throw std::system_error(err, std::generic_category(), std::string(what) + " " + path.string());
}

ScratchFile::ScratchFile(const std::filesystem::path& path, Mode mode) : path_(path) {
  int flags = O_CLOEXEC;
  switch (mode) {
    case Mode::create:
      flags |= O_RDWR | O_CREAT | O_TRUNC;
      break;
    case Mode::append:
      flags |= O_WRONLY | O_CREAT | O_APPEND;
      break;
    case Mode::read:
      flags |= O_RDONLY;
      break;
  }
  fd_ = ::open(path.c_str(), flags, 0644);
  if (fd_ < 0) throw_file_error(errno, "cannot open", path);
}

ScratchFile::~ScratchFile() {
  if (fd_ >= 0) ::close(fd_);
}

ScratchFile::ScratchFile(ScratchFile&& o) noexcept : fd_(o.fd_), path_(std::move(o.path_)) { o.fd_ = -1; }

ScratchFile& ScratchFile::operator=(ScratchFile&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = o.fd_;
    path_ = std::move(o.path_);
    o.fd_ = -1;
  }
  return *this;
}

void ScratchFile::write(std::span<const uint8_t> bytes) {
  const fd_io::IoResult r = fd_io::write_full(fd_, bytes.data(), bytes.size());
  if (!r.ok()) throw_file_error(r.error, "cannot write", path_);
}

void ScratchFile::pwrite(std::span<const uint8_t> bytes, uint64_t offset) {
  const fd_io::IoResult r = fd_io::pwrite_full(fd_, bytes.data(), bytes.size(), offset);
  if (!r.ok()) throw_file_error(r.error, "cannot write", path_);
}

size_t ScratchFile::read(std::span<uint8_t> out) {
  const fd_io::IoResult r = fd_io::read_full(fd_, out.data(), out.size());
  if (!r.ok()) throw_file_error(r.error, "cannot read", path_);
  return r.bytes;
}

void ScratchFile::pread(std::span<uint8_t> out, uint64_t offset) const {
  const fd_io::IoResult r = fd_io::pread_full(fd_, out.data(), out.size(), offset);
  if (!r.ok()) throw_file_error(r.error, "cannot read", path_);
  if (r.bytes != out.size()) throw_file_error(EIO, "unexpected end of scratch file", path_);
}

void ScratchFile::fsync() {
  if (::fsync(fd_) != 0) throw_file_error(errno, "cannot fsync", path_);
}

void ScratchFile::close() {
  if (fd_ >= 0) {
    int rc = ::close(fd_);
    fd_ = -1;
    if (rc != 0) throw_file_error(errno, "cannot close", path_);
  }
}

}  // namespace cfdtiles::build

#include "cfdtiles/build/scratch_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <string>
#include <system_error>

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
  const uint8_t* p = bytes.data();
  size_t left = bytes.size();
  while (left > 0) {
    ssize_t n = ::write(fd_, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw_file_error(errno, "cannot write", path_);
    }
    if (n == 0) throw_file_error(ENOSPC, "cannot write", path_);
    p += n;
    left -= static_cast<size_t>(n);
  }
}

void ScratchFile::pwrite(std::span<const uint8_t> bytes, uint64_t offset) {
  const uint8_t* p = bytes.data();
  size_t left = bytes.size();
  while (left > 0) {
    ssize_t n = ::pwrite(fd_, p, left, static_cast<off_t>(offset));
    if (n < 0) {
      if (errno == EINTR) continue;
      throw_file_error(errno, "cannot write", path_);
    }
    if (n == 0) throw_file_error(ENOSPC, "cannot write", path_);
    p += n;
    offset += static_cast<uint64_t>(n);
    left -= static_cast<size_t>(n);
  }
}

size_t ScratchFile::read(std::span<uint8_t> out) {
  size_t got = 0;
  while (got < out.size()) {
    ssize_t n = ::read(fd_, out.data() + got, out.size() - got);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw_file_error(errno, "cannot read", path_);
    }
    if (n == 0) break;
    got += static_cast<size_t>(n);
  }
  return got;
}

void ScratchFile::pread(std::span<uint8_t> out, uint64_t offset) const {
  size_t got = 0;
  while (got < out.size()) {
    ssize_t n = ::pread(fd_, out.data() + got, out.size() - got, static_cast<off_t>(offset + got));
    if (n < 0) {
      if (errno == EINTR) continue;
      throw_file_error(errno, "cannot read", path_);
    }
    if (n == 0) throw_file_error(EIO, "unexpected end of scratch file", path_);
    got += static_cast<size_t>(n);
  }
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

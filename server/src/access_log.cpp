#include "access_log.hpp"

#include <cerrno>
#include <cstring>

namespace cfdtiles::server {

std::unique_ptr<AccessLog> AccessLog::open(const std::string& where, std::string& error) {
  if (where == "-") return std::unique_ptr<AccessLog>(new AccessLog(stdout, false));
  std::FILE* f = std::fopen(where.c_str(), "a");
  if (!f) {
    error = "--access-log " + where + ": " + std::strerror(errno);
    return nullptr;
  }
  return std::unique_ptr<AccessLog>(new AccessLog(f, true));
}

AccessLog::~AccessLog() {
  if (file_ && owned_) std::fclose(file_);
}

void AccessLog::write(std::string_view method, std::string_view target, int status, uint64_t bytes, int64_t micros) {
  std::string line;
  line.reserve(method.size() + target.size() + 48);
  line.append(method).push_back(' ');
  for (unsigned char c : target) {
    if (c <= 0x20 || c >= 0x7f || c == '\\') {
      char buf[5];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      line += buf;
    } else {
      line.push_back(static_cast<char>(c));
    }
  }
  line += ' ' + std::to_string(status) + ' ' + std::to_string(bytes) + ' ' + std::to_string(micros) + '\n';
  std::lock_guard lock(mu_);
  std::fwrite(line.data(), 1, line.size(), file_);
  std::fflush(file_);
}

}  // namespace cfdtiles::server

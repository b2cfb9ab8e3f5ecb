#pragma once
// Optional access log: one line per request, "METHOD TARGET STATUS BYTES MICROSECONDS".
// Control and non-ASCII bytes of the target are escaped so a client cannot forge lines.
#include <cstdio>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>

namespace cfdtiles::server {

class AccessLog {
 public:
  // "-" logs to stdout; nullptr + error if the file cannot be opened for appending.
  static std::unique_ptr<AccessLog> open(const std::string& where, std::string& error);
  AccessLog(const AccessLog&) = delete;
  AccessLog& operator=(const AccessLog&) = delete;
  ~AccessLog();
  void write(std::string_view method, std::string_view target, int status, uint64_t bytes, int64_t micros);

 private:
  AccessLog(std::FILE* f, bool owned) : file_(f), owned_(owned) {}
  std::mutex mu_;
  std::FILE* file_;
  bool owned_;
};

}  // namespace cfdtiles::server

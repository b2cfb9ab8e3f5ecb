// Writing one OpenFOAM file: plain or gzip output, the FoamFile header, and list payloads in ASCII or
// binary (raw little-endian bytes between parentheses, as OpenFOAM writes them).
#pragma once

#include <zlib.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace cfdtiles::synth {

struct FoamFormat {
  bool binary = true;
  int label_bytes = 4;
  int scalar_bytes = 8;
  int precision = 0;  // ASCII significant digits, 0 = shortest round-trip
  bool gzip = false;
  int gzip_level = 1;
};

// Buffered output file; with gzip it writes path + ".gz". Throws std::runtime_error naming the file.
class OutFile {
 public:
  OutFile(const std::filesystem::path& path, const FoamFormat& fmt);
  ~OutFile();
  OutFile(const OutFile&) = delete;
  OutFile& operator=(const OutFile&) = delete;

  void put(std::string_view s) { append(s.data(), s.size()); }
  void append(const void* data, size_t n) {
    if (buf_.size() + n > kBuf) flush(false);
    if (n > kBuf) return write_out(data, n);
    const size_t at = buf_.size();
    buf_.resize(at + n);
    std::memcpy(buf_.data() + at, data, n);
  }
  // Finishes the file; returns its size on disk.
  uint64_t close();
  const FoamFormat& format() const { return fmt_; }

  // List items in the file's format.
  void label(int64_t v);
  void scalar(double v);
  void vector(double x, double y, double z);
  void begin_list(int64_t n);   // "n\n(" (binary) or "n\n(\n" (ascii)
  void end_list();              // ")" (binary) or ")\n" (ascii)
  void label_ascii(int64_t v);  // label followed by nothing (for faceList entries)

 private:
  static constexpr size_t kBuf = 1 << 20;
  void flush(bool finish);
  void write_out(const void* data, size_t n);
  void ascii_scalar(double v);

  std::filesystem::path path_;
  FoamFormat fmt_;
  FILE* file_ = nullptr;
  bool deflating_ = false;
  z_stream z_{};
  std::vector<char> buf_, zbuf_;
  uint64_t bytes_ = 0;
};

// Writes the banner and FoamFile dictionary; arch only in binary, note only when non-empty.
void write_header(OutFile& out, std::string_view cls, std::string_view location, std::string_view object,
                  std::string_view note = {});
void write_footer(OutFile& out);

}  // namespace cfdtiles::synth

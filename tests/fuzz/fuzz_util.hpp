#pragma once
// Helpers shared by the fuzz targets: a byte cursor that hands out fuzzer-chosen parameters
// (the rest of the input is the payload), and a per-process scratch directory for the
// readers whose entry points take a path.
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <span>
#include <string>

namespace cfdtiles::fuzz {

class Bytes {
 public:
  Bytes(const uint8_t* data, size_t size) : p_(data), n_(size) {}
  template <class T>
  T take() {
    T v{};
    const size_t k = n_ < sizeof(T) ? n_ : sizeof(T);
    if (k) std::memcpy(&v, p_, k);
    p_ += k;
    n_ -= k;
    return v;
  }
  std::span<const uint8_t> rest() const { return {p_, n_}; }

 private:
  const uint8_t* p_;
  size_t n_;
};

// $CFDTILES_FUZZ_SCRATCH (scripts/fuzz.sh sets and removes it), else /dev/shm (tmpfs, no disk
// wear) when it exists; one directory per fuzzing process. libFuzzer leaves without running
// atexit handlers, so the caller cleans up.
inline const std::filesystem::path& scratch_dir() {
  static const std::filesystem::path dir = [] {
    const char* env = std::getenv("CFDTILES_FUZZ_SCRATCH");
    std::filesystem::path base = std::filesystem::temp_directory_path();
    if (env && *env)
      base = env;
    else if (std::filesystem::exists("/dev/shm"))
      base = "/dev/shm";
    auto d = base / ("cfdtiles-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

inline void write_bytes(const std::filesystem::path& p, std::span<const uint8_t> b) {
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  f.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

}  // namespace cfdtiles::fuzz

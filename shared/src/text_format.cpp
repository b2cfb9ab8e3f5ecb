#include "cfdtiles/text_format.hpp"

#include <cstdio>

namespace cfdtiles {

std::string human_bytes(double b, int decimals) {
  const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB", "PiB"};
  int u = 0;
  while (b >= 1024 && u < 5) {
    b /= 1024;
    ++u;
  }
  char buf[48];
  if (u == 0)
    std::snprintf(buf, sizeof buf, "%.0f %s", b, units[u]);
  else
    std::snprintf(buf, sizeof buf, "%.*f %s", decimals, b, units[u]);
  return buf;
}

}  // namespace cfdtiles

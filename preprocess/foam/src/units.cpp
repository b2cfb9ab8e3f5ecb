#include <cmath>
#include <cstdio>

#include "cfdtiles/foam/case.hpp"

namespace cfdtiles::foam {

std::string units_from_dimensions(const std::vector<double>& dims) {
  static const char* names[7] = {"kg", "m", "s", "K", "mol", "A", "cd"};
  std::string out;
  for (size_t i = 0; i < dims.size() && i < 7; ++i) {
    double e = dims[i];
    if (e == 0) continue;
    if (!out.empty()) out += ' ';
    out += names[i];
    if (e != 1) {
      char buf[32];
      if (e == std::round(e)) {
        std::snprintf(buf, sizeof buf, "^%d", static_cast<int>(e));
      } else {
        std::snprintf(buf, sizeof buf, "^%g", e);
      }
      out += buf;
    }
  }
  return out.empty() ? "1" : out;
}

}  // namespace cfdtiles::foam

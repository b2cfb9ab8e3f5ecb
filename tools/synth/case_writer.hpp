// Writes a whole case (or its processor folders) from the options: builds the grid, numbers the
// sub-meshes, and writes every file as an independent job on a small thread pool.
#pragma once

#include <cstdint>
#include <string>

#include "options.hpp"

namespace cfdtiles::synth {

struct CaseSummary {
  int64_t cells = 0, points = 0, faces = 0, internal_faces = 0;  // sums over processors when decomposed
  int processors = 0;
  uint64_t bytes = 0;
  int files = 0;
  double seconds = 0;
};

// Throws std::invalid_argument for impossible parameters, std::runtime_error for I/O failures.
CaseSummary write_case(const Options& o);

}  // namespace cfdtiles::synth

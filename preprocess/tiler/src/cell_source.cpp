#include "cfdtiles/tiler/cell_source.hpp"

#include <stdexcept>
#include <string>

namespace cfdtiles::build {

std::unique_ptr<PieceReader> CellSource::open_values(size_t, size_t time, uint64_t, unsigned) const {
  throw std::logic_error("this cell source holds one time; it has no values of time " + std::to_string(time));
}

}  // namespace cfdtiles::build

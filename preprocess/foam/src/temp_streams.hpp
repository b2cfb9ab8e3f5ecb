#pragma once
// Values and centres kept in temp files (cell order, doubles), streamed back in chunks with the
// FieldStream / CentreStream contracts: the derived quantities and the centres and volumes the
// derivation computed.
#include <memory>

#include "cfdtiles/foam/case.hpp"
#include "point_store.hpp"

namespace cfdtiles::foam {

// `file` holds n_cells * info.components doubles. The file must outlive the stream.
std::unique_ptr<FieldStream> open_temp_values(const TempFile& file, int64_t n_cells, FieldInfo info);
// `file` holds n_cells rows of (x, y, z, volume).
std::unique_ptr<CentreStream> open_temp_centres(const TempFile& file, int64_t n_cells);

}  // namespace cfdtiles::foam

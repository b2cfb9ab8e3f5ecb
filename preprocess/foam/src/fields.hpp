#pragma once
// volScalarField / volVectorField files: their header and dimensions (everything before
// internalField), and a chunked stream over the internalField values (uniform or nonuniform,
// ascii or binary). The boundaryField that follows is never read.
#include <filesystem>
#include <memory>
#include <vector>

#include "cfdtiles/foam/case.hpp"

namespace cfdtiles::foam {

// Fields of a time directory, sorted by name; files of other classes are skipped.
std::vector<FieldInfo> list_fields(const std::filesystem::path& time_dir);
FieldInfo read_field_info(const std::filesystem::path& file);
// Throws unless the internalField holds exactly n_cells values (or is uniform).
std::unique_ptr<FieldStream> open_field(const std::filesystem::path& file, int64_t n_cells);

}  // namespace cfdtiles::foam

#pragma once
// Field files of a time folder: their header and dimensions (everything before internalField),
// and a chunked stream over the internalField values of a cell field (vol*Field of any value
// type; uniform or nonuniform, ascii or binary). The boundaryField that follows is read by
// patch_values.hpp, only where a derived quantity needs it.
#include <filesystem>
#include <memory>
#include <optional>
#include <vector>

#include "cfdtiles/foam/case.hpp"
#include "lists.hpp"

namespace cfdtiles::foam {

// What a field class says: where the values are and their type.
struct FieldClass {
  enum Where { cells, points, faces } where = cells;
  Elem elem = Elem::scalar;
};
// "volSymmTensorField" -> {cells, symm_tensor}; nullopt for a class that is not a field's.
std::optional<FieldClass> parse_field_class(const std::string& cls);

// Fields of a time directory, sorted by name: every file of a field class (cell, point and
// surface fields; FieldInfo::unreadable says which cannot be built); other files are skipped.
std::vector<FieldInfo> list_fields(const std::filesystem::path& time_dir);
FieldInfo read_field_info(const std::filesystem::path& file);
// Throws unless the internalField holds exactly n_cells values (or is uniform), and for a field
// whose values cannot be read (FieldInfo::unreadable).
std::unique_ptr<FieldStream> open_field(const std::filesystem::path& file, int64_t n_cells);

}  // namespace cfdtiles::foam

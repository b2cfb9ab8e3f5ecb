#pragma once
// --append: what a build takes over from the dataset it extends. The dataset is never
// changed in place: its pack is copied into the new temporary dataset (a kernel copy; the
// frames are not decoded or re-encoded), its index entries are kept as they are, its
// geometry is linked (or copied), and the whole new dataset replaces the old one in one
// rename (dataset_writer.hpp).
#include <filesystem>

#include "cfdtiles/tiler/cell_source.hpp"
#include "cfdtiles/tiler/options.hpp"
#include "cfdtiles/tiler/progress.hpp"
#include "cfdtiles/manifest.hpp"
#include "cfdtiles/pack.hpp"

namespace cfdtiles::build {

// The manifest of the dataset at `dir`, validated; std::runtime_error naming the file.
Manifest read_dataset_manifest(const std::filesystem::path& dir);

// The dataset being extended must be what this build would make of the source:
// std::invalid_argument naming what differs.
void check_append_base(const Manifest& base, const CellSource& cells, const BuildOptions& o);

// Under the dataset writer's lock: checks that the dataset at `out` is still `base` (the one
// the new times were chosen for), then copy_dataset_files() into `temp`.
void take_over_dataset(const std::filesystem::path& out, const Manifest& base, const std::filesystem::path& temp,
                       Progress& progress);

// The manifest's input_bytes: the source's, or with `base` the extended dataset's plus the new
// times' fields.
uint64_t extended_input_bytes(const Manifest* base, const SourceInfo& info);

// Copies from/tiles.pack to to/tiles.pack (in blocks, cancellable, with progress) and links
// or copies the geometry files `base` lists.
void copy_dataset_files(const std::filesystem::path& from, const Manifest& base, const std::filesystem::path& to,
                        Progress& progress);

// Hands every index entry of the dataset at `from` to pack.keep(), after checking the pair
// (PackReader::scan) and each entry against `base` as the server does.
void keep_entries(const std::filesystem::path& from, const Manifest& base, PackWriter& pack);

}  // namespace cfdtiles::build

#pragma once
// OpenFOAM's collated format (`decomposePar -fileHandler collated`, the usual choice for large
// parallel runs since it keeps the file count at one per object instead of one per object and
// processor). A case decomposed into N processors holds processors<N>/ (or several
// processors<N>_<first>-<last>/ folders, one per group of I/O ranks), in which every object
// (constant/polyMesh/faces, <time>/U, ...) is one file of class decomposedBlockData:
//
//   FoamFile { ... class decomposedBlockData; [data.format ...; data.class ...;] }
//   // Processor0                  (v2106+: "// processor0")
//   <nBytes>
//   (<nBytes raw bytes: processor 0's file, with its own FoamFile header>)
//   // Processor1
//   <nBytes>
//   (<processor 1's file, usually without a header: it is processor 0's>)
//   ...
// Also accepted before a count: the block's name (processorK, dictionary form) and the compound
// word List<char>, with a closing ';' after the block (OpenFOAM reads all these forms).
//
// Here a piece of a collated case is named by a folder that does not exist on disk,
// <case>/processors<N>/processor<k>, and every path below it (<root>/constant/polyMesh/faces)
// stands for processor k's block of the container file <case>/processors<N>/constant/polyMesh/
// faces. The Scanner opens such a path as the block's bytes alone, read by offset (nothing else
// of the container is read but the block counts), with a header put in front when the block has
// none (the version, format, class and arch of processor 0's, as OpenFOAM reads it; not its
// note, whose nCells is processor 0's): every list, field and mesh reader works on a collated
// piece unchanged.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

namespace cfdtiles::foam {

// "processors4" -> {4, 0, 3}; "processors8_4-7" -> {8, 4, 7}; nullopt for any other name.
struct CollatedFolder {
  int processors = 0;
  int first = 0;
  int last = 0;
};
std::optional<CollatedFolder> parse_collated_folder(const std::string& name);

// The container behind a path of a collated piece: `container` is the real file or folder
// (the path with its processor<k> component taken out), `block` the index of processor k's
// block in it. nullopt for every other path, and for paths that exist on disk.
struct CollatedRef {
  std::filesystem::path container;
  int block = 0;
  int processor = 0;
};
std::optional<CollatedRef> collated_ref(const std::filesystem::path& p);

// Where a block's bytes are, and the header that goes before them.
struct BlockSpan {
  uint64_t offset = 0;  // first byte of the block's content in the container file
  uint64_t size = 0;    // bytes of content
  std::string header;   // the FoamFile header for a block that has none of its own, else empty
};
// The block of a container file (its index is built once per file version, by reading the
// block counts and seeking past the contents). FoamError naming the container and the block
// for a file that is not a collated container, a malformed or truncated block, or too few blocks.
BlockSpan locate_block(const std::filesystem::path& container_file, int block, int processor);

// Drops the block indexes of the containers below `dir`: a case opened again is read afresh
// (a file rewritten within the file system's timestamp granularity keeps its mtime).
void forget_block_indexes(const std::filesystem::path& dir);

// The real folder or file behind a path of a collated piece; any other path as it is.
std::filesystem::path on_disk_path(const std::filesystem::path& p);

}  // namespace cfdtiles::foam

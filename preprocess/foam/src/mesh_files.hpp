#pragma once
// The polyMesh files of one piece: where they are (plain or .gz), their sizes, the boundary
// patches, and chunked readers for points, faces (faceList or faceCompactList) and the
// owner/neighbour label lists.
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cfdtiles/foam/case.hpp"
#include "lists.hpp"

namespace cfdtiles::foam {

// `dir/name` or `dir/name.gz` (plain wins when both exist); FoamError naming both when neither.
std::filesystem::path find_file(const std::filesystem::path& dir, const std::string& name);
std::optional<std::filesystem::path> try_find_file(const std::filesystem::path& dir, const std::string& name);

// One list file opened at its list: header checked against the accepted classes.
class ListFile {
 public:
  ListFile(const std::filesystem::path& path, Elem elem, const std::vector<std::string>& classes, const char* what);
  ListReader& list() { return *list_; }
  const FoamHeader& header() const { return header_; }
  Scanner& scanner() { return *sc_; }

 private:
  std::unique_ptr<Scanner> sc_;
  FoamHeader header_;
  std::optional<ListReader> list_;
};

// Faces in chunks, as CSR: offsets[0..n] into labels. Handles faceList (ascii or binary,
// one `n(...)` per face) and faceCompactList (offsets list + flat label list, read through two
// cursors on the same file). Every label is checked against [0, n_points).
class FaceReader {
 public:
  FaceReader(const std::filesystem::path& path, int64_t n_points);
  int64_t size() const { return n_faces_; }
  int64_t done() const { return done_; }
  // Reads up to max_faces more; returns how many (0 at the end, after the closing checks).
  size_t next(size_t max_faces, std::vector<int64_t>& offsets, std::vector<int64_t>& labels);
  // Moves past the next n faces: a binary faceCompactList by length (two seeks; the skipped
  // labels are not checked), anything else by reading them.
  void skip(int64_t n);
  const FoamHeader& header() const { return header_; }

 private:
  size_t next_list(size_t n, std::vector<int64_t>& offsets, std::vector<int64_t>& labels);
  size_t next_compact(size_t n, std::vector<int64_t>& offsets, std::vector<int64_t>& labels);
  [[noreturn]] void fail_face(int64_t face, const std::string& msg) const;

  std::filesystem::path path_;
  int64_t n_points_;
  FoamHeader header_;
  bool compact_ = false;
  std::unique_ptr<Scanner> sc_;         // faceList / compact offsets
  std::unique_ptr<Scanner> labels_sc_;  // compact: the flat label list
  std::optional<ListReader> offsets_;
  std::optional<ListReader> labels_;
  int64_t n_faces_ = 0;
  int64_t done_ = 0;
  int64_t last_offset_ = 0;
  bool closed_ = false;  // the closing checks ran
  std::vector<int64_t> scratch_;
};

// Sizes and patches of the polyMesh in `mesh_dir` (cheap: headers, list counts, boundary;
// owner is scanned only when its header lacks the nCells note).
MeshInfo read_mesh_info(const std::filesystem::path& mesh_dir);
std::vector<Patch> read_boundary(const std::filesystem::path& path);

}  // namespace cfdtiles::foam

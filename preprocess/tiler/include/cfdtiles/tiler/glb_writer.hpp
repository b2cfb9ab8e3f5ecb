#pragma once
// geometry.glb: the wall patches as binary glTF 2.0, one mesh with one primitive per patch
// (primitive "extras": {"patch": name}). Faces are fan-triangulated; vertices are not
// shared between faces, so each carries its face's normal (flat shading). Positions are
// float32 relative to `origin` (the dataset origin). OpenFOAM orients boundary faces out of
// the fluid; the winding is reversed so front faces and normals look into the fluid, where
// the camera is.
//
// Out of core: vertices and indices stream into per-patch scratch files and are copied into
// the GLB at the end, so memory does not grow with the mesh. Cap: glTF's 32-bit lengths,
// i.e. a GLB below 4 GiB (about 110 M triangles of quads); past it write() throws.
#include <cstdint>
#include <filesystem>
#include <glm/vec3.hpp>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace cfdtiles::build {

struct GlbStats {
  uint64_t bytes = 0;
  int64_t triangles = 0;
  std::vector<std::string> patches;  // patches with at least one face
};

class GlbWriter {
 public:
  GlbWriter(std::filesystem::path scratch_dir, std::vector<std::string> patch_names, glm::dvec3 origin);
  ~GlbWriter();
  void add_face(size_t patch, std::span<const glm::dvec3> points);
  int64_t triangles() const;
  // Writes the GLB file; the scratch files are removed.
  GlbStats write(const std::filesystem::path& file);

 private:
  struct Patch;
  std::filesystem::path dir_;
  std::vector<std::string> names_;
  glm::dvec3 origin_;
  std::vector<std::unique_ptr<Patch>> patches_;
};

}  // namespace cfdtiles::build

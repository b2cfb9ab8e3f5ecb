#include "cfdtiles/isosurface/mesh_merge.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace cfdtiles::iso {

void MeshMerger::add(const RegionMesh& region) {
  constexpr uint32_t kNew = std::numeric_limits<uint32_t>::max();
  const size_t count = region.vertex_count();
  if (mesh_.vertex_count() + count >= std::numeric_limits<uint32_t>::max())
    throw std::length_error("iso-surface has more than 2^32 - 1 vertices");
  remap_.assign(count, kNew);
  for (const auto& [vertex, key] : region.seam_keys)
    if (auto it = seams_.find(key); it != seams_.end()) remap_[vertex] = it->second;
  uint32_t next = static_cast<uint32_t>(mesh_.vertex_count());
  for (size_t v = 0; v < count; ++v) {
    if (remap_[v] != kNew) continue;  // welded to an earlier region's vertex
    remap_[v] = next++;
    mesh_.positions.insert(mesh_.positions.end(), region.positions.begin() + 3 * v, region.positions.begin() + 3 * v + 3);
    mesh_.normals.insert(mesh_.normals.end(), region.normals.begin() + 3 * v, region.normals.begin() + 3 * v + 3);
    if (colors_) mesh_.colors.push_back(region.colors[v]);
  }
  for (const auto& [vertex, key] : region.seam_keys) seams_.try_emplace(key, remap_[vertex]);
  for (uint32_t v : region.triangles) mesh_.indices.push_back(remap_[v]);
}

IsoMesh MeshMerger::finish() {
  std::vector<uint32_t> zero;
  for (size_t v = 0; v < mesh_.vertex_count(); ++v)
    if (mesh_.normals[3 * v] == 0 && mesh_.normals[3 * v + 1] == 0 && mesh_.normals[3 * v + 2] == 0)
      zero.push_back(static_cast<uint32_t>(v));
  if (!zero.empty()) {
    std::unordered_map<uint32_t, std::array<double, 3>> sum;
    for (uint32_t v : zero) sum[v] = {0, 0, 0};
    const auto& p = mesh_.positions;
    for (size_t t = 0; t < mesh_.triangle_count(); ++t) {
      const uint32_t* tri = &mesh_.indices[3 * t];
      double e1[3], e2[3];
      for (int d = 0; d < 3; ++d) {
        e1[d] = static_cast<double>(p[3 * tri[1] + d]) - p[3 * tri[0] + d];
        e2[d] = static_cast<double>(p[3 * tri[2] + d]) - p[3 * tri[0] + d];
      }
      const std::array<double, 3> n = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                                       e1[0] * e2[1] - e1[1] * e2[0]};
      for (int c = 0; c < 3; ++c)
        if (auto it = sum.find(tri[c]); it != sum.end())
          for (int d = 0; d < 3; ++d) it->second[d] += n[d];
    }
    for (uint32_t v : zero) {
      const auto& n = sum[v];
      const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      for (int d = 0; d < 3; ++d) mesh_.normals[3 * v + d] = len > 0 ? static_cast<float>(n[d] / len) : d == 2 ? 1.0f : 0.0f;
    }
  }
  seams_.clear();
  return std::move(mesh_);
}

}  // namespace cfdtiles::iso

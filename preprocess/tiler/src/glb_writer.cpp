#include "cfdtiles/tiler/glb_writer.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <glm/geometric.hpp>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "cfdtiles/tiler/scratch_file.hpp"
#include "cfdtiles/glb.hpp"

namespace cfdtiles::build {
namespace {

constexpr size_t kBufferBytes = 1 << 20;

// A scratch file with a write buffer.
struct Spool {
  std::filesystem::path path;
  ScratchFile file;
  std::vector<uint8_t> buf;
  uint64_t bytes = 0;
  void put(const void* p, size_t n) {
    if (!file.is_open()) {
      file = ScratchFile(path, ScratchFile::Mode::create);
      buf.reserve(kBufferBytes);
    }
    const auto* b = static_cast<const uint8_t*>(p);
    buf.insert(buf.end(), b, b + n);
    bytes += n;
    if (buf.size() >= kBufferBytes) flush();
  }
  void flush() {
    if (!buf.empty()) file.write(buf);
    buf.clear();
  }
};

}  // namespace

struct GlbWriter::Patch {
  Spool vertices;  // float32 x y z nx ny nz
  Spool indices;   // uint32
  uint64_t vertex_count = 0;
  int64_t triangles = 0;
  float min[3] = {std::numeric_limits<float>::infinity(), std::numeric_limits<float>::infinity(),
                  std::numeric_limits<float>::infinity()};
  float max[3] = {-std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity(),
                  -std::numeric_limits<float>::infinity()};
};

GlbWriter::GlbWriter(std::filesystem::path scratch_dir, std::vector<std::string> patch_names, glm::dvec3 origin)
    : dir_(std::move(scratch_dir)), names_(std::move(patch_names)), origin_(origin) {
  for (size_t i = 0; i < names_.size(); ++i) {
    auto p = std::make_unique<Patch>();
    p->vertices.path = dir_ / ("glb-" + std::to_string(i) + ".vtx");
    p->indices.path = dir_ / ("glb-" + std::to_string(i) + ".idx");
    patches_.push_back(std::move(p));
  }
}

GlbWriter::~GlbWriter() {
  std::error_code ec;
  for (auto& p : patches_) {
    p->vertices.file.close();
    p->indices.file.close();
    std::filesystem::remove(p->vertices.path, ec);
    std::filesystem::remove(p->indices.path, ec);
  }
}

int64_t GlbWriter::triangles() const {
  int64_t t = 0;
  for (const auto& p : patches_) t += p->triangles;
  return t;
}

void GlbWriter::add_face(size_t patch, std::span<const glm::dvec3> points) {
  if (points.size() < 3) return;
  Patch& p = *patches_.at(patch);
  // Newell's normal of the polygon (robust for non-planar faces), reversed into the fluid.
  glm::dvec3 nrm(0.0);
  for (size_t i = 0; i < points.size(); ++i) {
    const glm::dvec3& a = points[i];
    const glm::dvec3& b = points[(i + 1) % points.size()];
    nrm.x += (a.y - b.y) * (a.z + b.z);
    nrm.y += (a.z - b.z) * (a.x + b.x);
    nrm.z += (a.x - b.x) * (a.y + b.y);
  }
  const double len = glm::length(nrm);
  const glm::dvec3 n = len > 0 ? -nrm / len : glm::dvec3(0, 0, 1);
  const uint64_t base = p.vertex_count;
  if (base + points.size() > std::numeric_limits<uint32_t>::max())
    throw std::runtime_error("patch " + names_[patch] + " has more than 2^32 wall-face vertices; too large for GLB");
  for (const auto& q : points) {
    const float v[6] = {static_cast<float>(q.x - origin_.x),
                        static_cast<float>(q.y - origin_.y),
                        static_cast<float>(q.z - origin_.z),
                        static_cast<float>(n.x),
                        static_cast<float>(n.y),
                        static_cast<float>(n.z)};
    for (int a = 0; a < 3; ++a) {
      p.min[a] = std::min(p.min[a], v[a]);
      p.max[a] = std::max(p.max[a], v[a]);
    }
    p.vertices.put(v, sizeof v);
  }
  p.vertex_count += points.size();
  for (size_t i = 1; i + 1 < points.size(); ++i) {
    const uint32_t tri[3] = {static_cast<uint32_t>(base), static_cast<uint32_t>(base + i + 1),
                             static_cast<uint32_t>(base + i)};
    p.indices.put(tri, sizeof tri);
    ++p.triangles;
  }
}

GlbStats GlbWriter::write(const std::filesystem::path& file) {
  using nlohmann::json;
  GlbStats stats;
  json primitives = json::array(), views = json::array(), accessors = json::array();
  uint64_t bin = 0;
  for (size_t i = 0; i < patches_.size(); ++i) {
    Patch& p = *patches_[i];
    if (p.triangles == 0) continue;
    p.vertices.flush();
    p.indices.flush();
    stats.patches.push_back(names_[i]);
    stats.triangles += p.triangles;
    const size_t view_v = views.size();
    views.push_back(
        {{"buffer", 0}, {"byteOffset", bin}, {"byteLength", p.vertices.bytes}, {"byteStride", 24}, {"target", 34962}});
    bin += p.vertices.bytes;
    views.push_back({{"buffer", 0}, {"byteOffset", bin}, {"byteLength", p.indices.bytes}, {"target", 34963}});
    bin += p.indices.bytes;
    const size_t acc = accessors.size();
    accessors.push_back({{"bufferView", view_v},
                         {"byteOffset", 0},
                         {"componentType", 5126},
                         {"count", p.vertex_count},
                         {"type", "VEC3"},
                         {"min", {p.min[0], p.min[1], p.min[2]}},
                         {"max", {p.max[0], p.max[1], p.max[2]}}});
    accessors.push_back({{"bufferView", view_v},
                         {"byteOffset", 12},
                         {"componentType", 5126},
                         {"count", p.vertex_count},
                         {"type", "VEC3"}});
    accessors.push_back({{"bufferView", view_v + 1},
                         {"byteOffset", 0},
                         {"componentType", 5125},
                         {"count", 3 * p.triangles},
                         {"type", "SCALAR"}});
    primitives.push_back({{"attributes", {{"POSITION", acc}, {"NORMAL", acc + 1}}},
                          {"indices", acc + 2},
                          {"mode", 4},
                          {"extras", {{"patch", names_[i]}}}});
  }
  json doc = {{"asset", {{"version", "2.0"}, {"generator", "cfdtiles-preprocess"}}},
              {"scene", 0},
              {"scenes", {{{"nodes", {0}}}}},
              {"nodes", {{{"mesh", 0}, {"name", "walls"}}}},
              {"meshes", {{{"name", "walls"}, {"primitives", primitives}}}},
              {"buffers", {{{"byteLength", bin}}}},
              {"bufferViews", views},
              {"accessors", accessors},
              {"extras", {{"origin", {origin_.x, origin_.y, origin_.z}}}}};
  // bin is a multiple of 4 (float32/uint32) and > 0: only a writer with triangles writes.
  const std::string head = glb_prefix(doc.dump(), bin, "wall geometry");

  ScratchFile out(file, ScratchFile::Mode::create);
  out.write(std::span(reinterpret_cast<const uint8_t*>(head.data()), head.size()));
  std::vector<uint8_t> buf(kBufferBytes);
  auto copy = [&](Spool& s) {
    if (s.bytes == 0) return;
    s.file.close();
    ScratchFile in(s.path, ScratchFile::Mode::read);
    for (size_t got; (got = in.read(buf)) > 0;) out.write(std::span(buf.data(), got));
  };
  for (auto& p : patches_) {
    if (p->triangles == 0) continue;
    copy(p->vertices);
    copy(p->indices);
  }
  out.fsync();
  out.close();
  stats.bytes = head.size() + bin;
  return stats;
}

}  // namespace cfdtiles::build

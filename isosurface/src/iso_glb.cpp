#include "cfdtiles/isosurface/iso_glb.hpp"

#include <algorithm>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>

#include "cfdtiles/glb.hpp"

namespace cfdtiles::iso {
namespace {

using nlohmann::json;

constexpr int kFloat = 5126, kUint = 5125, kArrayBuffer = 34962, kElementBuffer = 34963;

template <class T>
void append(std::string& out, const std::vector<T>& v) {
  const size_t at = out.size();
  out.resize(at + v.size() * sizeof(T));
  if (!v.empty()) std::memcpy(out.data() + at, v.data(), v.size() * sizeof(T));
}

json request_extras(const Manifest& m, const ResolvedIso& r) {
  json e = {{"quantity", r.request.quantity},
            {"value", r.request.value},
            {"lod", r.lod},
            {"time", m.times.empty() ? std::string() : m.times[r.time]}};
  if (r.request.bounds) {
    const Box& b = *r.request.bounds;
    e["bounds"] = {b.min[0], b.min[1], b.min[2], b.max[0], b.max[1], b.max[2]};
  }
  if (r.request.color_by) e["colorBy"] = *r.request.color_by;
  return e;
}

}  // namespace

std::string iso_glb(const Manifest& m, const ResolvedIso& r, const ExtractResult& result) {
  const IsoMesh& mesh = result.mesh;
  const glm::dvec3& o = result.origin;
  json node = {{"name", "isosurface"}, {"translation", {o.x, o.y, o.z}}};
  json doc = {{"asset", {{"version", "2.0"}, {"generator", "cfdtiles isosurface"}}},
              {"scene", 0},
              {"scenes", json::array({json{{"nodes", {0}}}})}};
  json extras = request_extras(m, r);
  std::string bin;
  if (mesh.triangle_count() > 0) {
    const auto count = mesh.vertex_count();
    std::array<float, 3> lo, hi;
    lo.fill(std::numeric_limits<float>::infinity());
    hi.fill(-std::numeric_limits<float>::infinity());
    for (size_t v = 0; v < count; ++v)
      for (size_t d = 0; d < 3; ++d) {
        lo[d] = std::min(lo[d], mesh.positions[3 * v + d]);
        hi[d] = std::max(hi[d], mesh.positions[3 * v + d]);
      }
    json views = json::array(), accessors = json::array(), attributes = json::object();
    auto view = [&](const auto& data, int target) {
      views.push_back({{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", data.size() * 4}, {"target", target}});
      append(bin, data);
      return views.size() - 1;
    };
    accessors.push_back({{"bufferView", view(mesh.positions, kArrayBuffer)},
                         {"componentType", kFloat},
                         {"count", count},
                         {"type", "VEC3"},
                         {"min", {lo[0], lo[1], lo[2]}},
                         {"max", {hi[0], hi[1], hi[2]}}});
    attributes["POSITION"] = accessors.size() - 1;
    accessors.push_back(
        {{"bufferView", view(mesh.normals, kArrayBuffer)}, {"componentType", kFloat}, {"count", count}, {"type", "VEC3"}});
    attributes["NORMAL"] = accessors.size() - 1;
    if (!mesh.colors.empty()) {
      accessors.push_back({{"bufferView", view(mesh.colors, kArrayBuffer)},
                           {"componentType", kFloat},
                           {"count", count},
                           {"type", "SCALAR"},
                           {"min", {result.color_min}},
                           {"max", {result.color_max}}});
      attributes["_VALUE"] = accessors.size() - 1;
      extras["colorRange"] = {result.color_min, result.color_max};
    }
    accessors.push_back({{"bufferView", view(mesh.indices, kElementBuffer)},
                         {"componentType", kUint},
                         {"count", mesh.indices.size()},
                         {"type", "SCALAR"}});
    const size_t indices = accessors.size() - 1;
    node["mesh"] = 0;
    json primitive = {{"attributes", attributes}, {"indices", indices}, {"mode", 4}, {"material", 0}, {"extras", extras}};
    json mesh_json = {{"name", "isosurface"}, {"primitives", json::array({primitive})}};
    doc["meshes"] = json::array({mesh_json});
    json material = {{"name", "isosurface"},
                     {"doubleSided", true},
                     {"pbrMetallicRoughness", {{"metallicFactor", 0.0}, {"roughnessFactor", 0.8}}}};
    doc["materials"] = json::array({material});
    doc["buffers"] = json::array({json{{"byteLength", bin.size()}}});
    doc["bufferViews"] = views;
    doc["accessors"] = accessors;
  }
  node["extras"] = request_extras(m, r);
  doc["nodes"] = json::array({node});
  doc["extras"] = {{"origin", {o.x, o.y, o.z}}};
  std::string out = glb_prefix(doc.dump(), bin.size(), "iso-surface");
  out += bin;
  return out;
}

}  // namespace cfdtiles::iso

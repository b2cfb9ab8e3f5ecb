// geometry.glb: structure of a binary glTF 2.0 (header, 4-byte aligned JSON and BIN chunks),
// one primitive per patch with faces, fan triangulation, float32 positions relative to the
// origin with accessor min/max, reversed winding with unit normals.
#include "cfdtiles/tiler/glb_writer.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <nlohmann/json.hpp>

#include "test_cells.hpp"

namespace cfdtiles::build {
namespace {

uint32_t u32(const std::string& s, size_t at) {
  uint32_t v;
  std::memcpy(&v, s.data() + at, 4);
  return v;
}

TEST(GlbWriter, QuadAndTriangleInTwoPatches) {
  testing::TempDir tmp;
  const glm::dvec3 origin(500000, 5700000, 10);
  GlbWriter w(tmp.path(), {"ground", "empty_patch", "buildings"}, origin);
  const std::vector<glm::dvec3> quad{{500000, 5700000, 10},
                                     {500002, 5700000, 10},
                                     {500002, 5700003, 10},
                                     {500000, 5700003, 10}};  // counter-clockwise seen from +z: normal +z
  const std::vector<glm::dvec3> tri{{500001, 5700001, 12}, {500001, 5700002, 12}, {500001, 5700001, 13}};
  w.add_face(0, quad);
  w.add_face(2, tri);
  EXPECT_EQ(w.triangles(), 3);
  const GlbStats st = w.write(tmp.path() / "g.glb");
  EXPECT_EQ(st.triangles, 3);
  EXPECT_EQ(st.patches, (std::vector<std::string>{"ground", "buildings"}));
  const std::string f = testing::read_file(tmp.path() / "g.glb");
  ASSERT_EQ(f.size(), st.bytes);
  EXPECT_EQ(u32(f, 0), 0x46546C67u);
  EXPECT_EQ(u32(f, 4), 2u);
  EXPECT_EQ(u32(f, 8), f.size());
  const uint32_t json_len = u32(f, 12);
  EXPECT_EQ(u32(f, 16), 0x4E4F534Au);
  EXPECT_EQ(json_len % 4, 0u);
  const auto doc = nlohmann::json::parse(f.substr(20, json_len));
  const size_t bin_at = 20 + json_len;
  const uint32_t bin_len = u32(f, bin_at);
  EXPECT_EQ(u32(f, bin_at + 4), 0x004E4942u);
  EXPECT_EQ(bin_at + 8 + bin_len, f.size());
  EXPECT_EQ(doc["asset"]["version"], "2.0");
  EXPECT_EQ(doc["buffers"][0]["byteLength"], bin_len);
  const auto& prims = doc["meshes"][0]["primitives"];
  ASSERT_EQ(prims.size(), 2u);
  EXPECT_EQ(prims[0]["extras"]["patch"], "ground");
  const auto& pos = doc["accessors"][prims[0]["attributes"]["POSITION"].get<size_t>()];
  EXPECT_EQ(pos["count"], 4);
  EXPECT_EQ(pos["min"], nlohmann::json::array({0.0, 0.0, 0.0}));
  EXPECT_EQ(pos["max"], nlohmann::json::array({2.0, 3.0, 0.0}));
  const auto& idx = doc["accessors"][prims[0]["indices"].get<size_t>()];
  EXPECT_EQ(idx["count"], 6);
  EXPECT_EQ(idx["componentType"], 5125);
  // BIN: ground vertices (pos + normal), then its indices.
  const char* bin = f.data() + bin_at + 8;
  float v[6];
  std::memcpy(v, bin + 24 * 2, sizeof v);  // third vertex
  EXPECT_EQ(v[0], 2.0f);
  EXPECT_EQ(v[1], 3.0f);
  EXPECT_EQ(v[5], -1.0f);  // normal reversed into the fluid: OpenFOAM faces point out of it
  uint32_t ind[6];
  const size_t view = doc["accessors"][prims[0]["indices"].get<size_t>()]["bufferView"];
  std::memcpy(ind, bin + doc["bufferViews"][view]["byteOffset"].get<size_t>(), sizeof ind);
  EXPECT_EQ(std::vector<uint32_t>(ind, ind + 6), (std::vector<uint32_t>{0, 2, 1, 0, 3, 2}));
}

TEST(GlbWriter, NoFacesGivesNoPrimitives) {
  testing::TempDir tmp;
  GlbWriter w(tmp.path(), {"walls"}, glm::dvec3(0));
  w.add_face(0, std::vector<glm::dvec3>{{0, 0, 0}, {1, 0, 0}});  // not a polygon: ignored
  EXPECT_EQ(w.triangles(), 0);
}

}  // namespace
}  // namespace cfdtiles::build

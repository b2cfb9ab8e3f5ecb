#include "dataset_fixture.hpp"

#include <cmath>
#include <cstring>
#include <fstream>

#include "cfdtiles/codec.hpp"
#include "cfdtiles/grid.hpp"

namespace cfdtiles::test {

namespace {

// A minimal valid GLB: header + an empty-scene JSON chunk (padded to 4 bytes with spaces).
std::vector<uint8_t> tiny_glb(size_t min_bytes) {
  std::string json = R"({"asset":{"version":"2.0"},"scenes":[{"nodes":[]}],"scene":0})";
  if (json.size() + 20 < min_bytes) json.resize(min_bytes - 20, ' ');
  while (json.size() % 4) json.push_back(' ');
  std::vector<uint8_t> out(12 + 8 + json.size());
  auto put32 = [&](size_t at, uint32_t v) { std::memcpy(out.data() + at, &v, 4); };
  std::memcpy(out.data(), "glTF", 4);
  put32(4, 2);
  put32(8, static_cast<uint32_t>(out.size()));
  put32(12, static_cast<uint32_t>(json.size()));
  put32(16, 0x4E4F534A);  // "JSON"
  std::memcpy(out.data() + 20, json.data(), json.size());
  return out;
}

}  // namespace

FixtureDataset write_fixture_dataset(const std::filesystem::path& dir, uint32_t seed, size_t glb_bytes) {
  std::filesystem::create_directories(dir);
  FixtureDataset out;
  Manifest& m = out.manifest;
  m.source_path = "/synthetic/case";
  m.source_time = "0";
  m.source_cells = 4242;
  m.grid = RegionGrid::make(Box{{0, 0, 0}, {200, 200, 100}}, 100.0);
  m.max_lod = 2;
  m.halo = 1;
  m.times = {"0"};
  m.quantities = {
      Quantity{"p", "scalar", 1, Encoding::f32, true, {0, 2, -2, 0, 0, 0, 0}, "m^2 s^-2", {0}, {0}, 0},
      Quantity{"U", "vector", 3, Encoding::q16, true, {0, 1, -1, 0, 0, 0, 0}, "m s^-1", {0, 0, 0, 0}, {0, 0, 0, 0}, 0},
      Quantity{"T", "scalar", 1, Encoding::f16, false, {0, 0, 0, 1, 0, 0, 0}, "K", {0}, {0}, 0},
      Quantity{kFlagsQuantity, "flags", 1, Encoding::u8, false, {}, "", {}, {}, 0},
  };
  const std::vector<int64_t> filled = {0, 1, 3};
  m.empty_regions = {2};

  PackWriter writer(dir);
  double qmin[3] = {1e300, 1e300, 1e300}, qmax[3] = {-1e300, -1e300, -1e300};
  for (int64_t id : filled) {
    Region r;
    r.id = id;
    r.index = m.grid.index(id);
    r.bounds = m.grid.region_box(id);
    r.cells = 1000 + id;
    r.tiles.resize(m.quantities.size());
    for (size_t q = 0; q < m.quantities.size(); ++q) {
      const Quantity& qu = m.quantities[q];
      for (int lod = 0; lod <= m.max_lod; ++lod) {
        const auto voxels = static_cast<size_t>(tile_voxels(lod, m.halo));
        const size_t n = voxels * static_cast<size_t>(qu.components);
        WrittenTile t;
        EncodedTile enc;
        if (qu.kind == "flags") {
          t.flags.resize(voxels);
          for (size_t i = 0; i < voxels; ++i) t.flags[i] = static_cast<uint8_t>((i * 7 + seed + id) % 4);
          t.values.assign(t.flags.begin(), t.flags.end());
          enc = encode_bytes(t.flags, qu.shuffle, 3);
          r.tiles[q].inferred.push_back(0);
        } else {
          t.values.resize(n);
          for (size_t i = 0; i < n; ++i)
            t.values[i] = static_cast<float>(std::sin(0.1 * static_cast<double>(i + seed) + id) * (10.0 + lod) + q);
          enc = encode_tile(t.values, qu.encoding, qu.shuffle, 3);
          std::vector<double> lo(qu.components == 1 ? 1 : 4, enc.min), hi(lo.size(), enc.max);
          r.tiles[q].min.push_back(lo);
          r.tiles[q].max.push_back(hi);
          qmin[q] = std::min(qmin[q], enc.min);
          qmax[q] = std::max(qmax[q], enc.max);
        }
        r.tiles[q].bytes.push_back(enc.bytes.size());
        const TileKey key{0, static_cast<uint32_t>(id), static_cast<uint16_t>(q), static_cast<uint8_t>(lod)};
        t.entry = writer.add(key, qu.encoding, enc);
        t.stored = enc.bytes;
        out.tiles.emplace(key, std::move(t));
      }
    }
    m.regions.push_back(std::move(r));
  }
  m.pack_bytes = writer.finish();
  m.index_entries = out.tiles.size();
  for (size_t q = 0; q < 3; ++q) {
    m.quantities[q].min.assign(m.quantities[q].components == 1 ? 1 : 4, qmin[q]);
    m.quantities[q].max.assign(m.quantities[q].min.size(), qmax[q]);
  }
  out.glb = tiny_glb(glb_bytes);
  {
    std::ofstream g(dir / "geometry.glb", std::ios::binary);
    g.write(reinterpret_cast<const char*>(out.glb.data()), static_cast<std::streamsize>(out.glb.size()));
  }
  m.geometry = {GeometryFile{"geometry.glb", out.glb.size(), {"buildings"}, 0, m.grid.bounds.centre()}};
  m.build = {{"tool", "server test fixture"}};
  std::ofstream(dir / "manifest.json") << to_json(m).dump(1) << "\n";
  return out;
}

}  // namespace cfdtiles::test

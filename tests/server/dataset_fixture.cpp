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

FixtureDataset write_fixture_dataset(const std::filesystem::path& dir, uint32_t seed, size_t glb_bytes,
                                     const std::vector<std::string>& times) {
  std::filesystem::create_directories(dir);
  FixtureDataset out;
  Manifest& m = out.manifest;
  m.source_path = "/synthetic/case";
  m.source_time = times.front();
  m.source_cells = 4242;
  m.grid = RegionGrid::make(Box{{0, 0, 0}, {200, 200, 100}}, 100.0);
  m.max_lod = 2;
  m.halo = 1;
  m.times = times;
  m.quantities = {
      Quantity{"p", "scalar", 1, Encoding::f32, true, {0, 2, -2, 0, 0, 0, 0}, "m^2 s^-2", {0}, {0}, 0, {}},
      Quantity{"U", "vector", 3, Encoding::q16, true, {0, 1, -1, 0, 0, 0, 0}, "m s^-1", {0, 0, 0, 0}, {0, 0, 0, 0}, 0, {}},
      Quantity{"T", "scalar", 1, Encoding::f16, false, {0, 0, 0, 1, 0, 0, 0}, "K", {0}, {0}, 0, {}},
      Quantity{kFlagsQuantity, "flags", 1, Encoding::u8, false, {}, "", {}, {}, 0, {}},
  };
  const std::vector<int64_t> filled = {0, 1, 3};
  m.empty_regions = {2};
  for (int64_t id : filled) {
    Region r;
    r.id = id;
    r.index = m.grid.index(id);
    r.bounds = m.grid.region_box(id);
    r.cells = 1000 + id;
    r.tiles.resize(m.quantities.size());
    m.regions.push_back(std::move(r));
  }

  // Each time's values differ (seed + 17 t); the per-tile figures of the manifest are over
  // all times, as the builder writes them.
  PackWriter writer(dir);
  for (uint32_t time = 0; time < times.size(); ++time) {
    double qmin[3] = {1e300, 1e300, 1e300}, qmax[3] = {-1e300, -1e300, -1e300};
    const uint32_t s = seed + 17 * time;
    for (Region& r : m.regions) {
      const int64_t id = r.id;
      for (size_t q = 0; q < m.quantities.size(); ++q) {
        const Quantity& qu = m.quantities[q];
        RegionTiles& rt = r.tiles[q];
        for (int lod = 0; lod <= m.max_lod; ++lod) {
          const auto voxels = static_cast<size_t>(tile_voxels(lod, m.halo));
          const size_t n = voxels * static_cast<size_t>(qu.components);
          const auto l = static_cast<size_t>(lod);
          WrittenTile t;
          EncodedTile enc;
          if (qu.kind == "flags") {
            t.flags.resize(voxels);
            for (size_t i = 0; i < voxels; ++i) t.flags[i] = static_cast<uint8_t>((i * 7 + seed + id) % 4);
            t.values.assign(t.flags.begin(), t.flags.end());
            enc = encode_bytes(t.flags, qu.shuffle, 3);
            if (time == 0) rt.inferred.push_back(0);
          } else {
            t.values.resize(n);
            for (size_t i = 0; i < n; ++i)
              t.values[i] = static_cast<float>(std::sin(0.1 * static_cast<double>(i + s) + id) * (10.0 + lod) + q);
            enc = encode_tile(t.values, qu.encoding, qu.shuffle, 3);
            std::vector<double> lo(qu.components == 1 ? 1 : 4, enc.min), hi(lo.size(), enc.max);
            if (time == 0) {
              rt.min.push_back(lo);
              rt.max.push_back(hi);
            }
            for (size_t k = 0; k < lo.size(); ++k) {
              rt.min[l][k] = std::min(rt.min[l][k], lo[k]);
              rt.max[l][k] = std::max(rt.max[l][k], hi[k]);
            }
            qmin[q] = std::min(qmin[q], enc.min);
            qmax[q] = std::max(qmax[q], enc.max);
          }
          if (time == 0) rt.bytes.push_back(0);
          rt.bytes[l] += enc.bytes.size();
          const TileKey key{time, static_cast<uint32_t>(id), static_cast<uint16_t>(q), static_cast<uint8_t>(lod)};
          t.entry = writer.add(key, qu.encoding, enc);
          t.stored = enc.bytes;
          out.tiles.emplace(key, std::move(t));
        }
      }
    }
    for (size_t q = 0; q < 3; ++q) {
      Quantity& qu = m.quantities[q];
      const size_t k = qu.components == 1 ? 1 : 4;
      qu.time_ranges.push_back(TimeRange{std::vector<double>(k, qmin[q]), std::vector<double>(k, qmax[q]), 0});
      if (time == 0) {
        qu.min = qu.time_ranges[0].min;
        qu.max = qu.time_ranges[0].max;
      }
      qu.min.assign(k, std::min(qu.min[0], qmin[q]));
      qu.max.assign(k, std::max(qu.max[0], qmax[q]));
    }
  }
  m.pack_bytes = writer.finish();
  m.index_entries = out.tiles.size();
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

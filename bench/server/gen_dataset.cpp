// bench_server_dataset OUT [REGIONS_PER_AXIS]: a dataset with many tiles for the server
// benchmark, the same tile bytes as static files for nginx (OUT/static/api/datasets/bench/
// tiles/{region}/{quantity}/{lod}, the server's URL layout), and OUT/urls.txt with every
// tile path. Values: a smooth field plus noise, so tiles compress like real ones do.
#include <cmath>
#include <fstream>
#include <iostream>
#include <random>
#include <string>

#include "cfdtiles/codec.hpp"
#include "cfdtiles/grid.hpp"
#include "cfdtiles/manifest.hpp"
#include "cfdtiles/pack.hpp"

using namespace cfdtiles;
namespace fs = std::filesystem;

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: bench_server_dataset OUT [REGIONS_PER_AXIS (default 8)]\n";
    return 2;
  }
  try {
    const fs::path out = argv[1];
    const int n = argc > 2 ? std::stoi(argv[2]) : 8;
    const fs::path ds = out / "bench";
    fs::create_directories(ds);
    Manifest m;
    m.source_path = "/synthetic/bench";
    m.source_time = "0";
    m.grid = RegionGrid::make(Box{{0, 0, 0}, {100.0 * n, 100.0 * n, 50.0 * n}}, 100.0);
    m.max_lod = 4;
    m.halo = 1;
    m.times = {"0"};
    m.quantities = {Quantity{"p", "scalar", 1, Encoding::f32, true, {0, 2, -2, 0, 0, 0, 0}, "m^2 s^-2", {0}, {0}, 0, {}},
                    Quantity{kFlagsQuantity, "flags", 1, Encoding::u8, false, {}, "", {}, {}, 0, {}}};
    std::mt19937 rng(42);
    std::normal_distribution<float> noise(0.f, 0.05f);
    std::ofstream urls(out / "urls.txt");
    PackWriter writer(ds);
    double gmin = 1e300, gmax = -1e300;
    for (int64_t id = 0; id < m.grid.count(); ++id) {
      Region r;
      r.id = id;
      r.index = m.grid.index(id);
      r.bounds = m.grid.region_box(id);
      r.cells = 1000;
      m.source_cells += r.cells;
      r.tiles.resize(2);
      for (int lod = 0; lod <= m.max_lod; ++lod) {
        const int64_t e = tile_edge(lod, m.halo);
        std::vector<float> values(static_cast<size_t>(e * e * e));
        std::vector<uint8_t> flags(values.size());
        for (int64_t i = 0; i < static_cast<int64_t>(values.size()); ++i) {
          const double x = static_cast<double>(i % e) / static_cast<double>(e) + static_cast<double>(r.index[0]);
          const double z = static_cast<double>(i / (e * e)) / static_cast<double>(e) + static_cast<double>(r.index[2]);
          values[static_cast<size_t>(i)] = static_cast<float>(std::sin(x) * std::cos(z) * 50.0) + noise(rng);
          flags[static_cast<size_t>(i)] = static_cast<uint8_t>(rng() % 7 == 0);
        }
        const EncodedTile tp = encode_tile(values, Encoding::f32, true, 3);
        const EncodedTile tf = encode_bytes(flags, false, 3);
        writer.add(TileKey{0, static_cast<uint32_t>(id), 0, static_cast<uint8_t>(lod)}, Encoding::f32, tp);
        writer.add(TileKey{0, static_cast<uint32_t>(id), 1, static_cast<uint8_t>(lod)}, Encoding::u8, tf);
        r.tiles[0].bytes.push_back(tp.bytes.size());
        r.tiles[0].min.push_back({tp.min});
        r.tiles[0].max.push_back({tp.max});
        r.tiles[1].bytes.push_back(tf.bytes.size());
        r.tiles[1].inferred.push_back(0);
        gmin = std::min(gmin, tp.min);
        gmax = std::max(gmax, tp.max);
        for (const auto& [q, t] : {std::pair{"p", &tp}, std::pair{"_flags", &tf}}) {
          const std::string path =
              "/api/datasets/bench/tiles/" + std::to_string(id) + "/" + q + "/" + std::to_string(lod);
          const fs::path file = out / "static" / path.substr(1);
          fs::create_directories(file.parent_path());
          std::ofstream(file, std::ios::binary)
              .write(reinterpret_cast<const char*>(t->bytes.data()), static_cast<std::streamsize>(t->bytes.size()));
          urls << path << "\n";
        }
      }
      m.regions.push_back(std::move(r));
    }
    m.quantities[0].min = {gmin};
    m.quantities[0].max = {gmax};
    m.pack_bytes = writer.finish();
    m.index_entries = static_cast<uint64_t>(m.grid.count()) * 2 * (m.max_lod + 1);
    m.build = {{"tool", "bench_server_dataset"}};
    std::ofstream(ds / "manifest.json") << to_json(m).dump(1) << "\n";
    std::cout << m.index_entries << " tiles, pack " << m.pack_bytes << " bytes in " << ds.string() << "\n";
  } catch (const std::exception& e) {
    std::cerr << "bench_server_dataset: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

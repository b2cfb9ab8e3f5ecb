#include "cfdtiles/tiler/tile_text.hpp"

#include <cstdio>
#include <vector>

#include "cfdtiles/manifest.hpp"
#include "cfdtiles/pack.hpp"
#include "cfdtiles/tile_decode.hpp"

namespace cfdtiles::build {

bool dump_tile(const std::filesystem::path& dataset, int64_t region, const std::string& quantity, int lod,
               std::string& text, std::string& error, const std::string& time) {
  auto m = read_manifest_file((dataset / "manifest.json").string(), error);
  if (!m) return false;
  auto pack = PackReader::open(dataset, error);
  if (!pack) return false;
  const int q = m->quantity_index(quantity);
  if (q < 0) {
    error = dataset.string() + ": no quantity '" + quantity + "'; quantities:";
    for (const auto& mq : m->quantities) error += " " + mq.name;
    return false;
  }
  if (lod < 0 || lod > m->max_lod) {
    error = dataset.string() + ": LoD " + std::to_string(lod) + " out of range 0.." + std::to_string(m->max_lod);
    return false;
  }
  if (region < 0 || region >= m->grid.count()) {
    error = dataset.string() + ": region " + std::to_string(region) + " out of range 0.." +
            std::to_string(m->grid.count() - 1);
    return false;
  }
  const int64_t t = time.empty() ? 0 : m->time_index(time);
  if (t < 0) {
    error = dataset.string() + ": no time '" + time + "'; times:";
    for (const auto& name : m->times) error += " " + name;
    return false;
  }
  const IndexEntry* e = pack->find(TileKey{static_cast<uint32_t>(t), static_cast<uint32_t>(region),
                                           static_cast<uint16_t>(q), static_cast<uint8_t>(lod)});
  if (!e) {
    error = dataset.string() + ": region " + std::to_string(region) + " has no tiles (empty region)";
    return false;
  }
  std::vector<float> values;
  const std::string tile = dataset.string() + ": tile " + std::to_string(region) + "/" + quantity + "/" +
                           std::to_string(lod);
  if (const DecodeResult r = decode_values(*pack, *m, *e, values); !r.ok()) {
    error = tile + " is damaged: " + r.check;
    return false;
  }
  const auto c = static_cast<size_t>(m->quantities[static_cast<size_t>(q)].components);
  const int64_t n = tile_edge(lod, m->halo);
  if (values.size() != static_cast<size_t>(n * n * n) * c) {
    error = dataset.string() + ": tile has " + std::to_string(values.size()) + " values, expected " +
            std::to_string(n * n * n * static_cast<int64_t>(c));
    return false;
  }
  char buf[64];
  text = "# region " + std::to_string(region) + " quantity " + quantity + " lod " + std::to_string(lod) +
         (m->times.size() > 1 ? " time " + m->times[static_cast<size_t>(t)] : std::string()) + " halo " +
         std::to_string(m->halo) + " shape " + std::to_string(n) + "," + std::to_string(n) + "," + std::to_string(n) +
         "," + std::to_string(c) + " (z,y,x,c) encoding " +
         std::string(encoding_name(static_cast<Encoding>(e->encoding))) + "\n";
  std::snprintf(buf, sizeof buf, "# min %.9g max %.9g\n", e->min, e->max);
  text += buf;
  for (int64_t z = 0; z < n; ++z) {
    text += "z " + std::to_string(z) + "\n";
    for (int64_t y = 0; y < n; ++y) {
      for (int64_t x = 0; x < n; ++x) {
        const size_t v = static_cast<size_t>(x + n * (y + n * z)) * c;
        for (size_t k = 0; k < c; ++k) {
          std::snprintf(buf, sizeof buf, k == 0 ? "%.9g" : ",%.9g", static_cast<double>(values[v + k]));
          if (x > 0 && k == 0) text += ' ';
          text += buf;
        }
      }
      text += '\n';
    }
  }
  return true;
}

}  // namespace cfdtiles::build

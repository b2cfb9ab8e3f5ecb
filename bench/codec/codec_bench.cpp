// cfdtiles-bench-codec [--quick] [DATASET]: encode/decode throughput of the tile codecs on a
// smooth CFD-like field (a LoD-5 tile with halo, 34^3 voxels, scalar and 3-vector), per
// encoding, byte shuffle on/off and zstd level; with DATASET (a directory written by
// `cfdtiles-preprocess build`) also on its largest tile of each quantity, decoded to float.
// MB/s are of float32 input (encode) / output (decode).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "cfdtiles/codec.hpp"
#include "cfdtiles/grid.hpp"
#include "cfdtiles/hash.hpp"
#include "cfdtiles/manifest.hpp"
#include "cfdtiles/pack.hpp"

namespace {

using namespace cfdtiles;
using Clock = std::chrono::steady_clock;

// A pressure-like scalar or velocity-like vector: smooth large-scale variation plus a little
// noise, like a voxel-averaged CFD field.
std::vector<float> make_field(int64_t edge, int components) {
  std::mt19937 rng(1);
  std::normal_distribution<float> noise(0.f, 0.02f);
  std::vector<float> v(static_cast<size_t>(edge * edge * edge * components));
  size_t i = 0;
  for (int64_t z = 0; z < edge; ++z)
    for (int64_t y = 0; y < edge; ++y)
      for (int64_t x = 0; x < edge; ++x)
        for (int c = 0; c < components; ++c) {
          const double s = std::sin(0.21 * x + c) * std::cos(0.17 * y) + 0.05 * z + 0.3 * c;
          v[i++] = static_cast<float>(12.0 * s) + noise(rng);
        }
  return v;
}

// Runs f repeatedly for at least `seconds` (and 3 times); returns seconds per call.
template <typename F>
double time_per_call(F&& f, double seconds) {
  int n = 0;
  const auto start = Clock::now();
  double elapsed = 0;
  do {
    f();
    ++n;
    elapsed = std::chrono::duration<double>(Clock::now() - start).count();
  } while (elapsed < seconds || n < 3);
  return elapsed / n;
}

void bench_field(const char* label, const std::vector<float>& values, const std::vector<int>& levels, double seconds) {
  const double mb = values.size() * 4 / 1e6;
  std::printf("\n%s: %zu floats (%.2f MB)\n", label, values.size(), mb);
  std::printf("%-5s %-7s %5s %10s %12s %12s %10s\n", "enc", "shuffle", "level", "bytes", "encode MB/s", "decode MB/s",
              "ratio");
  for (Encoding e : {Encoding::f32, Encoding::f16, Encoding::q16, Encoding::q8})
    for (bool shuffle : {false, true}) {
      if (shuffle && element_size(e) == 1) continue;  // nothing to regroup
      for (int level : levels) {
        EncodedTile tile;
        const double enc = time_per_call([&] { tile = encode_tile(values, e, shuffle, level); }, seconds);
        std::vector<float> out;
        std::errc ec{};
        const double dec = time_per_call(
            [&] { ec = decode_tile(tile.bytes, tile.raw_size, e, tile.shuffled, tile.min, tile.max, out); }, seconds);
        if (ec != std::errc{}) {
          std::printf("decode failed for %s\n", std::string(encoding_name(e)).c_str());
          continue;
        }
        std::printf("%-5s %-7s %5d %10zu %12.1f %12.1f %10.2f\n", std::string(encoding_name(e)).c_str(),
                    shuffle ? "yes" : "no", level, tile.bytes.size(), mb / enc, mb / dec,
                    static_cast<double>(values.size() * 4) / tile.bytes.size());
      }
    }
}

// The finest tile of the densest region (most cells) for the first scalar and the first
// vector quantity of a dataset, decoded to float: real data with few inferred voxels.
bool bench_dataset(const std::string& dir, const std::vector<int>& levels, double seconds) {
  std::string error;
  const auto manifest = read_manifest_file(dir + "/manifest.json", error);
  const auto pack = manifest ? PackReader::open(dir, error) : std::nullopt;
  if (!manifest || !pack || manifest->regions.empty()) {
    std::fprintf(stderr, "cfdtiles-bench-codec: %s\n", error.empty() ? "dataset has no regions" : error.c_str());
    return false;
  }
  const Region* dense = &manifest->regions.front();
  for (const auto& r : manifest->regions)
    if (r.cells > dense->cells) dense = &r;
  // p and U where the case has them (C, the cell centres, is a poor stand-in for a field).
  for (const auto& [kind, preferred] : {std::pair{"scalar", "p"}, std::pair{"vector", "U"}}) {
    int found = manifest->quantity_index(preferred);
    for (size_t i = 0; found < 0 && i < manifest->quantities.size(); ++i)
      if (manifest->quantities[i].kind == kind) found = static_cast<int>(i);
    if (found < 0) continue;
    const auto q = static_cast<size_t>(found);
    const TileKey key{0, static_cast<uint32_t>(dense->id), static_cast<uint16_t>(q),
                      static_cast<uint8_t>(manifest->max_lod)};
    const IndexEntry* e = pack->find(key);
    std::vector<uint8_t> frame;
    std::vector<float> values;
    if (!e || pack->read(*e, frame) != std::errc{} ||
        decode_tile(frame, e->raw_size, Encoding(e->encoding), e->flags & kEntryShuffled, e->min, e->max, values) !=
            std::errc{}) {
      std::fprintf(stderr, "cfdtiles-bench-codec: %s: cannot read tile of region %lld\n", dir.c_str(),
                   static_cast<long long>(dense->id));
      return false;
    }
    const std::string label = "dataset " + manifest->quantities[q].name + ", region " + std::to_string(dense->id) +
                              " (" + std::to_string(dense->cells) + " cells) lod " + std::to_string(manifest->max_lod) +
                              ", stored as " + std::string(encoding_name(Encoding(e->encoding)));
    bench_field(label.c_str(), values, levels, seconds);
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  bool quick = false;
  std::string dataset;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--quick") == 0)
      quick = true;
    else
      dataset = argv[i];
  }
  const double seconds = quick ? 0.02 : 0.25;
  const std::vector<int> levels = quick ? std::vector<int>{1, 3} : std::vector<int>{1, 3, 9, 19};
  const int64_t edge = tile_edge(5, 1);
  std::printf("cfdtiles codec benchmark (one thread), LoD-5 tile with halo: %lld^3 voxels\n",
              static_cast<long long>(edge));
  bench_field("scalar", make_field(edge, 1), levels, seconds);
  bench_field("vector", make_field(edge, 3), levels, seconds);
  if (!dataset.empty() && !bench_dataset(dataset, levels, seconds)) return 1;

  std::vector<uint8_t> buf(64 << 20);
  for (size_t i = 0; i < buf.size(); ++i) buf[i] = static_cast<uint8_t>(i * 2654435761u >> 13);
  uint64_t sink = 0;
  const double t = time_per_call([&] { sink += xxh64(buf); }, seconds);
  std::printf("\nxxh64: %.2f GB/s over %zu MiB (checksum of all runs %016llx)\n", buf.size() / t / 1e9,
              buf.size() >> 20, static_cast<unsigned long long>(sink));
  return 0;
}

// cfdtiles-tradeoff: the speed/accuracy trade table. Reads the JSON of one
// `cfdtiles-preprocess accuracy CASE DS...` run (one dataset per encoding), times decode_tile
// (zstd + unshuffle + dequantise, the C++ decode path) over every tile of every dataset, and
// prints per (LoD, encoding): stored tile bytes, decode time, GPU bytes and error. With --worker-json
// (the JSON of bench/web/decode-bench.mjs over the same dataset directories) it adds the web client's
// decode time in a browser Worker, matched to each dataset by directory.
//
// usage: cfdtiles-tradeoff ACCURACY.json [--repeat N] [--worker-json FILE]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cfdtiles/codec.hpp"
#include "cfdtiles/manifest.hpp"
#include "cfdtiles/pack.hpp"

using namespace cfdtiles;
using nlohmann::json;

namespace {

struct LodTiming {
  double seconds = 0;  // best of the repeats, all tiles of the LoD (value quantities)
  uint64_t decoded_bytes = 0;
  int64_t tiles = 0;
};

// Best-of-N decode time per LoD over all value tiles (flags left out: same for every encoding).
std::map<int, LodTiming> time_decode(const std::string& dir, int repeat) {
  std::string err;
  auto manifest = read_manifest_file(dir + "/manifest.json", err);
  if (!manifest) throw std::runtime_error(dir + "/manifest.json: " + err);
  auto pack = PackReader::open(dir, err);
  if (!pack) throw std::runtime_error(dir + ": " + err);
  const int flags = manifest->quantity_index(kFlagsQuantity);
  // Read every frame once so the timing is decode only, not disk.
  std::map<int, std::vector<std::pair<const IndexEntry*, std::vector<uint8_t>>>> frames;
  for (const IndexEntry& e : pack->entries()) {
    if (static_cast<int>(e.quantity) == flags) continue;
    std::vector<uint8_t> f;
    if (pack->read(e, f) != std::errc()) throw std::runtime_error(dir + ": short read");
    frames[e.lod].emplace_back(&e, std::move(f));
  }
  std::map<int, LodTiming> out;
  std::vector<float> values;
  for (auto& [lod, list] : frames) {
    LodTiming t;
    t.seconds = 1e300;
    for (int r = 0; r < repeat; ++r) {
      uint64_t bytes = 0;
      const auto t0 = std::chrono::steady_clock::now();
      for (const auto& [e, f] : list) {
        if (decode_tile(f, e->raw_size, static_cast<Encoding>(e->encoding), (e->flags & kEntryShuffled) != 0, e->min,
                        e->max, values) != std::errc())
          throw std::runtime_error(dir + ": a tile does not decode");
        bytes += values.size() * sizeof(float);
      }
      t.seconds = std::min(t.seconds, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      t.decoded_bytes = bytes;
    }
    t.tiles = static_cast<int64_t>(list.size());
    out[lod] = t;
  }
  return out;
}

double nrmse(const json& dataset, const std::string& metric, int lod, const char* cls = "all") {
  for (const auto& m : dataset["metrics"])
    if (m["name"] == metric) {
      // The client's default sampling is the GPU's LINEAR filter: "trilinear_plain" (the tool's
      // "trilinear" is the flag-aware sampler since it has one; older reports only have that).
      const json& l = m["lods"][lod];
      const json& v = (l.contains("trilinear_plain") ? l["trilinear_plain"] : l["trilinear"])[cls]["nrmse"];
      return v.is_number() ? v.get<double>() : -1;
    }
  return -1;
}

std::string pct(double v) {
  if (v < 0) return "-";
  char b[32];
  std::snprintf(b, sizeof b, "%.3g %%", 100 * v);
  return b;
}

// "|U|" inside a Markdown table cell must not end the cell.
std::string md(const std::string& s) {
  std::string out;
  for (char c : s) out += c == '|' ? std::string("\\|") : std::string(1, c);
  return out;
}

std::string si(double v) {
  char b[32];
  const char* unit[] = {"", "k", "M", "G", "T"};
  int u = 0;
  while (v >= 1000 && u < 4) v /= 1000, ++u;
  std::snprintf(b, sizeof b, "%.3g %s", v, unit[u]);
  return b;
}

struct WorkerTiming {
  double best_ms = -1;
  double mb_per_s = -1;
};

std::string canonical_dir(const std::string& dir) {
  std::error_code ec;
  const auto p = std::filesystem::weakly_canonical(dir, ec);
  return ec ? dir : p.string();
}

// decode-bench.mjs output: dataset directory -> LoD -> worker timing.
std::map<std::string, std::map<int, WorkerTiming>> read_worker_json(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error(file + ": cannot open");
  const json j = json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.contains("datasets") || !j["datasets"].is_array())
    throw std::runtime_error(file + ": not a decode-bench JSON (no datasets array)");
  std::map<std::string, std::map<int, WorkerTiming>> out;
  for (const auto& d : j["datasets"]) {
    if (!d.contains("dir") || !d["dir"].is_string() || !d.contains("lods") || !d["lods"].is_array())
      throw std::runtime_error(file + ": datasets[]: expected dir and lods");
    auto& lods = out[canonical_dir(d["dir"].get<std::string>())];
    for (const auto& l : d["lods"]) {
      if (!l.contains("lod") || !l["lod"].is_number_integer() || !l.contains("best_ms") || !l["best_ms"].is_number() ||
          !l.contains("mb_per_s") || !l["mb_per_s"].is_number())
        throw std::runtime_error(file + ": datasets[].lods[]: expected lod, best_ms and mb_per_s");
      lods[l["lod"].get<int>()] = {l["best_ms"].get<double>(), l["mb_per_s"].get<double>()};
    }
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: cfdtiles-tradeoff ACCURACY.json [--repeat N] [--worker-json FILE]\n";
    return 2;
  }
  int repeat = 5;
  std::string worker_file;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    if ((a == "--repeat" || a == "--worker-json") && i + 1 >= argc) {
      std::cerr << "cfdtiles-tradeoff: " << a << " needs a value\n";
      return 2;
    }
    if (a == "--repeat")
      repeat = std::max(1, std::atoi(argv[++i]));
    else if (a == "--worker-json")
      worker_file = argv[++i];
    else {
      std::cerr << "cfdtiles-tradeoff: unknown argument " << a << "\n";
      return 2;
    }
  }
  try {
    std::map<std::string, std::map<int, WorkerTiming>> worker;
    if (!worker_file.empty()) worker = read_worker_json(worker_file);
    std::ifstream in(argv[1]);
    if (!in) throw std::runtime_error(std::string(argv[1]) + ": cannot open");
    const json report = json::parse(in);
    // Metrics shown: every scalar and magnitude of the first dataset.
    std::vector<std::string> metrics;
    for (const auto& m : report["datasets"][0]["metrics"])
      if (m["kind"] != "vector") metrics.push_back(m["name"]);
    // The f32 dataset, if present, is the baseline for "added" error.
    const json* base = nullptr;
    for (const auto& d : report["datasets"])
      if (d["encoding"] == "f32") base = &d;

    std::cout << "Case " << report["case"].get<std::string>() << ", " << report["cells"] << " cells; error = NRMSE, "
              << "trilinear, all cells (dense regions in brackets); decode = best of " << repeat
              << " runs of decode_tile over every value tile of the LoD, one thread";
    if (!worker_file.empty())
      std::cout
          << "; worker decode = the web client's decode-worker.js in headless Chromium (bench/web/decode-bench.mjs)";
    std::cout << ".\n\n";
    std::cout << "| LoD | encoding | tiles | stored bytes | decode ms | decode MB/s (float out) |";
    if (!worker_file.empty()) std::cout << " worker decode ms | worker MB/s |";
    std::cout << " GPU R16F | GPU R32F |";
    for (const auto& m : metrics) {
      std::cout << " " << md(m) << " NRMSE (dense) |";
      if (base) std::cout << " " << md(m) << " added vs f32 |";
    }
    std::cout << "\n|---:|---|---:|---:|---:|---:|" << (worker_file.empty() ? "" : "---:|---:|") << "---:|---:|";
    for (size_t i = 0; i < metrics.size(); ++i) std::cout << "---:|" << (base ? "---:|" : "");
    std::cout << "\n";

    std::vector<std::map<int, LodTiming>> timings;
    for (const auto& d : report["datasets"]) timings.push_back(time_decode(d["dir"], repeat));
    const int max_lod = report["datasets"][0]["max_lod"];
    for (int lod = 0; lod <= max_lod; ++lod) {
      for (size_t di = 0; di < report["datasets"].size(); ++di) {
        const json& d = report["datasets"][di];
        uint64_t stored = 0, r16 = 0, r32 = 0;
        for (const auto& q : d["quantities"]) {
          if (q["name"] == kFlagsQuantity || lod >= static_cast<int>(q["lods"].size())) continue;
          stored += q["lods"][lod]["stored_bytes"].get<uint64_t>();
          r16 += q["lods"][lod]["gpu_bytes_r16f"].get<uint64_t>();
          r32 += q["lods"][lod]["gpu_bytes_r32f"].get<uint64_t>();
        }
        const LodTiming& t = timings[di][lod];
        char ms[32], mbs[32];
        std::snprintf(ms, sizeof ms, "%.2f", t.seconds * 1e3);
        std::snprintf(mbs, sizeof mbs, "%.0f", t.seconds > 0 ? t.decoded_bytes / t.seconds / 1e6 : 0.0);
        std::cout << "| " << lod << " | " << d["encoding"].get<std::string>() << " | " << t.tiles << " | " << si(stored)
                  << "B | " << ms << " | " << mbs << " |";
        if (!worker_file.empty()) {
          // A dataset or LoD the browser bench did not cover shows "-".
          WorkerTiming w;
          const auto it = worker.find(canonical_dir(d["dir"].get<std::string>()));
          if (it != worker.end() && it->second.count(lod)) w = it->second.at(lod);
          char wms[32] = "-", wmbs[32] = "-";
          if (w.best_ms >= 0) std::snprintf(wms, sizeof wms, "%.2f", w.best_ms);
          if (w.mb_per_s >= 0) std::snprintf(wmbs, sizeof wmbs, "%.0f", w.mb_per_s);
          std::cout << " " << wms << " | " << wmbs << " |";
        }
        std::cout << " " << si(r16) << "B | " << si(r32) << "B |";
        for (const auto& m : metrics) {
          std::cout << " " << pct(nrmse(d, m, lod)) << " (" << pct(nrmse(d, m, lod, "dense")) << ") |";
          if (base) {
            char added[32];
            std::snprintf(added, sizeof added, "%+.2e", nrmse(d, m, lod) - nrmse(*base, m, lod));
            std::cout << " " << added << " |";
          }
        }
        std::cout << "\n";
      }
    }
  } catch (const std::exception& e) {
    std::cerr << "cfdtiles-tradeoff: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

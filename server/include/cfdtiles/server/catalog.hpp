#pragma once
// The datasets served. A Catalog is one immutable snapshot (shared by all threads without
// locks): the datasets that loaded and cross-checked, and the ones that did not, each with the
// message naming the file and what is wrong. LiveCatalog holds the current snapshot; the
// watcher (catalog_watch.hpp) replaces it when a dataset is published, rebuilt or removed,
// and each request works on the snapshot it started with.
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "cfdtiles/manifest.hpp"
#include "cfdtiles/pack.hpp"
#include "cfdtiles/server/body.hpp"

namespace cfdtiles::server {

struct DatasetSpec {
  std::string name;  // URL name
  std::filesystem::path dir;
};
// "--data DIR" (named after the directory) or "--data name=DIR"; nullopt + error if the
// name is not [A-Za-z0-9._-]{1,64} or starts with '.'.
std::optional<DatasetSpec> parse_dataset_spec(std::string_view arg, std::string& error);

struct ServedFile {
  std::shared_ptr<const FileHandle> file;
  uint64_t size = 0;
  std::string etag;
};

// Per-dataset request counters for /metrics, carried over when a dataset is reloaded.
struct DatasetCounters {
  std::atomic<uint64_t> requests{0}, bytes{0}, server_errors{0};
};

struct Dataset {
  uint64_t uid = 0;  // unique per load: keys the tile cache, so a rebuilt dataset never hits old bytes
  std::string name;
  std::filesystem::path dir;
  Manifest manifest;
  std::shared_ptr<const std::vector<uint8_t>> manifest_bytes;  // manifest.json as stored
  std::string manifest_etag;
  std::optional<PackReader> pack;
  ServedFile pack_file;                                     // tiles.pack, for Range access
  std::shared_ptr<const std::vector<uint8_t>> index_bytes;  // tiles.idx as stored
  std::string index_etag;
  std::optional<ServedFile> geometry;  // geometry.glb when the manifest lists one
  std::shared_ptr<DatasetCounters> counters = std::make_shared<DatasetCounters>();
};

// A dataset that is configured (or lies in a data root) but cannot be served: its URLs answer
// 503 with `error`, and the others are not affected.
struct UnavailableDataset {
  std::string name;
  std::filesystem::path dir;
  std::string error;
  std::shared_ptr<DatasetCounters> counters = std::make_shared<DatasetCounters>();
};

class Catalog {
 public:
  // All of `specs`, or nullopt + the first error (a name used twice, a dataset that does not load).
  static std::optional<Catalog> load(const std::vector<DatasetSpec>& specs, std::string& error);
  // A snapshot of datasets already loaded and of unavailable ones (names unique across both).
  static Catalog assemble(std::vector<std::shared_ptr<const Dataset>> ok, std::vector<UnavailableDataset> bad);
  // Loads one dataset directory; nullopt + error naming the file on any problem.
  static std::unique_ptr<Dataset> load_dataset(const DatasetSpec& spec, std::string& error);

  // Position in datasets() or -1.
  int find(std::string_view name) const;
  const std::vector<std::shared_ptr<const Dataset>>& datasets() const { return datasets_; }
  const std::vector<UnavailableDataset>& unavailable() const { return unavailable_; }
  const UnavailableDataset* find_unavailable(std::string_view name) const;
  // The per-dataset lines of /metrics (up, requests, bytes, server errors).
  std::string prometheus_text() const;
  // JSON body of GET /api/datasets (built once).
  const std::shared_ptr<const std::vector<uint8_t>>& list_json() const { return list_json_; }
  const std::string& list_etag() const { return list_etag_; }

 private:
  void make_list();
  std::vector<std::shared_ptr<const Dataset>> datasets_;
  std::vector<UnavailableDataset> unavailable_;
  std::shared_ptr<const std::vector<uint8_t>> list_json_;
  std::string list_etag_;
};

// The current snapshot; replaced whole, read by every request.
class LiveCatalog {
 public:
  explicit LiveCatalog(std::shared_ptr<const Catalog> first) : current_(std::move(first)) {}
  std::shared_ptr<const Catalog> current() const {
    std::lock_guard lock(mu_);
    return current_;
  }
  void publish(std::shared_ptr<const Catalog> next) {
    std::lock_guard lock(mu_);
    current_ = std::move(next);
  }

 private:
  mutable std::mutex mu_;
  std::shared_ptr<const Catalog> current_;
};

}  // namespace cfdtiles::server

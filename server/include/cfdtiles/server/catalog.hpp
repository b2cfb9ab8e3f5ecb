#pragma once
// The datasets served, loaded and cross-checked once at start and immutable afterwards
// (shared by all threads without locks). A dataset whose manifest, index, pack or geometry
// is missing, damaged or inconsistent is refused with a message naming the file.
#include <cstdint>
#include <filesystem>
#include <memory>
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

struct Dataset {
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
};

class Catalog {
 public:
  static std::optional<Catalog> load(const std::vector<DatasetSpec>& specs, std::string& error);
  // Loads one dataset directory; nullopt + error naming the file on any problem.
  static std::unique_ptr<Dataset> load_dataset(const DatasetSpec& spec, std::string& error);

  // Position in datasets() or -1.
  int find(std::string_view name) const;
  const std::vector<std::unique_ptr<Dataset>>& datasets() const { return datasets_; }
  // JSON body of GET /api/datasets (built once).
  const std::shared_ptr<const std::vector<uint8_t>>& list_json() const { return list_json_; }
  const std::string& list_etag() const { return list_etag_; }

 private:
  std::vector<std::unique_ptr<Dataset>> datasets_;
  std::shared_ptr<const std::vector<uint8_t>> list_json_;
  std::string list_etag_;
};

}  // namespace cfdtiles::server

#include "cfdtiles/server/catalog.hpp"

#include <fcntl.h>
#include <sys/stat.h>

#include <cstring>
#include <nlohmann/json.hpp>

#include "cfdtiles/hash.hpp"
#include "cfdtiles/server/http_util.hpp"

namespace cfdtiles::server {

namespace fs = std::filesystem;

std::optional<DatasetSpec> parse_dataset_spec(std::string_view arg, std::string& error) {
  DatasetSpec spec;
  const size_t eq = arg.find('=');
  if (eq != std::string_view::npos) {
    spec.name = std::string(arg.substr(0, eq));
    spec.dir = std::string(arg.substr(eq + 1));
  } else {
    spec.dir = std::string(arg);
    fs::path p = spec.dir;
    while (!p.empty() && p.filename().empty()) p = p.parent_path();  // "dir/" → "dir"
    spec.name = p.filename().string();
  }
  bool ok = !spec.name.empty() && spec.name.size() <= 64 && spec.name.front() != '.';
  for (char c : spec.name)
    ok = ok && ((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' || c == '_' ||
                c == '-');
  if (!ok) {
    error = "--data " + std::string(arg) + ": dataset name '" + spec.name +
            "' must be 1-64 characters of [A-Za-z0-9._-], not starting with '.' (use --data name=DIR)";
    return std::nullopt;
  }
  if (spec.dir.empty()) {
    error = "--data " + std::string(arg) + ": empty directory";
    return std::nullopt;
  }
  return spec;
}

namespace {

// Opens `path` read-only and reads it whole when `contents` is given.
std::optional<ServedFile> open_file(const fs::path& path, std::vector<uint8_t>* contents, std::string& error) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    error = path.string() + ": " + std::strerror(errno);
    return std::nullopt;
  }
  ServedFile f;
  f.file = std::make_shared<const FileHandle>(fd);
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    error = path.string() + ": not a regular file";
    return std::nullopt;
  }
  f.size = static_cast<uint64_t>(st.st_size);
  if (contents) {
    contents->resize(f.size);
    uint64_t done = 0;
    while (done < f.size) {
      const ssize_t n = ::pread(fd, contents->data() + done, f.size - done, static_cast<off_t>(done));
      if (n <= 0) {
        error =
            path.string() + ": read failed after " + std::to_string(done) + " of " + std::to_string(f.size) + " bytes";
        return std::nullopt;
      }
      done += static_cast<uint64_t>(n);
    }
  }
  return f;
}

// Index entries must name tiles the manifest describes, or lookups by name could not reach
// them and the per-quantity headers would lie.
bool check_entries(const Dataset& d, std::string& error) {
  const Manifest& m = d.manifest;
  const auto& entries = d.pack->entries();
  const std::string idx = (d.dir / "tiles.idx").string();
  if (m.index_entries != entries.size()) {
    error =
        idx + ": " + std::to_string(entries.size()) + " entries, manifest.json says " + std::to_string(m.index_entries);
    return false;
  }
  if (m.pack_bytes != d.pack->pack_size()) {
    error = (d.dir / "tiles.pack").string() + ": " + std::to_string(d.pack->pack_size()) +
            " bytes, manifest.json says " + std::to_string(m.pack_bytes);
    return false;
  }
  const size_t times = m.times.size();
  for (size_t i = 0; i < entries.size(); ++i) {
    const IndexEntry& e = entries[i];
    std::string what;
    if (e.quantity >= m.quantities.size())
      what = "quantity " + std::to_string(e.quantity) + " not in manifest.json";
    else if (static_cast<uint8_t>(m.quantities[e.quantity].encoding) != e.encoding)
      what = "encoding " + std::to_string(e.encoding) + " differs from manifest.json's for " +
             m.quantities[e.quantity].name;
    else if (e.lod > m.max_lod)
      what = "lod " + std::to_string(e.lod) + " > max_lod " + std::to_string(m.max_lod);
    else if (e.time >= times)
      what = "time " + std::to_string(e.time) + " not in manifest.json";
    else if (!m.region(e.region))
      what = "region " + std::to_string(e.region) + " not in manifest.json regions";
    if (!what.empty()) {
      error = idx + ": entry " + std::to_string(i) + ": " + what;
      return false;
    }
  }
  return true;
}

std::shared_ptr<const std::vector<uint8_t>> to_bytes(const std::string& s) {
  return std::make_shared<const std::vector<uint8_t>>(s.begin(), s.end());
}

}  // namespace

std::unique_ptr<Dataset> Catalog::load_dataset(const DatasetSpec& spec, std::string& error) {
  static std::atomic<uint64_t> next_uid{1};
  auto d = std::make_unique<Dataset>();
  d->uid = next_uid.fetch_add(1);
  d->name = spec.name;
  d->dir = spec.dir;
  std::error_code ec;
  if (!fs::is_directory(spec.dir, ec)) {
    error = spec.dir.string() + ": not a dataset directory (missing or not a directory)";
    return nullptr;
  }
  const fs::path manifest_path = spec.dir / "manifest.json";
  auto manifest_bytes = std::make_shared<std::vector<uint8_t>>();
  if (!open_file(manifest_path, manifest_bytes.get(), error)) return nullptr;
  std::string why;
  auto m = parse_manifest(
      std::string_view(reinterpret_cast<const char*>(manifest_bytes->data()), manifest_bytes->size()), why);
  if (!m) {
    error = manifest_path.string() + ": " + why;
    return nullptr;
  }
  d->manifest = std::move(*m);
  d->manifest_etag = quoted_etag(xxh64(*manifest_bytes));
  d->manifest_bytes = std::move(manifest_bytes);

  d->pack = PackReader::open(spec.dir, why);
  if (!d->pack) {
    error = why;
    if (error.find(spec.dir.string()) == std::string::npos) error = spec.dir.string() + ": " + error;
    return nullptr;
  }
  if (!check_entries(*d, error)) return nullptr;

  auto index_bytes = std::make_shared<std::vector<uint8_t>>();
  if (!open_file(spec.dir / "tiles.idx", index_bytes.get(), error)) return nullptr;
  d->index_etag = quoted_etag(xxh64(*index_bytes));
  d->index_bytes = std::move(index_bytes);

  auto pack_file = open_file(spec.dir / "tiles.pack", nullptr, error);
  if (!pack_file) return nullptr;
  d->pack_file = std::move(*pack_file);
  // The pack's identity is its index (entry hashes cover every tile's bytes).
  d->pack_file.etag = etag_pair(xxh64(*d->index_bytes), d->pack_file.size);

  if (!d->manifest.geometry.empty()) {
    const GeometryFile& g = d->manifest.geometry.front();
    if (g.file.empty() || g.file.find('/') != std::string::npos || g.file.front() == '.') {
      error = manifest_path.string() + ": geometry[0].file '" + g.file + "' must be a plain file name";
      return nullptr;
    }
    std::vector<uint8_t> glb;
    auto gf = open_file(spec.dir / g.file, &glb, error);
    if (!gf) return nullptr;
    if (gf->size != g.bytes) {
      error = (spec.dir / g.file).string() + ": " + std::to_string(gf->size) + " bytes, manifest.json says " +
              std::to_string(g.bytes);
      return nullptr;
    }
    if (glb.size() < 12 || std::memcmp(glb.data(), "glTF", 4) != 0) {
      error = (spec.dir / g.file).string() + ": not a binary glTF file (no 'glTF' magic)";
      return nullptr;
    }
    gf->etag = quoted_etag(xxh64(glb));
    d->geometry = std::move(*gf);
  }
  return d;
}

std::optional<Catalog> Catalog::load(const std::vector<DatasetSpec>& specs, std::string& error) {
  std::vector<std::shared_ptr<const Dataset>> ok;
  for (const DatasetSpec& spec : specs) {
    for (const auto& d : ok)
      if (d->name == spec.name) {
        error = "--data " + spec.dir.string() + ": dataset name '" + spec.name + "' used twice (use --data name=DIR)";
        return std::nullopt;
      }
    auto d = load_dataset(spec, error);
    if (!d) return std::nullopt;
    ok.push_back(std::move(d));
  }
  return assemble(std::move(ok), {});
}

Catalog Catalog::assemble(std::vector<std::shared_ptr<const Dataset>> ok, std::vector<UnavailableDataset> bad) {
  Catalog c;
  c.datasets_ = std::move(ok);
  c.unavailable_ = std::move(bad);
  c.make_list();
  return c;
}

void Catalog::make_list() {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& d : datasets_) {
    const Manifest& m = d->manifest;
    nlohmann::json q = nlohmann::json::array();
    for (const Quantity& qu : m.quantities)
      q.push_back({{"name", qu.name},
                   {"kind", qu.kind},
                   {"components", qu.components},
                   {"encoding", std::string(encoding_name(qu.encoding))},
                   {"units", qu.units}});
    list.push_back({{"name", d->name},
                    {"status", "ok"},
                    {"url", "/api/datasets/" + d->name},
                    {"cells", m.source_cells},
                    {"time", m.source_time},
                    {"times", m.times},
                    {"grid", m.grid.dims},
                    {"regions", m.regions.size()},
                    {"max_lod", m.max_lod},
                    {"halo", m.halo},
                    {"quantities", q},
                    {"tiles", m.index_entries},
                    {"pack_bytes", m.pack_bytes},
                    {"geometry", d->geometry.has_value()}});
  }
  for (const auto& u : unavailable_)
    list.push_back({{"name", u.name}, {"status", "unavailable"}, {"url", "/api/datasets/" + u.name}, {"error", u.error}});
  list_json_ = to_bytes(list.dump(2) + "\n");
  list_etag_ = quoted_etag(xxh64(*list_json_));
}

int Catalog::find(std::string_view name) const {
  for (size_t i = 0; i < datasets_.size(); ++i)
    if (datasets_[i]->name == name) return static_cast<int>(i);
  return -1;
}

const UnavailableDataset* Catalog::find_unavailable(std::string_view name) const {
  for (const auto& u : unavailable_)
    if (u.name == name) return &u;
  return nullptr;
}

std::string Catalog::prometheus_text() const {
  std::string up = "# HELP cfdtiles_dataset_up Whether the dataset is served (0: unavailable).\n"
                   "# TYPE cfdtiles_dataset_up gauge\n";
  std::string req = "# HELP cfdtiles_dataset_requests_total Responses about the dataset.\n"
                    "# TYPE cfdtiles_dataset_requests_total counter\n";
  std::string bytes = "# HELP cfdtiles_dataset_response_bytes_total Body bytes sent about the dataset.\n"
                      "# TYPE cfdtiles_dataset_response_bytes_total counter\n";
  std::string err = "# HELP cfdtiles_dataset_server_errors_total 5xx responses about the dataset.\n"
                    "# TYPE cfdtiles_dataset_server_errors_total counter\n";
  auto add = [&](const std::string& name, bool ok, const DatasetCounters& c) {
    const std::string label = "{dataset=\"" + name + "\"} ";
    up += "cfdtiles_dataset_up" + label + (ok ? "1\n" : "0\n");
    req += "cfdtiles_dataset_requests_total" + label + std::to_string(c.requests.load()) + "\n";
    bytes += "cfdtiles_dataset_response_bytes_total" + label + std::to_string(c.bytes.load()) + "\n";
    err += "cfdtiles_dataset_server_errors_total" + label + std::to_string(c.server_errors.load()) + "\n";
  };
  for (const auto& d : datasets_) add(d->name, true, *d->counters);
  for (const auto& u : unavailable_) add(u.name, false, *u.counters);
  return up + req + bytes + err;
}

}  // namespace cfdtiles::server

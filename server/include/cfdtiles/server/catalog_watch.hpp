#pragma once
// Keeps a LiveCatalog in step with the disk: the --data directories and every dataset folder
// in the --data-root directories. A scan stats each candidate's files (directory, manifest,
// index, pack, geometry: inode, size, mtime); a candidate whose files changed is loaded again,
// one that fails to load becomes unavailable with its error, one that is gone is dropped, and
// a new snapshot is published when anything changed. Datasets whose files did not change keep
// their loaded state (and tile-cache identity), so a scan costs a few stat() calls each.
//
// The thread wakes on inotify events (a rename into a root, a file changed in a dataset
// folder) and in any case every `interval`, so a missed or unsupported event (network file
// systems) costs at most one interval.
#include <atomic>
#include <chrono>
#include <filesystem>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "cfdtiles/server/catalog.hpp"

namespace cfdtiles::server {

class CatalogWatcher {
 public:
  using Log = std::function<void(const std::string&)>;
  CatalogWatcher(std::vector<DatasetSpec> datasets, std::vector<std::filesystem::path> roots, LiveCatalog& live,
                 Log log = {});
  ~CatalogWatcher();
  CatalogWatcher(const CatalogWatcher&) = delete;
  CatalogWatcher& operator=(const CatalogWatcher&) = delete;

  // One pass (the thread's, or a caller's before it starts); true when it published.
  bool scan();
  void start(std::chrono::milliseconds interval = std::chrono::milliseconds(1000));
  void stop();

 private:
  struct Stamp {
    uint64_t ino = 0, size = 0;
    int64_t mtime_ns = 0;
    bool operator==(const Stamp&) const = default;
  };
  using Signature = std::vector<Stamp>;
  struct Known {
    std::filesystem::path dir;
    Signature signature;
    std::shared_ptr<const Dataset> ok;  // or
    UnavailableDataset bad;
    std::optional<std::chrono::steady_clock::time_point> missing_since;  // not found by a scan
  };
  static Signature signature_of(const std::filesystem::path& dir);
  std::vector<DatasetSpec> candidates(std::vector<UnavailableDataset>& misnamed) const;
  std::vector<std::filesystem::path> watched_dirs() const;
  void run(std::chrono::milliseconds interval);

  std::vector<DatasetSpec> datasets_;
  std::vector<std::filesystem::path> roots_;
  LiveCatalog& live_;
  Log log_;
  std::mutex scan_mu_;
  std::map<std::string, Known> known_;
  std::vector<std::string> extras_;  // misnamed or duplicate folders of the last scan
  std::thread thread_;
  int wake_fd_ = -1;  // eventfd that stop() writes
  std::atomic<bool> stopping_{false};
};

}  // namespace cfdtiles::server

#include "cfdtiles/server/catalog_watch.hpp"

#include <poll.h>
#include <sys/eventfd.h>
#include <sys/inotify.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <set>

namespace cfdtiles::server {

namespace fs = std::filesystem;

namespace {
// The files whose change means "load again"; geometry.glb is the writer's name for the walls.
constexpr const char* kWatchedFiles[] = {"", "manifest.json", "tiles.idx", "tiles.pack", "geometry.glb"};
constexpr auto kGoneAfter = std::chrono::milliseconds(400);
constexpr uint32_t kEvents = IN_CREATE | IN_DELETE | IN_MOVED_FROM | IN_MOVED_TO | IN_CLOSE_WRITE | IN_MODIFY |
                             IN_ATTRIB | IN_DELETE_SELF | IN_MOVE_SELF;
}  // namespace

CatalogWatcher::CatalogWatcher(std::vector<DatasetSpec> datasets, std::vector<fs::path> roots, LiveCatalog& live,
                               Log log)
    : datasets_(std::move(datasets)), roots_(std::move(roots)), live_(live), log_(std::move(log)) {}

CatalogWatcher::~CatalogWatcher() { stop(); }

CatalogWatcher::Signature CatalogWatcher::signature_of(const fs::path& dir) {
  Signature s;
  for (const char* name : kWatchedFiles) {
    struct stat st {};
    Stamp stamp;
    if (::stat((*name ? dir / name : dir).c_str(), &st) == 0)
      stamp = Stamp{static_cast<uint64_t>(st.st_ino), static_cast<uint64_t>(st.st_size),
                    static_cast<int64_t>(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec};
    s.push_back(stamp);
  }
  return s;
}

// The --data directories, then each root's dataset folders in name order. A folder whose name
// cannot be a dataset name is reported, not served.
std::vector<DatasetSpec> CatalogWatcher::candidates(std::vector<UnavailableDataset>& misnamed) const {
  std::vector<DatasetSpec> out = datasets_;
  for (const fs::path& root : roots_) {
    std::error_code ec;
    std::vector<fs::path> dirs;
    for (fs::directory_iterator it(root, ec), end; !ec && it != end; it.increment(ec)) {
      const std::string name = it->path().filename().string();
      if (name.empty() || name.front() == '.' || name.find(".tmp-") != std::string::npos) continue;
      std::error_code e2;
      if (!it->is_directory(e2) || !fs::is_regular_file(it->path() / "manifest.json", e2)) continue;
      dirs.push_back(it->path());
    }
    std::sort(dirs.begin(), dirs.end());
    for (const fs::path& d : dirs) {
      std::string error;
      auto spec = parse_dataset_spec(d.filename().string() + "=" + d.string(), error);
      if (spec)
        out.push_back(std::move(*spec));
      else
        misnamed.push_back(UnavailableDataset{d.filename().string(), d, error});
    }
  }
  return out;
}

bool CatalogWatcher::scan() {
  std::lock_guard lock(scan_mu_);
  std::vector<UnavailableDataset> misnamed;
  const std::vector<DatasetSpec> specs = candidates(misnamed);
  std::map<std::string, Known> next;
  bool changed = false;
  std::vector<std::shared_ptr<const Dataset>> ok;
  std::vector<UnavailableDataset> bad;
  for (const DatasetSpec& spec : specs) {
    if (auto dup = next.find(spec.name); dup != next.end()) {
      misnamed.push_back(UnavailableDataset{spec.name, spec.dir,
                                            spec.dir.string() + ": dataset name '" + spec.name +
                                                "' is already taken by " + dup->second.dir.string()});
      continue;
    }
    Signature sig = signature_of(spec.dir);
    auto prev = known_.find(spec.name);
    Known k;
    if (prev != known_.end() && prev->second.dir == spec.dir && prev->second.signature == sig) {
      k = prev->second;
      k.missing_since.reset();
    } else {
      // The files are opened one by one: a rebuild renamed in meanwhile would give a manifest
      // of one version and a pack of the other. A load counts only when the files' signature
      // is the same after it as before; a failure is believed only when it happens twice.
      std::string error;
      std::unique_ptr<Dataset> d;
      for (int attempt = 0; attempt < 5; ++attempt) {
        if (attempt > 0) std::this_thread::sleep_for(std::chrono::milliseconds(50));
        d = Catalog::load_dataset(spec, error);
        const Signature after = signature_of(spec.dir);
        const bool stable = after == sig;
        sig = after;
        if (stable && (d || attempt > 0)) break;
        d.reset();
      }
      if (!d && error.empty()) error = spec.dir.string() + ": its files kept changing while it was read";
      std::shared_ptr<DatasetCounters> counters =
          prev == known_.end() ? std::make_shared<DatasetCounters>()
                               : (prev->second.ok ? prev->second.ok->counters : prev->second.bad.counters);
      k.dir = spec.dir;
      k.signature = sig;
      if (d) {
        d->counters = counters;
        k.ok = std::move(d);
        if (log_) log_("serving dataset " + spec.name + " from " + spec.dir.string());
      } else {
        k.bad = UnavailableDataset{spec.name, spec.dir, error, counters};
        if (log_) log_("dataset " + spec.name + " is unavailable: " + error);
      }
      changed = true;
    }
    if (k.ok)
      ok.push_back(k.ok);
    else
      bad.push_back(k.bad);
    next.emplace(spec.name, std::move(k));
  }
  // A dataset that vanished is kept (served from its open files) until a scan at least
  // kGoneAfter later still misses it: replacing a dataset is two renames, and a scan that
  // falls between them must not drop it.
  const auto now = std::chrono::steady_clock::now();
  for (auto& [name, k] : known_) {
    if (next.count(name)) continue;
    if (!k.missing_since) k.missing_since = now;
    if (now - *k.missing_since < kGoneAfter) {
      if (k.ok)
        ok.push_back(k.ok);
      else
        bad.push_back(k.bad);
      next.emplace(name, k);
      continue;
    }
    changed = true;
    if (log_) log_("dataset " + name + " is gone from " + k.dir.string());
  }
  // Folders that cannot be served under their name: listed (with why), never served.
  std::vector<std::string> extras;
  for (auto& m : misnamed) {
    extras.push_back(m.dir.string() + "\n" + m.error);
    if (log_ && std::find(extras_.begin(), extras_.end(), extras.back()) == extras_.end()) log_(m.error);
    bad.push_back(std::move(m));
  }
  changed = changed || extras != extras_;
  extras_ = std::move(extras);
  known_ = std::move(next);
  if (changed)
    live_.publish(std::make_shared<const Catalog>(Catalog::assemble(std::move(ok), std::move(bad))));
  return changed;
}

std::vector<fs::path> CatalogWatcher::watched_dirs() const {
  std::set<fs::path> dirs(roots_.begin(), roots_.end());
  for (const DatasetSpec& s : datasets_) {
    dirs.insert(s.dir);
    // A rebuild renames a new directory over the old one: the parent sees it.
    if (s.dir.has_parent_path()) dirs.insert(s.dir.parent_path());
  }
  for (const auto& [name, k] : known_) dirs.insert(k.dir);
  return {dirs.begin(), dirs.end()};
}

void CatalogWatcher::start(std::chrono::milliseconds interval) {
  if (thread_.joinable()) return;
  wake_fd_ = ::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
  stopping_ = false;
  thread_ = std::thread([this, interval] { run(interval); });
}

void CatalogWatcher::stop() {
  if (!thread_.joinable()) return;
  stopping_ = true;
  const uint64_t one = 1;
  if (wake_fd_ >= 0 && ::write(wake_fd_, &one, sizeof one) < 0) {
    // The thread still wakes at its next interval.
  }
  thread_.join();
  if (wake_fd_ >= 0) ::close(wake_fd_);
  wake_fd_ = -1;
}

void CatalogWatcher::run(std::chrono::milliseconds interval) {
  const int in = ::inotify_init1(IN_NONBLOCK | IN_CLOEXEC);  // -1: scan on the interval only
  alignas(struct inotify_event) char events[16384];
  while (!stopping_) {
    if (in >= 0) {
      std::lock_guard lock(scan_mu_);
      for (const fs::path& d : watched_dirs()) ::inotify_add_watch(in, d.c_str(), kEvents);
    }
    pollfd fds[2] = {{wake_fd_, POLLIN, 0}, {in, POLLIN, 0}};
    const int n = ::poll(fds, in >= 0 ? 2 : 1, static_cast<int>(interval.count()));
    if (stopping_) break;
    if (n > 0 && in >= 0 && (fds[1].revents & POLLIN)) {
      // Let a burst of events (a build's renames, a copy in progress) settle, then drain them.
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      while (::read(in, events, sizeof events) > 0) {
      }
    }
    try {
      scan();
    } catch (const std::exception& e) {
      if (log_) log_(std::string("catalog scan failed: ") + e.what());
    }
  }
  if (in >= 0) ::close(in);
}

}  // namespace cfdtiles::server

// cfdtiles-serve: load and check the datasets (watched from then on), listen, serve until
// SIGINT/SIGTERM.
#include <signal.h>

#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/address.hpp>
#include <boost/asio/signal_set.hpp>
#include <boost/asio/steady_timer.hpp>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <iostream>
#include <thread>
#include <vector>

#include "cfdtiles/server/catalog_watch.hpp"
#include "listener.hpp"

namespace srv = cfdtiles::server;
namespace net = boost::asio;

namespace {

int serve(const srv::Config& cfg) {
  std::string error;
  // One bad dataset never keeps the others offline: it is listed as unavailable (503), and
  // the watcher serves it as soon as its files are good.
  srv::LiveCatalog catalogs(std::make_shared<const srv::Catalog>(srv::Catalog::assemble({}, {})));
  std::vector<std::filesystem::path> roots(cfg.data_roots.begin(), cfg.data_roots.end());
  for (const auto& root : roots) {
    std::error_code ec;
    if (!std::filesystem::is_directory(root, ec)) {
      std::cerr << "cfdtiles-serve: --data-root " << root.string() << ": not a directory\n";
      return 1;
    }
  }
  srv::CatalogWatcher watcher(cfg.datasets, roots, catalogs,
                              [](const std::string& line) { std::cerr << "cfdtiles-serve: " << line << "\n"; });
  watcher.scan();
  std::optional<srv::StaticFiles> web;
  if (!cfg.web.empty()) {
    web = srv::StaticFiles::open(cfg.web, error);
    if (!web) {
      std::cerr << "cfdtiles-serve: " << error << "\n";
      return 1;
    }
  }
  std::unique_ptr<srv::AccessLog> log;
  if (!cfg.access_log.empty()) {
    log = srv::AccessLog::open(cfg.access_log, error);
    if (!log) {
      std::cerr << "cfdtiles-serve: " << error << "\n";
      return 1;
    }
  }
  boost::system::error_code ec;
  const auto address = net::ip::make_address(cfg.bind, ec);
  if (ec) {
    std::cerr << "cfdtiles-serve: --bind " << cfg.bind << ": not an IP address\n";
    return 1;
  }

  srv::TileCache cache(cfg.cache_bytes);
  srv::Metrics metrics;
  srv::IsoService iso(cfg.iso_workers, cfg.iso_queue, cfg.iso_max_triangles, cfg.iso_cache_bytes);
  srv::Shared shared(cfg, catalogs, cache, metrics, web ? &*web : nullptr, &iso, log.get());

  const int threads = cfg.threads > 0 ? cfg.threads : std::max(1u, std::thread::hardware_concurrency());
  // One io_context per thread, each run by that thread alone (concurrency hint 1 lets Asio
  // skip its internal locking); the work guards keep idle ones running.
  std::vector<std::unique_ptr<net::io_context>> workers;
  std::vector<net::io_context*> worker_ptrs;
  std::vector<net::executor_work_guard<net::io_context::executor_type>> guards;
  for (int i = 0; i < threads; ++i) {
    workers.push_back(std::make_unique<net::io_context>(1));
    worker_ptrs.push_back(workers.back().get());
    guards.push_back(net::make_work_guard(*workers.back()));
  }
  net::io_context& ioc = *workers.front();
  auto listener = std::make_shared<srv::Listener>(worker_ptrs, shared);
  if (!listener->open(srv::tcp::endpoint(address, cfg.port), error)) {
    std::cerr << "cfdtiles-serve: " << error << "\n";
    return 1;
  }
  listener->run();

  // Shutdown: stop accepting, close idle connections, let in-flight responses finish (up
  // to --shutdown-grace), then stop.
  net::signal_set signals(ioc, SIGINT, SIGTERM);
  net::steady_timer drain(ioc);
  std::chrono::steady_clock::time_point deadline;
  std::function<void()> poll = [&] {
    if (metrics.open_connections() <= 0 || std::chrono::steady_clock::now() >= deadline) {
      for (auto& w : workers) w->stop();
      return;
    }
    drain.expires_after(std::chrono::milliseconds(20));
    drain.async_wait([&](boost::system::error_code) { poll(); });
  };
  signals.async_wait([&](boost::system::error_code wait_ec, int) {
    if (wait_ec) return;
    shared.stopping = true;
    listener->stop();
    shared.registry.stop_all();
    deadline = std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                      std::chrono::duration<double>(cfg.shutdown_grace_s));
    poll();
  });

  const auto ep = listener->local_endpoint();
  const std::string host = ep.address().is_v6() ? "[" + ep.address().to_string() + "]" : ep.address().to_string();
  std::printf("listening on http://%s:%u/\n", host.c_str(), static_cast<unsigned>(ep.port()));
  std::fflush(stdout);

  watcher.start();
  std::vector<std::thread> pool;
  for (int i = 1; i < threads; ++i) pool.emplace_back([w = workers[i].get()] { w->run(); });
  ioc.run();
  for (auto& t : pool) t.join();
  watcher.stop();
  iso.stop();  // before the io_contexts go: a finished extraction posts its answer to one
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  ::signal(SIGPIPE, SIG_IGN);
  std::string error;
  auto cfg = srv::parse_args(std::vector<std::string>(argv + 1, argv + argc), error);
  if (!cfg) {
    std::cerr << "cfdtiles-serve: " << error << "\n";
    return 2;
  }
  if (cfg->help) {
    std::cout << srv::usage();
    return 0;
  }
  try {
    return serve(*cfg);
  } catch (const std::exception& e) {
    std::cerr << "cfdtiles-serve: " << e.what() << "\n";
    return 1;
  }
}

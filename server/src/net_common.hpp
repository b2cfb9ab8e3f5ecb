#pragma once
// What the listener and the sessions share: configuration, the handler's context, the
// access log, the registry used to stop idle sessions at shutdown, and the one error
// reporter.
#include <atomic>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core/error.hpp>
#include <chrono>
#include <memory>
#include <mutex>
#include <unordered_map>

#include "access_log.hpp"
#include "cfdtiles/server/config.hpp"
#include "cfdtiles/server/handler.hpp"

namespace cfdtiles::server {

namespace net = boost::asio;
namespace beast = boost::beast;
using tcp = net::ip::tcp;

// Reports a network error on stderr, except the ones that are a normal part of a
// connection's life (peer closed, reset, timed out, cancelled at shutdown).
void fail(const beast::error_code& ec, const char* what);

class Session;

class SessionRegistry {
 public:
  void add(Session* s, std::weak_ptr<Session> w);
  void remove(Session* s);
  // Asks every live session to stop after its current response (idle ones close now).
  void stop_all();

 private:
  std::mutex mu_;
  std::unordered_map<Session*, std::weak_ptr<Session>> sessions_;
};

struct Shared {
  Shared(const Config& c, const LiveCatalog& cat, TileCache& cache, Metrics& m, const StaticFiles* web, IsoService* iso,
         AccessLog* l)
      : config(c), catalogs(cat), cache(cache), metrics(m), web(web), iso(iso), log(l) {}
  const Config& config;
  const LiveCatalog& catalogs;  // each request takes the current snapshot
  TileCache& cache;
  Metrics& metrics;
  const StaticFiles* web;
  IsoService* iso;  // iso-surface workers
  AccessLog* log = nullptr;  // nullptr: no access log
  SessionRegistry registry;
  std::atomic<bool> stopping{false};
  std::chrono::steady_clock::duration timeout() const {
    return std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(config.timeout_s));
  }
};

}  // namespace cfdtiles::server

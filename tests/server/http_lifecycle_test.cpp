// The server as a process: many concurrent clients, clean shutdown with a response in
// flight, damaged datasets unavailable (503) from the start, damage after start taking the
// dataset offline without a wrong byte, access log.
#include <signal.h>

#include <atomic>
#include <fstream>
#include <random>
#include <thread>

#include "serve_fixture.hpp"

namespace {

using namespace cfdtiles;
using namespace cfdtiles::test;
namespace fs = std::filesystem;

TEST(Lifecycle, ManyConcurrentClients) {
  TempDir tmp("server-many");
  const FixtureDataset data = write_fixture_dataset(tmp.path() / "ds");
  ServerProcess server({"--data", (tmp.path() / "ds").string(), "--threads", "2", "--cache", "64k"});
  std::vector<std::pair<std::string, std::string>> urls;  // url, expected body
  for (const auto& [key, t] : data.tiles)
    urls.emplace_back("/api/datasets/ds/tiles/" + std::to_string(key.region) + "/" +
                          data.manifest.quantities[key.quantity].name + "/" + std::to_string(key.lod),
                      std::string(t.stored.begin(), t.stored.end()));
  constexpr int kThreads = 64, kRequests = 50;
  std::atomic<int> ok{0}, bad{0};
  std::vector<std::thread> threads;
  for (int i = 0; i < kThreads; ++i)
    threads.emplace_back([&, i] {
      std::mt19937 rng(static_cast<uint32_t>(i));
      try {
        Connection c(server.port());
        for (int r = 0; r < kRequests; ++r) {
          const auto& [url, body] = urls[rng() % urls.size()];
          c.send("GET " + url + " HTTP/1.1\r\nHost: x\r\n\r\n");
          auto res = c.read_response();
          (res && res->status == 200 && res->body == body ? ok : bad)++;
        }
      } catch (const std::exception&) {
        bad++;
      }
    });
  for (auto& t : threads) t.join();
  EXPECT_EQ(ok.load(), kThreads * kRequests);
  EXPECT_EQ(bad.load(), 0);
  auto metrics = http_get(server.port(), "/metrics");
  ASSERT_TRUE(metrics);
  EXPECT_NE(metrics->body.find("cfdtiles_cache_hits_total"), std::string::npos);
  EXPECT_EQ(server.stop(SIGTERM), 0);
}

TEST(Lifecycle, SigtermFinishesTheResponseInFlight) {
  TempDir tmp("server-shutdown");
  const FixtureDataset data = write_fixture_dataset(tmp.path() / "ds", 1, 8 << 20);  // 8 MiB geometry.glb
  ServerProcess server({"--data", (tmp.path() / "ds").string(), "--timeout", "5"});
  // A client that asks for 8 MiB and reads nothing yet: with a 64 KiB window and the
  // server's send buffer full, most of the body is still to be written by the server.
  Connection busy(server.port(), 64 << 10);
  ASSERT_TRUE(busy.send("GET /api/datasets/ds/geometry HTTP/1.1\r\nHost: x\r\n\r\n"));
  Connection idle(server.port());  // idle keep-alive: closed at once on shutdown
  ASSERT_TRUE(idle.send("GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n"));
  ASSERT_TRUE(idle.read_response());
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ::kill(server.pid(), SIGTERM);
  EXPECT_TRUE(idle.closed_by_peer(3000));
  auto r = busy.read_response(false, 10000);
  ASSERT_TRUE(r) << "the in-flight response was cut off";
  EXPECT_EQ(r->status, 200);
  EXPECT_EQ(r->body.size(), data.glb.size());
  EXPECT_TRUE(r->body == std::string(data.glb.begin(), data.glb.end()));
  EXPECT_EQ(server.stop(0), 0);                                 // signal 0: just wait for the exit
  EXPECT_THROW(Connection{server.port()}, std::runtime_error);  // no longer accepting
}

TEST(Lifecycle, DamagedDatasetsAreUnavailableFromTheStart) {
  TempDir tmp("server-refuse");
  struct Case {
    const char* file;
    std::function<void(const fs::path&)> damage;
  };
  const std::vector<Case> cases = {
      {"manifest.json", [](const fs::path& d) { fs::remove(d / "manifest.json"); }},
      {"manifest.json", [](const fs::path& d) { std::ofstream(d / "manifest.json") << "[1,2"; }},
      {"tiles.idx", [](const fs::path& d) { fs::remove(d / "tiles.idx"); }},
      {"tiles.pack", [](const fs::path& d) { fs::resize_file(d / "tiles.pack", 300); }},
  };
  int n = 0;
  for (const Case& c : cases) {
    const fs::path dir = tmp.path() / ("ds" + std::to_string(n++));
    write_fixture_dataset(dir);
    c.damage(dir);
    ServerProcess server({"--data", "ds=" + dir.string()});
    EXPECT_NE(server.stderr_text().find(c.file), std::string::npos) << c.file << ": " << server.stderr_text();
    auto r = http_get(server.port(), "/api/datasets/ds");
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 503) << c.file;
    EXPECT_NE(r->body.find(c.file), std::string::npos) << r->body;
    EXPECT_EQ(server.stop(SIGINT), 0);
  }
  const RunResult usage = run_serve({"--port", "0"});
  EXPECT_EQ(usage.status, 2);
  EXPECT_NE(usage.stderr_text.find("--data"), std::string::npos);
}

TEST(Lifecycle, PackTruncatedAfterStartNeverSendsWrongBytesAndTakesTheDatasetOffline) {
  TempDir tmp("server-truncate");
  const FixtureDataset data = write_fixture_dataset(tmp.path() / "ds");
  const fs::path log = tmp.path() / "access.log";
  ServerProcess server({"--data", (tmp.path() / "ds").string(), "--access-log", log.string()});
  auto before = http_get(server.port(), "/api/datasets/ds/tiles/0/p/0");
  ASSERT_TRUE(before);
  EXPECT_EQ(before->status, 200);
  fs::resize_file(tmp.path() / "ds" / "tiles.pack", 64);
  // At once: the tile's bytes are not there (500), or the watcher has already seen it (503).
  auto after = http_get(server.port(), "/api/datasets/ds/tiles/3/U/2");
  ASSERT_TRUE(after);
  EXPECT_TRUE(after->status == 500 || after->status == 503) << after->status;
  EXPECT_NE(after->body.find("tiles.pack"), std::string::npos);
  // Within 2 s the whole dataset is unavailable, cached tiles included.
  int status = 0;
  for (int i = 0; i < 100 && status != 503; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    status = http_get(server.port(), "/api/datasets/ds/tiles/0/p/0")->status;
  }
  EXPECT_EQ(status, 503);
  auto health = http_get(server.port(), "/healthz");
  ASSERT_TRUE(health);
  EXPECT_EQ(health->status, 200);
  EXPECT_NE(health->body.find("unavailable: ds: "), std::string::npos) << health->body;
  EXPECT_EQ(server.stop(SIGINT), 0);
  std::ifstream f(log);
  std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("GET /api/datasets/ds/tiles/0/p/0 503 "), std::string::npos) << text;
  EXPECT_NE(text.find("GET /healthz 200 "), std::string::npos) << text;
}

TEST(Lifecycle, PortInUseIsAnError) {
  TempDir tmp("server-port");
  write_fixture_dataset(tmp.path() / "ds");
  ServerProcess first({"--data", (tmp.path() / "ds").string()});
  const RunResult second = run_serve({"--port", std::to_string(first.port()), "--data", (tmp.path() / "ds").string()});
  EXPECT_NE(second.status, 0);
  EXPECT_NE(second.stderr_text.find("bind"), std::string::npos) << second.stderr_text;
}

}  // namespace

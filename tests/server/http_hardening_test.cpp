// What a hostile client can send: smuggling framings, oversized headers, traversal, slow
// and idle connections, too many connections.
#include <chrono>
#include <thread>

#include "serve_fixture.hpp"

namespace {

using namespace cfdtiles::test;
using Clock = std::chrono::steady_clock;

class Hardening : public ServedDataset {};

// Sends `raw` on a fresh connection; returns the first response (if any) and whether the
// server then closed the connection without answering anything else.
struct Outcome {
  std::optional<HttpResponse> first;
  bool closed_without_more = false;
};
Outcome exchange(uint16_t port, const std::string& raw) {
  Connection c(port);
  c.send(raw);
  Outcome o;
  o.first = c.read_response();
  auto second = c.read_response(false, 1500);
  o.closed_without_more = !second && c.closed_by_peer(3000);
  return o;
}

TEST_F(Hardening, SmugglingFramingsAreRefusedAndClosed) {
  const std::string smuggled = "GET /api/datasets HTTP/1.1\r\nHost: x\r\n\r\n";
  const std::vector<std::string> attacks = {
      // CL.TE and TE.CL in both orders
      "GET /healthz HTTP/1.1\r\nHost: x\r\nContent-Length: 6\r\nTransfer-Encoding: chunked\r\n\r\n0\r\n\r\n" + smuggled,
      "GET /healthz HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked\r\nContent-Length: 6\r\n\r\n0\r\n\r\n" + smuggled,
      // chunked alone, obfuscated TE, duplicate and conflicting Content-Length
      "GET /healthz HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked\r\n\r\n0\r\n\r\n" + smuggled,
      "GET /healthz HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: xchunked\r\n\r\n" + smuggled,
      "GET /healthz HTTP/1.1\r\nHost: x\r\nContent-Length: 0\r\nContent-Length: 0\r\n\r\n" + smuggled,
      "GET /healthz HTTP/1.1\r\nHost: x\r\nContent-Length: 0\r\nContent-Length: 44\r\n\r\n" + smuggled,
      "GET /healthz HTTP/1.1\r\nHost: x\r\nContent-Length: 0, 44\r\n\r\n" + smuggled,
      // a body on GET
      "GET /healthz HTTP/1.1\r\nHost: x\r\nContent-Length: " + std::to_string(smuggled.size()) + "\r\n\r\n" + smuggled,
      "POST /healthz HTTP/1.1\r\nHost: x\r\nContent-Length: " + std::to_string(smuggled.size()) + "\r\n\r\n" + smuggled,
  };
  for (const std::string& a : attacks) {
    const Outcome o = exchange(port(), a);
    ASSERT_TRUE(o.first) << a;
    EXPECT_TRUE(o.first->status == 400 || o.first->status == 405 || o.first->status == 413)
        << o.first->status << " for\n"
        << a;
    EXPECT_TRUE(o.closed_without_more) << "the smuggled request was answered or the connection stayed open:\n" << a;
  }
}

TEST_F(Hardening, MalformedRequestsGet400) {
  for (const std::string& a : {std::string("GARBAGE\r\n\r\n"), std::string("GET / HTTP/9.9\r\nHost: x\r\n\r\n"),
                               std::string("GET /healthz HTTP/1.1\r\n\r\n"),  // no Host
                               std::string("GET /healthz HTTP/1.1\r\nHost: x\r\nBad Header: y\r\n\r\n"),
                               std::string("GET /heal thz HTTP/1.1\r\nHost: x\r\n\r\n")}) {
    const Outcome o = exchange(port(), a);
    ASSERT_TRUE(o.first) << a;
    EXPECT_GE(o.first->status, 400) << a;
    EXPECT_LT(o.first->status, 506) << a;
    EXPECT_TRUE(o.closed_without_more) << a;
  }
}

TEST_F(Hardening, OversizedHeadersAndTargets) {
  const Outcome big_header =
      exchange(port(), "GET /healthz HTTP/1.1\r\nHost: x\r\nX-Big: " + std::string(10000, 'a') + "\r\n\r\n");
  ASSERT_TRUE(big_header.first);
  EXPECT_EQ(big_header.first->status, 431);
  EXPECT_TRUE(big_header.closed_without_more);
  std::string many = "GET /healthz HTTP/1.1\r\nHost: x\r\n";
  for (int i = 0; i < 1000; ++i) many += "X-H" + std::to_string(i) + ": v\r\n";
  const Outcome many_headers = exchange(port(), many + "\r\n");
  ASSERT_TRUE(many_headers.first);
  EXPECT_EQ(many_headers.first->status, 431);
  std::string line = "GET /";
  line.append(20000, 'a').append(" HTTP/1.1\r\nHost: x\r\n\r\n");
  const Outcome long_line = exchange(port(), line);
  ASSERT_TRUE(long_line.first);
  EXPECT_EQ(long_line.first->status, 414);
  std::string target(5001, 'b');
  target[0] = '/';
  auto long_target = http_get(port(), target);
  ASSERT_TRUE(long_target);
  EXPECT_EQ(long_target->status, 414);
}

TEST_F(Hardening, TraversalStaysInTheWebRoot) {
  for (const char* t : {"/../secret.txt", "/%2e%2e/secret.txt", "/%2E%2E%2Fsecret.txt", "/..%2fsecret.txt",
                        "//secret.txt", "/.%2e/secret.txt", "/..\\secret.txt", "/%5c..%5csecret.txt", "/escape.txt",
                        "/index.html%00", "/./index.html"}) {
    auto r = http_get(port(), t);
    ASSERT_TRUE(r) << t;
    EXPECT_TRUE(r->status == 400 || r->status == 404) << r->status << " for " << t;
    EXPECT_EQ(r->body.find("TOP-SECRET"), std::string::npos) << t;
  }
  // Absolute-form and authority tricks get no file either.
  auto abs = http_get(port(), "http://127.0.0.1/../secret.txt");
  ASSERT_TRUE(abs);
  EXPECT_EQ(abs->status, 400);
}

TEST_F(Hardening, SlowAndIdleClientsAreDropped) {
  // --timeout 2: a client trickling a header byte every 200 ms is cut off after ~2 s.
  Connection slow(port());
  const auto start = Clock::now();
  const std::string req =
      "GET /healthz HTTP/1.1\r\nHost: x\r\nX-Slow: aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa\r\n\r\n";
  bool cut = false;
  for (char ch : req) {
    if (!slow.send(std::string(1, ch)) || slow.closed_by_peer(200)) {
      cut = true;
      break;
    }
  }
  const double secs = std::chrono::duration<double>(Clock::now() - start).count();
  EXPECT_TRUE(cut) << "a slowloris header was still accepted after " << secs << " s";
  EXPECT_LT(secs, 5.0);
  EXPECT_GT(secs, 1.5);
  // An idle keep-alive connection is closed after the timeout too.
  Connection idle(port());
  ASSERT_TRUE(idle.send("GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n"));
  ASSERT_TRUE(idle.read_response());
  const auto t0 = Clock::now();
  EXPECT_TRUE(idle.closed_by_peer(6000));
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - t0).count(), 4.0);
}

TEST(HardeningCap, ConnectionsOverTheCapGet503) {
  TempDir tmp("server-cap");
  write_fixture_dataset(tmp.path() / "ds");
  ServerProcess server({"--data", (tmp.path() / "ds").string(), "--max-connections", "4", "--timeout", "5"});
  std::vector<std::unique_ptr<Connection>> held;
  for (int i = 0; i < 4; ++i) {
    held.push_back(std::make_unique<Connection>(server.port()));
    ASSERT_TRUE(held.back()->send("GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n"));
    auto r = held.back()->read_response();
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 200);
  }
  Connection extra(server.port());
  auto r = extra.read_response();
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 503);
  EXPECT_TRUE(extra.closed_by_peer(3000));
  held.pop_back();  // one slot frees up
  std::optional<HttpResponse> ok;
  for (int attempt = 0; attempt < 50 && !(ok && ok->status == 200); ++attempt) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    ok = http_get(server.port(), "/healthz");
  }
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->status, 200);
  EXPECT_EQ(server.stop(SIGTERM), 0);
}

}  // namespace

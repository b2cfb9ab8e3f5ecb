// Raw bytes as they would arrive on a connection -> Beast's request parser (header limit as
// cfdtiles-serve sets it) -> the pure handler on a real dataset -> the response bytes, read as
// the session sends them.
// No sockets: this is exactly what the session does with a request, minus the I/O. Up to 8
// pipelined requests per input, each answered before the next is parsed.
#include <boost/beast/core/buffers_to_string.hpp>
#include <boost/beast/http/empty_body.hpp>
#include <boost/beast/http/parser.hpp>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

#include "cfdtiles/server/handler.hpp"
#include "dataset_fixture.hpp"
#include "fuzz_util.hpp"

namespace {

using namespace cfdtiles;
using namespace cfdtiles::server;
namespace http = boost::beast::http;

struct World {
  std::optional<Catalog> catalog;
  TileCache cache{1 << 20};  // small: evictions happen while fuzzing
  Metrics metrics;
  std::optional<StaticFiles> web;
};

World& world() {
  static World* w = [] {
    auto* w = new World;
    const auto dir = fuzz::scratch_dir() / "ds";
    test::write_fixture_dataset(dir, 7);
    std::string error;
    w->catalog = Catalog::load({DatasetSpec{"ds", dir}}, error);
    if (!w->catalog) {
      std::fprintf(stderr, "fuzz_http: fixture refused: %s\n", error.c_str());
      std::abort();
    }
    const auto web = fuzz::scratch_dir() / "web";
    std::filesystem::create_directories(web / "sub");
    fuzz::write_bytes(web / "index.html", std::span<const uint8_t>(reinterpret_cast<const uint8_t*>("<p>hi</p>"), 9));
    fuzz::write_bytes(web / "sub" / "a.js", std::span<const uint8_t>(reinterpret_cast<const uint8_t*>("1;"), 2));
    w->web = StaticFiles::open(web, error);
    if (!w->web) std::abort();
    return w;
  }();
  return *w;
}

// What the session sends: header lines, then the body from memory or pread in 64 KiB chunks
// from the file slice (which must lie inside the file).
void serialise(const Response& res) {
  std::string out;
  for (const auto& f : res) out.append(f.name_string()).append(": ").append(f.value()).append("\r\n");
  const auto& b = res.body();
  if (!b.file) {
    if (b.size) out.append(reinterpret_cast<const char*>(b.data), b.size);
    return;
  }
  std::vector<char> chunk(64 * 1024);
  for (uint64_t done = 0; done < b.size;) {
    const uint64_t want = std::min<uint64_t>(chunk.size(), b.size - done);
    const ssize_t got = ::pread(b.file->fd(), chunk.data(), want, static_cast<off_t>(b.offset + done));
    if (got <= 0) std::abort();  // a slice past the end of its file
    done += static_cast<uint64_t>(got);
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  (void)world();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  World& w = world();
  const Context ctx{*w.catalog, w.cache, w.metrics, &*w.web};
  boost::asio::const_buffer buf(data, size);
  for (int i = 0; i < 8 && buf.size() > 0; ++i) {
    http::request_parser<http::empty_body> parser;
    parser.header_limit(8192);
    parser.eager(false);
    boost::beast::error_code ec;
    while (!ec && buf.size() > 0 && !parser.is_header_done()) {
      const size_t used = parser.put(buf, ec);
      buf += used;
      if (used == 0 && !ec) break;  // needs more bytes than the input has
    }
    if (ec || !parser.is_header_done()) return 0;  // the session answers 400/431 without the handler
    Reply reply = handle(parser.get(), ctx);
    const int status = reply.res.result_int();
    if (status < 200 || status > 599) std::abort();
    serialise(reply.res);
    if (reply.close || !parser.is_done()) return 0;
  }
  return 0;
}

#pragma once
// A tiny blocking HTTP/1.1 client over raw loopback sockets, so tests can send exactly the
// bytes they want (malformed, smuggling, slow) and see exactly what comes back.
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>

namespace cfdtiles::test {

struct HttpResponse {
  int status = 0;
  std::map<std::string, std::string> headers;  // names lower-cased; last value wins
  std::string body;
  std::string header(const std::string& name) const {
    auto it = headers.find(name);
    return it == headers.end() ? std::string() : it->second;
  }
};

class Connection {
 public:
  // Connects to 127.0.0.1:port (throws on failure); rcvbuf > 0 sets SO_RCVBUF before
  // connecting, which bounds the TCP window.
  explicit Connection(uint16_t port, int rcvbuf = 0);
  ~Connection();
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;
  bool send(std::string_view bytes);  // false if the peer is gone
  // Reads one response (body by Content-Length, none for HEAD/1xx/204/304, else until
  // close). nullopt on timeout or if the connection closed before a full response.
  std::optional<HttpResponse> read_response(bool head = false, int timeout_ms = 5000);
  // True if the server closed the connection (read gives EOF or reset) within timeout_ms.
  bool closed_by_peer(int timeout_ms);
  int fd() const { return fd_; }

 private:
  bool fill(int timeout_ms);  // reads more into buf_; false on EOF/error/timeout
  int fd_ = -1;
  std::string buf_;
  bool eof_ = false;
};

// One request on a fresh connection: "METHOD target HTTP/1.1", Host, extra header lines
// (each "Name: value\r\n"), Connection: close.
std::optional<HttpResponse> http_request(uint16_t port, std::string_view method, std::string_view target,
                                         std::string_view extra_headers = {});
inline std::optional<HttpResponse> http_get(uint16_t port, std::string_view target, std::string_view extra = {}) {
  return http_request(port, "GET", target, extra);
}

}  // namespace cfdtiles::test

#pragma once
// One HTTP/1.1 connection: read a request header (with a deadline), hand it to the pure
// handler, write the response (a deadline per write, so progress is required, not speed),
// repeat. Requests are answered strictly one at a time: pipelined requests wait in the
// bounded read buffer, so at most one response per connection is ever queued.
#include <array>
#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/core/tcp_stream.hpp>
#include <boost/beast/http/empty_body.hpp>
#include <boost/beast/http/parser.hpp>
#include <memory>
#include <optional>

#include "net_common.hpp"

namespace cfdtiles::server {

class Session : public std::enable_shared_from_this<Session> {
 public:
  // `counted`: false for a connection over the cap, which only gets a 503.
  Session(tcp::socket&& socket, Shared& shared, bool counted);
  ~Session();
  void start();   // serve requests
  void reject();  // answer 503 and close
  void stop();    // from any thread: close when idle, or after the response in flight

 private:
  void do_read();
  void on_read(beast::error_code ec, size_t bytes);
  void send(Reply reply);
  // Runs reply.deferred on the iso workers (keeping the catalog snapshot it was made from),
  // then send()s its answer.
  void defer(Reply reply, std::shared_ptr<const Catalog> snapshot);
  void write_some();
  void on_write(beast::error_code ec, size_t bytes);
  bool next_file_chunk();  // refills segment_ from the file body; false on a short read
  void finish_response();
  void linger_close();  // half-close, drain what the client still sends, then close
  void on_drain(beast::error_code ec, size_t bytes);
  bool request_line_too_long() const;

  beast::tcp_stream stream_;
  beast::flat_buffer buffer_;
  Shared& shared_;
  bool counted_;
  bool reading_ = false;
  bool close_after_ = false;
  std::optional<boost::beast::http::request_parser<boost::beast::http::empty_body>> parser_;
  std::optional<Response> res_;
  // The response goes out as its header text, then the body in memory segments: the whole
  // body when it is in memory, else successive 64 KiB chunks pread from its file. (Writing
  // it ourselves as two buffers costs far less than Beast's generic serializer.)
  std::string head_;
  size_t head_sent_ = 0;
  const uint8_t* segment_ = nullptr;
  size_t segment_size_ = 0, segment_sent_ = 0;
  uint64_t file_done_ = 0;
  std::unique_ptr<uint8_t[]> chunk_;
  Route route_ = Route::error;
  std::shared_ptr<DatasetCounters> counters_;  // of the response in flight
  uint64_t body_bytes_ = 0;
  std::chrono::steady_clock::time_point started_;
  std::string method_, target_;  // for the access log
  std::array<char, 4096> drain_{};
  size_t drained_ = 0;
};

}  // namespace cfdtiles::server

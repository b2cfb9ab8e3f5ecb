#include "session.hpp"

#include <boost/asio/dispatch.hpp>
#include <boost/asio/post.hpp>
#include <boost/beast/core/bind_handler.hpp>
#include <boost/beast/http/error.hpp>
#include <boost/beast/http/read.hpp>
#include <cstring>

namespace cfdtiles::server {

namespace http = beast::http;

namespace {
// Pipelined requests beyond this many bytes wait in the socket (TCP back-pressure).
constexpr size_t kReadBufferLimit = 64 * 1024;
constexpr size_t kMaxDrain = 1 << 20;
constexpr auto kDrainTimeout = std::chrono::seconds(2);
}  // namespace

Session::Session(tcp::socket&& socket, Shared& shared, bool counted)
    : stream_(std::move(socket)),
      buffer_(std::max(kReadBufferLimit, shared.config.max_header_bytes + 4096)),
      shared_(shared),
      counted_(counted) {
  if (counted_) shared_.metrics.connection_opened();
}

Session::~Session() {
  if (counted_) {
    shared_.registry.remove(this);
    shared_.metrics.connection_closed();
  }
}

void Session::start() {
  shared_.registry.add(this, weak_from_this());
  beast::error_code ec;
  stream_.socket().set_option(tcp::no_delay(true), ec);  // a response is one write: no Nagle wait
  net::dispatch(stream_.get_executor(), beast::bind_front_handler(&Session::do_read, shared_from_this()));
}

void Session::reject() {
  auto self = shared_from_this();
  net::dispatch(stream_.get_executor(), [self] {
    self->send(error_reply(http::status::service_unavailable, "too many connections; retry later", 11, true));
  });
}

void Session::stop() {
  net::post(stream_.get_executor(), [self = shared_from_this()] {
    if (self->reading_) {
      // Idle or mid-header: nothing is owed to this client yet.
      beast::error_code ec;
      self->stream_.socket().shutdown(tcp::socket::shutdown_both, ec);
      self->stream_.close();
    }
  });
}

void Session::do_read() {
  if (shared_.stopping.load()) return linger_close();
  parser_.emplace();
  parser_->header_limit(static_cast<uint32_t>(shared_.config.max_header_bytes));
  reading_ = true;
  // One deadline for the whole header, so a client that trickles bytes (slowloris) or
  // keeps an idle connection is dropped after --timeout however it paces itself.
  stream_.expires_after(shared_.timeout());
  http::async_read_header(stream_, buffer_, *parser_, beast::bind_front_handler(&Session::on_read, shared_from_this()));
}

bool Session::request_line_too_long() const {
  const auto data = buffer_.data();
  const std::string_view seen(static_cast<const char*>(data.data()), data.size());
  return seen.find("\r\n") == std::string_view::npos && seen.find('\n') == std::string_view::npos;
}

void Session::on_read(beast::error_code ec, size_t) {
  reading_ = false;
  started_ = std::chrono::steady_clock::now();
  if (ec) {
    if (ec == http::error::header_limit || ec == http::error::buffer_overflow) {
      if (request_line_too_long())
        return send(error_reply(http::status::uri_too_long, "request line too long", 11, true));
      return send(error_reply(
          http::status::request_header_fields_too_large,
          "request header larger than " + std::to_string(shared_.config.max_header_bytes) + " bytes", 11, true));
    }
    if (ec == http::error::body_limit)
      return send(error_reply(http::status::payload_too_large, "request bodies are not accepted", 11, true));
    if (ec.category() == http::make_error_code(http::error::end_of_stream).category() &&
        ec != http::error::end_of_stream && ec != http::error::partial_message)
      return send(error_reply(http::status::bad_request, "malformed request: " + ec.message(), 11, true));
    fail(ec, "read");
    stream_.close();
    return;
  }
  const Request& req = parser_->get();
  method_ = std::string(req.method_string());
  target_ = std::string(req.target());
  // The snapshot lives as long as this call; what the response still needs (file handles,
  // bytes) it holds itself, so a dataset replaced meanwhile finishes from its old files.
  const std::shared_ptr<const Catalog> catalog = shared_.catalogs.current();
  Reply reply = handle(req, Context{*catalog, shared_.cache, shared_.metrics, shared_.web, shared_.iso});
  if (!parser_->is_done()) reply.close = true;  // a body follows that we will not read
  if (reply.deferred) return defer(std::move(reply), catalog);
  send(std::move(reply));
}

void Session::defer(Reply reply, std::shared_ptr<const Catalog> snapshot) {
  const bool close = reply.close;
  const unsigned version = reply.res.version();
  // The job reads the dataset of the snapshot the request was checked against: it keeps it.
  auto job = [self = shared_from_this(), make = std::move(reply.deferred), close, snapshot = std::move(snapshot),
              counters = reply.counters] {
    Reply done = make();
    done.close = done.close || close;
    done.counters = counters;
    net::post(self->stream_.get_executor(),
              [self, done = std::move(done)]() mutable { self->send(std::move(done)); });
  };
  if (!shared_.iso || !shared_.iso->submit(std::move(job))) {
    Reply busy = error_reply(http::status::service_unavailable, "iso-surface workers busy; retry later", version, close);
    busy.res.set(http::field::retry_after, "1");
    send(std::move(busy));
  }
}

namespace {
// "HTTP/1.1 200 OK\r\n" + "Name: value\r\n"... + "\r\n"
void serialize_head(const Response& res, std::string& out) {
  out.clear();
  out.append(res.version() == 10 ? "HTTP/1.0 " : "HTTP/1.1 ");
  out.append(std::to_string(res.result_int())).push_back(' ');
  out.append(http::obsolete_reason(res.result())).append("\r\n");
  for (const auto& f : res) out.append(f.name_string()).append(": ").append(f.value()).append("\r\n");
  out.append("\r\n");
}
constexpr size_t kFileChunk = 64 * 1024;
}  // namespace

void Session::send(Reply reply) {
  route_ = reply.route;
  counters_ = std::move(reply.counters);
  close_after_ = reply.close || shared_.stopping.load();
  if (close_after_) reply.res.keep_alive(false);
  res_.emplace(std::move(reply.res));
  const ServeBody::value_type& body = res_->body();
  body_bytes_ = body.size;
  serialize_head(*res_, head_);
  head_sent_ = segment_sent_ = 0;
  file_done_ = 0;
  segment_ = body.file ? nullptr : body.data;
  segment_size_ = body.file ? 0 : static_cast<size_t>(body.size);
  if (body.file && !next_file_chunk()) {
    fail(beast::error_code(EIO, beast::system_category()), "read body");
    stream_.close();
    return;
  }
  write_some();
}

bool Session::next_file_chunk() {
  const ServeBody::value_type& body = res_->body();
  segment_sent_ = segment_size_ = 0;
  if (file_done_ >= body.size) return true;
  if (!chunk_) chunk_ = std::make_unique<uint8_t[]>(kFileChunk);
  const uint64_t want = std::min<uint64_t>(kFileChunk, body.size - file_done_);
  const ssize_t got = ::pread(body.file->fd(), chunk_.get(), want, static_cast<off_t>(body.offset + file_done_));
  // The file shrank or failed after the headers were promised: nothing honest is left to
  // send, so the connection is dropped (the client sees a short body).
  if (got <= 0) return false;
  file_done_ += static_cast<uint64_t>(got);
  segment_ = chunk_.get();
  segment_size_ = static_cast<size_t>(got);
  return true;
}

void Session::write_some() {
  if (head_sent_ == head_.size() && segment_sent_ == segment_size_) {
    const ServeBody::value_type& body = res_->body();
    if (!body.file || file_done_ >= body.size) return finish_response();
    if (!next_file_chunk()) {
      fail(beast::error_code(EIO, beast::system_category()), "read body");
      stream_.close();
      return;
    }
  }
  const std::array<net::const_buffer, 2> buffers = {
      net::const_buffer(head_.data() + head_sent_, head_.size() - head_sent_),
      net::const_buffer(segment_ + segment_sent_, segment_size_ - segment_sent_)};
  // A deadline per write: a client must keep reading, but a big pack range may take long.
  stream_.expires_after(shared_.timeout());
  stream_.async_write_some(buffers, beast::bind_front_handler(&Session::on_write, shared_from_this()));
}

void Session::on_write(beast::error_code ec, size_t bytes) {
  if (ec) {
    fail(ec, "write");
    stream_.close();
    return;
  }
  const size_t from_head = std::min(bytes, head_.size() - head_sent_);
  head_sent_ += from_head;
  segment_sent_ += bytes - from_head;
  write_some();
}

void Session::finish_response() {
  const int status = static_cast<int>(res_->result_int());
  const auto micros =
      std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - started_).count();
  shared_.metrics.record(route_, status, body_bytes_, static_cast<double>(micros) * 1e-6);
  if (counters_) {
    counters_->requests.fetch_add(1, std::memory_order_relaxed);
    counters_->bytes.fetch_add(body_bytes_, std::memory_order_relaxed);
    if (status >= 500) counters_->server_errors.fetch_add(1, std::memory_order_relaxed);
    counters_.reset();
  }
  if (shared_.log)
    shared_.log->write(method_.empty() ? "-" : method_, target_.empty() ? "-" : target_, status, body_bytes_, micros);
  res_.reset();
  method_.clear();
  target_.clear();
  if (close_after_ || shared_.stopping.load()) return linger_close();
  do_read();
}

void Session::linger_close() {
  // Closing with unread input makes the kernel send RST, which can destroy the response
  // still in the client's receive path; so shut down our side and drain theirs briefly.
  beast::error_code ec;
  stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
  if (ec) {
    stream_.close();
    return;
  }
  stream_.expires_after(kDrainTimeout);
  stream_.async_read_some(net::buffer(drain_), beast::bind_front_handler(&Session::on_drain, shared_from_this()));
}

void Session::on_drain(beast::error_code ec, size_t bytes) {
  drained_ += bytes;
  if (ec || drained_ > kMaxDrain) {
    stream_.close();
    return;
  }
  stream_.async_read_some(net::buffer(drain_), beast::bind_front_handler(&Session::on_drain, shared_from_this()));
}

// SessionRegistry ------------------------------------------------------------------------

void SessionRegistry::add(Session* s, std::weak_ptr<Session> w) {
  std::lock_guard lock(mu_);
  sessions_.emplace(s, std::move(w));
}

void SessionRegistry::remove(Session* s) {
  std::lock_guard lock(mu_);
  sessions_.erase(s);
}

void SessionRegistry::stop_all() {
  std::vector<std::shared_ptr<Session>> live;
  {
    std::lock_guard lock(mu_);
    for (auto& [ptr, weak] : sessions_)
      if (auto s = weak.lock()) live.push_back(std::move(s));
  }
  for (auto& s : live) s->stop();
}

}  // namespace cfdtiles::server

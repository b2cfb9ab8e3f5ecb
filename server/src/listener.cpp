#include "listener.hpp"

#include <boost/asio/dispatch.hpp>
#include <boost/asio/post.hpp>
#include <boost/beast/core/bind_handler.hpp>
#include <iostream>

#include "session.hpp"

namespace cfdtiles::server {

void fail(const beast::error_code& ec, const char* what) {
  if (ec == net::error::operation_aborted || ec == beast::error::timeout || ec == net::error::eof ||
      ec == net::error::connection_reset || ec == net::error::broken_pipe || ec == net::error::not_connected ||
      ec == beast::http::error::end_of_stream || ec == beast::http::error::partial_message)
    return;
  std::cerr << "cfdtiles-serve: " << what << ": " << ec.message() << "\n";
}

Listener::Listener(std::vector<net::io_context*> workers, Shared& shared)
    : workers_(std::move(workers)),
      shared_(shared),
      strand_(net::make_strand(*workers_.front())),
      acceptor_(strand_),
      backoff_(strand_) {}

bool Listener::open(const tcp::endpoint& ep, std::string& error) {
  beast::error_code ec;
  auto step = [&](const char* what) {
    if (!ec) return true;
    error = std::string(what) + " " + ep.address().to_string() + ":" + std::to_string(ep.port()) + ": " + ec.message();
    return false;
  };
  acceptor_.open(ep.protocol(), ec);
  if (!step("open")) return false;
  acceptor_.set_option(net::socket_base::reuse_address(true), ec);
  if (!step("setsockopt")) return false;
  acceptor_.bind(ep, ec);
  if (!step("bind")) return false;
  acceptor_.listen(net::socket_base::max_listen_connections, ec);
  return step("listen");
}

void Listener::run() { net::dispatch(strand_, beast::bind_front_handler(&Listener::do_accept, shared_from_this())); }

void Listener::stop() {
  net::post(strand_, [self = shared_from_this()] {
    beast::error_code ec;
    self->acceptor_.close(ec);
    self->backoff_.cancel();
  });
}

void Listener::do_accept() {
  if (!acceptor_.is_open()) return;
  net::io_context& worker = *workers_[next_worker_++ % workers_.size()];
  acceptor_.async_accept(worker, beast::bind_front_handler(&Listener::on_accept, shared_from_this()));
}

void Listener::on_accept(beast::error_code ec, tcp::socket socket) {
  if (ec == net::error::operation_aborted || !acceptor_.is_open()) return;
  if (ec) {
    fail(ec, "accept");
    // Out of file descriptors: retrying at once would spin; wait for connections to close.
    backoff_.expires_after(std::chrono::milliseconds(50));
    backoff_.async_wait([self = shared_from_this()](beast::error_code) { self->do_accept(); });
    return;
  }
  if (shared_.stopping.load()) return;
  if (static_cast<size_t>(shared_.metrics.open_connections()) >= shared_.config.max_connections) {
    shared_.metrics.connection_rejected();
    std::make_shared<Session>(std::move(socket), shared_, false)->reject();
  } else {
    std::make_shared<Session>(std::move(socket), shared_, true)->start();
  }
  do_accept();
}

}  // namespace cfdtiles::server

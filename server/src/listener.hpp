#pragma once
// Accepts connections; past --max-connections a new connection only gets a 503.
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/strand.hpp>
#include <memory>

#include "net_common.hpp"

namespace cfdtiles::server {

class Listener : public std::enable_shared_from_this<Listener> {
 public:
  Listener(net::io_context& ioc, Shared& shared);
  // Binds and listens; false + error ("bind 127.0.0.1:8080: Address already in use").
  bool open(const tcp::endpoint& ep, std::string& error);
  tcp::endpoint local_endpoint() const { return acceptor_.local_endpoint(); }
  void run();
  void stop();  // from any thread

 private:
  void do_accept();
  void on_accept(beast::error_code ec, tcp::socket socket);

  net::io_context& ioc_;
  Shared& shared_;
  net::strand<net::io_context::executor_type> strand_;
  tcp::acceptor acceptor_;
  net::steady_timer backoff_;
};

}  // namespace cfdtiles::server

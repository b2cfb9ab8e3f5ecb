#pragma once
// Accepts connections; past --max-connections a new connection only gets a 503. Accepted
// connections are dealt round-robin to one single-threaded io_context per thread (the
// nginx worker model): a connection's handlers never need a strand or a lock.
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/strand.hpp>
#include <memory>
#include <vector>

#include "net_common.hpp"

namespace cfdtiles::server {

class Listener : public std::enable_shared_from_this<Listener> {
 public:
  // Listens on workers[0]; hands connections to all of them in turn.
  Listener(std::vector<net::io_context*> workers, Shared& shared);
  // Binds and listens; false + error ("bind 127.0.0.1:8080: Address already in use").
  bool open(const tcp::endpoint& ep, std::string& error);
  tcp::endpoint local_endpoint() const { return acceptor_.local_endpoint(); }
  void run();
  void stop();  // from any thread

 private:
  void do_accept();
  void on_accept(beast::error_code ec, tcp::socket socket);

  std::vector<net::io_context*> workers_;
  size_t next_worker_ = 0;
  Shared& shared_;
  net::strand<net::io_context::executor_type> strand_;
  tcp::acceptor acceptor_;
  net::steady_timer backoff_;
};

}  // namespace cfdtiles::server

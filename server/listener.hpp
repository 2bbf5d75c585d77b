#pragma once
// Accepts TCP connections, each on its own strand, and hands each to what the listener is
// for: HTTP (plain or TLS), or HyperIMU's stream.

#include <functional>
#include <memory>

#include "server/net.hpp"

namespace pdr::server {

class SharedState;

class Listener : public std::enable_shared_from_this<Listener> {
 public:
  /// Opens, binds and listens; throws boost::system::system_error naming the step that failed.
  using OnConnection = std::function<void(tcp::socket)>;
  Listener(SharedState& state, tcp::endpoint endpoint, OnConnection on_connection);
  void run();
  void stop();
  tcp::endpoint local_endpoint() const { return acceptor_.local_endpoint(); }

 private:
  void do_accept();
  void on_accept(beast::error_code ec, tcp::socket socket);

  SharedState& state_;
  tcp::acceptor acceptor_;
  OnConnection on_connection_;
};

}  // namespace pdr::server

#include "server/listener.hpp"

#include <spdlog/spdlog.h>

#include "server/shared_state.hpp"

namespace pdr::server {

void fail(beast::error_code ec, std::string_view what) {
  if (ec == net::error::operation_aborted || ec == websocket::error::closed || ec == http::error::end_of_stream ||
      ec == beast::error::timeout || ec == net::error::eof || ec == net::ssl::error::stream_truncated) {
    spdlog::debug("{}: {}", what, ec.message());
    return;
  }
  spdlog::warn("{}: {}", what, ec.message());
}

Listener::Listener(SharedState& state, tcp::endpoint endpoint, OnConnection on_connection)
    : state_(state), acceptor_(net::make_strand(state.io().control())), on_connection_(std::move(on_connection)) {
  auto check = [](beast::error_code ec, const char* what) {
    if (ec) throw boost::system::system_error(ec, what);
  };
  beast::error_code ec;
  acceptor_.open(endpoint.protocol(), ec);
  check(ec, "open");
  acceptor_.set_option(net::socket_base::reuse_address(true), ec);
  check(ec, "set_option");
  acceptor_.bind(endpoint, ec);
  check(ec, "bind");
  acceptor_.listen(net::socket_base::max_listen_connections, ec);
  check(ec, "listen");
}

void Listener::run() { do_accept(); }

void Listener::stop() {
  net::post(acceptor_.get_executor(), [self = shared_from_this()] {
    beast::error_code ec;
    self->acceptor_.close(ec);
  });
}

void Listener::do_accept() {
  // Each connection gets its own strand (its handlers never run concurrently), on the next
  // thread's io_context.
  acceptor_.async_accept(net::make_strand(state_.io().next()),
                         beast::bind_front_handler(&Listener::on_accept, shared_from_this()));
}

void Listener::on_accept(beast::error_code ec, tcp::socket socket) {
  if (ec == net::error::operation_aborted) return;  // closed: shutting down
  if (!ec) send_small_messages_at_once(socket, ec);
  if (ec) {
    fail(ec, "accept");
  } else {
    on_connection_(std::move(socket));
  }
  do_accept();
}

}  // namespace pdr::server

#pragma once
// Beast/Asio aliases and fail(), for the connection files only (listener, http_session, the
// WebSocket connections, udp_listener, daemon): keep these heavy headers out of everything else.

#include <utility>  // before Asio: Boost 1.74's awaitable.hpp uses std::exchange without it

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/ssl.hpp>
#include <boost/beast/websocket.hpp>
#include <boost/beast/websocket/ssl.hpp>
#include <string_view>
#include <variant>

namespace pdr::server {

namespace net = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = net::ip::tcp;

using TlsStream = beast::ssl_stream<beast::tcp_stream>;
/// An accepted HTTP connection: plain, or TLS once a client spoke it to a daemon with a
/// certificate (TlsDetector).
using HttpStream = std::variant<beast::tcp_stream, TlsStream>;
/// Its TCP layer, where timeouts are set.
inline beast::tcp_stream& tcp_layer(HttpStream& stream) {
  return std::visit([](auto& s) -> beast::tcp_stream& { return beast::get_lowest_layer(s); }, stream);
}

/// Logs a failed operation ("what: message"); the ends of a normal close (a TLS client's
/// without close_notify too, as browsers do) and cancellations at shutdown are not failures
/// and are not logged.
void fail(beast::error_code ec, std::string_view what);

/// For every TCP connection, accepted or made: batches, acks and positions are small messages
/// that must leave at once, and Nagle's algorithm would hold one back until the peer's
/// (delayed, up to 40 ms) ACK of the previous one.
inline void send_small_messages_at_once(tcp::socket& socket, beast::error_code& ec) {
  socket.set_option(tcp::no_delay(true), ec);
}

}  // namespace pdr::server

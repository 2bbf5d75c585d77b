#pragma once
// Beast/Asio aliases and fail(), for the connection files only (listener, http_session,
// websocket_session, udp_listener, daemon): keep these heavy headers out of everything else.

#include <utility>  // before Asio: Boost 1.74's awaitable.hpp uses std::exchange without it

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <string_view>

namespace pdr::server {

namespace net = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = net::ip::tcp;
using udp = net::ip::udp;

/// Logs a failed operation ("what: message"); the ends of a normal close and cancellations
/// at shutdown are not failures and are not logged.
void fail(beast::error_code ec, std::string_view what);

}  // namespace pdr::server

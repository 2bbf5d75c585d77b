#include "server/websocket_connection.hpp"

#include <spdlog/spdlog.h>

#include "server/clock.hpp"

namespace pdr::server {

namespace {

// The WebSocket stream over the upgraded connection's stream, plain or TLS.
WebSocketStream over(HttpStream&& stream) {
  return std::visit(
      [](auto&& s) {
        using Next = std::decay_t<decltype(s)>;
        return WebSocketStream(std::in_place_type<websocket::stream<Next>>, std::move(s));
      },
      std::move(stream));
}

}  // namespace

WebSocketConnection::WebSocketConnection(SharedState& state, HttpStream&& stream, std::size_t max_message_bytes,
                                         const char* read_what)
    : state_(state),
      ws_(over(std::move(stream))),
      home_(state.io().of(executor())),
      max_message_bytes_(max_message_bytes),
      read_what_(read_what) {
  state_.metrics().connections.fetch_add(1, std::memory_order_relaxed);
}

WebSocketConnection::~WebSocketConnection() { state_.metrics().connections.fetch_sub(1, std::memory_order_relaxed); }

net::any_io_executor WebSocketConnection::executor() {
  return std::visit([](auto& ws) { return net::any_io_executor(ws.get_executor()); }, ws_);
}

void WebSocketConnection::run(http::request<http::string_body> req) {
  websocket::stream_base::timeout timeout = websocket::stream_base::timeout::suggested(beast::role_type::server);
  timeout.handshake_timeout = seconds(state_.config().read_timeout_s);
  timeout.idle_timeout = seconds(state_.config().read_timeout_s);  // pings at half of it keep a quiet peer alive
  std::visit(
      [&](auto& ws) {
        ws.set_option(timeout);
        ws.read_message_max(max_message_bytes_);
        ws.set_option(websocket::stream_base::decorator(
            [](websocket::response_type& res) { res.set(http::field::server, "pdrd"); }));
        ws.async_accept(req, beast::bind_front_handler(&WebSocketConnection::on_accept, shared_from_this()));
      },
      ws_);
}

void WebSocketConnection::on_accept(beast::error_code ec) {
  if (ec) return fail(ec, "websocket accept");
  std::visit([](auto& ws) { ws.text(true); }, ws_);
  state_.add_connection(shared_from_this());
  on_open();
  do_read();
}

void WebSocketConnection::do_read() {
  if (reading_ || closed_ || read_paused()) return;
  reading_ = true;
  std::visit(
      [this](auto& ws) {
        ws.async_read(buffer_, beast::bind_front_handler(&WebSocketConnection::on_read, shared_from_this()));
      },
      ws_);
}

void WebSocketConnection::on_read(beast::error_code ec, std::size_t) {
  reading_ = false;
  if (ec) {
    mark_closed();
    if (ec == websocket::error::message_too_big) state_.metrics().drop(DropReason::too_large);
    if (ec == websocket::error::bad_frame_payload) state_.metrics().drop(DropReason::bad_utf8);  // closed with 1007
    return fail(ec, read_what_);
  }
  const auto data = buffer_.cdata();
  on_message({static_cast<const char*>(data.data()), data.size()});
  buffer_.consume(buffer_.size());
  do_read();
}

void WebSocketConnection::send(std::shared_ptr<Slot> slot) {
  queue_.push_back(std::move(slot));
  on_queued();
  if (writing_ > 0) return;  // on_write continues
  do_write();
}

std::string_view WebSocketConnection::compose(std::size_t& slots) {
  slots = 1;
  return *queue_.front()->message;
}

void WebSocketConnection::do_write() {
  const std::string_view message = compose(writing_);
  std::visit(
      [&](auto& ws) {
        ws.async_write(net::buffer(message.data(), message.size()),
                       beast::bind_front_handler(&WebSocketConnection::on_write, shared_from_this()));
      },
      ws_);
}

void WebSocketConnection::on_write(beast::error_code ec, std::size_t) {
  if (ec) {
    mark_closed();
    return fail(ec, "websocket write");
  }
  const std::size_t written = writing_;
  queue_.erase(queue_.begin(), queue_.begin() + static_cast<std::ptrdiff_t>(written));
  writing_ = 0;
  on_written(written);
  if (!queue_.empty()) {
    do_write();
  } else if (shutting_down_) {
    return close_now();
  }
  do_read();
}

void WebSocketConnection::shut_down() {
  net::post(executor(), [self = shared_from_this()] {
    self->shutting_down_ = true;
    if (self->queue_.empty()) self->close_now();  // else on_write closes after the last message
  });
}

void WebSocketConnection::mark_closed() {
  if (closed_) return;
  closed_ = true;
  on_closed();
}

void WebSocketConnection::close_now() {
  if (closed_) return;
  mark_closed();
  // A pending read completes with websocket::error::closed once the peer answers.
  std::visit(
      [this](auto& ws) {
        ws.async_close(websocket::close_code::going_away, [self = shared_from_this()](beast::error_code ec) {
          if (ec) fail(ec, "websocket close");
        });
      },
      ws_);
}

}  // namespace pdr::server

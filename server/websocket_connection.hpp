#pragma once
// One WebSocket connection (ws or wss) on its connection's strand, whatever it carries: the handshake and
// its timeouts, one read at a time, and one bounded write queue (one write in flight, the rest
// queued). PhoneConnection (/v1/ingest) and DashboardConnection (/v1/subscribe) say what a
// read means and what goes into the queue.

#include <cstddef>
#include <deque>
#include <memory>
#include <string>
#include <string_view>

#include "server/net.hpp"
#include "server/shared_state.hpp"

namespace pdr::server {

/// The WebSocket over an upgraded HTTP connection, plain or TLS.
using WebSocketStream = std::variant<websocket::stream<beast::tcp_stream>, websocket::stream<TlsStream>>;

class WebSocketConnection : public Connection, public std::enable_shared_from_this<WebSocketConnection> {
 public:
  ~WebSocketConnection() override;
  /// Completes the handshake of the upgrade request `req`.
  void run(http::request<http::string_body> req);
  /// Writes what is queued, then sends a close frame (1001, going away).
  void shut_down() override;

 protected:
  // A queued message. For a dashboard, a user's queued position is one slot, overwritten by
  // newer ones.
  struct Slot {
    std::string user;  // set for positions
    std::shared_ptr<const std::string> message;
  };

  /// `max_message_bytes`: the largest message the peer may send; `read_what`: how a failed
  /// read is logged.
  WebSocketConnection(SharedState& state, HttpStream&& stream, std::size_t max_message_bytes, const char* read_what);

  /// Queues a message; it is written once those before it are.
  void send(std::shared_ptr<Slot> slot);
  /// Reads the next message unless a read is in flight, the connection is closed or
  /// read_paused().
  void do_read();

  /// The connection's strand.
  net::any_io_executor executor();

  SharedState& state_;
  WebSocketStream ws_;
  net::io_context& home_;                    // the thread this connection runs on: a session it creates runs there too
  std::deque<std::shared_ptr<Slot>> queue_;  // its first writing_ slots are being written
  std::size_t writing_ = 0;
  bool closed_ = false;

 private:
  // What the two kinds of connection do differently, all on the strand.
  virtual void on_open() {}                                    // after the handshake
  virtual void on_message(std::string_view text) = 0;          // a message from the peer
  virtual bool read_paused() const { return false; }           // stop reading (the peer does not read)
  virtual void on_closed() {}                                  // once, when the connection closes
  virtual void on_queued() {}                                  // a slot joined the queue
  virtual void on_written(std::size_t slots) { (void)slots; }  // a message of that many slots went out
  /// The next message to write, from the front of the queue, and in `slots` how many queued
  /// slots it carries: by default the first alone.
  virtual std::string_view compose(std::size_t& slots);

  void on_accept(beast::error_code ec);
  void on_read(beast::error_code ec, std::size_t bytes);
  void do_write();
  void on_write(beast::error_code ec, std::size_t bytes);
  void mark_closed();
  void close_now();

  const std::size_t max_message_bytes_;
  const char* const read_what_;
  beast::flat_buffer buffer_;
  bool reading_ = false;        // a read is in flight
  bool shutting_down_ = false;  // close once the queue is written
};

}  // namespace pdr::server

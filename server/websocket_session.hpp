#pragma once
// One WebSocket connection, on its connection's strand. A phone (/v1/ingest) sends batches
// and gets one ack per batch once it is committed; a dashboard (/v1/subscribe?users=a,b)
// gets events, one per message or (array=1) all those queued as one array. Writes: one in
// flight, the rest queued, the queue bounded: a phone that does not read its acks stops
// being read; a dashboard that reads slowly gets only the latest position of each user (and
// loses its oldest mode/notice events past the limit).

#include <deque>
#include <memory>
#include <set>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "server/net.hpp"
#include "server/shared_state.hpp"

namespace pdr::server {

class WebSocketSession : public Subscriber,
                         public Connection,
                         public std::enable_shared_from_this<WebSocketSession> {
 public:
  enum class Role { phone, dashboard };

  /// `tokens`: what the upgrade request presented (rest_api.hpp's request_tokens).
  WebSocketSession(SharedState& state, tcp::socket&& socket, Role role, std::vector<std::string> tokens);
  ~WebSocketSession() override;
  /// Completes the handshake of the upgrade request `req`.
  void run(http::request<http::string_body> req);

  bool wants(const std::string& user) const override;
  void deliver(const std::string& user, bool is_position, std::shared_ptr<const std::string> message) override;
  /// Writes what is queued, then sends a close frame (1001, going away).
  void shut_down() override;

 private:
  // A queued message. A user's queued position is one slot, overwritten by newer ones.
  struct Slot {
    std::string user;  // set for positions
    std::shared_ptr<const std::string> message;
  };

  void on_accept(beast::error_code ec);
  void do_read();
  void on_read(beast::error_code ec, std::size_t bytes);
  void on_batch(std::string_view text);
  void on_reply(const protocol::Reply& reply);
  void send(std::shared_ptr<Slot> slot);
  void do_write();
  void on_write(beast::error_code ec, std::size_t bytes);
  bool backlogged() const;
  void shrink_queue();
  void close_now();

  SharedState& state_;
  websocket::stream<beast::tcp_stream> ws_;
  net::io_context& home_;  // the thread this connection runs on: a session it creates runs there too
  const Role role_;
  const std::vector<std::string> tokens_;
  beast::flat_buffer buffer_;
  bool reading_ = false;  // a read is in flight
  bool closed_ = false;
  bool subscribed_ = false;
  bool shutting_down_ = false;  // close once the queue is written

  // Phone: the user of the last batch and their session, looked up once per user change.
  std::shared_ptr<UserSession> session_;
  std::size_t unacked_ = 0;

  // Dashboard: which users (empty: all); fixed before subscribing, so wants() needs no lock.
  std::set<std::string> users_;

  // Dashboard: one JSON array per message (`array=1`) instead of one event per message.
  bool event_arrays_ = false;
  std::vector<std::string_view> array_parts_;  // the events of the array being built (kept for its capacity)
  std::string array_message_;                  // the array being written

  std::deque<std::shared_ptr<Slot>> queue_;  // its first writing_ slots are being written
  std::size_t writing_ = 0;
  std::unordered_map<std::string, std::shared_ptr<Slot>> queued_positions_;
  std::size_t queued_events_ = 0;  // non-position slots in queue_
};

}  // namespace pdr::server

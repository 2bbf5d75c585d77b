#pragma once
// A phone on /v1/ingest: it sends batches and gets one ack per batch once the batch is
// committed. A phone that does not read its acks stops being read: at most ack-queue-limit
// batches are acknowledged-to-be or queued at a time.

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "server/websocket_connection.hpp"

namespace pdr::server {

class PhoneConnection final : public WebSocketConnection {
 public:
  /// `tokens`: what the upgrade request presented (rest_api.hpp's request_tokens).
  PhoneConnection(SharedState& state, HttpStream&& stream, std::vector<std::string> tokens);
  ~PhoneConnection() override;

 private:
  void on_message(std::string_view text) override;
  bool read_paused() const override;
  void on_reply(const protocol::Reply& reply);
  void send_error(std::string text);

  const std::vector<std::string> tokens_;
  // The user of the last batch and their session, looked up once per user change.
  std::shared_ptr<UserSession> session_;
  std::size_t unacked_ = 0;
};

}  // namespace pdr::server

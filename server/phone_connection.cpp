#include "server/phone_connection.hpp"

#include <chrono>

#include "server/user_session.hpp"

namespace pdr::server {

PhoneConnection::PhoneConnection(SharedState& state, HttpStream&& stream, std::vector<std::string> tokens)
    : WebSocketConnection(state, std::move(stream), protocol::kMaxBatchBytes, "ingest read"),
      tokens_(std::move(tokens)) {}

PhoneConnection::~PhoneConnection() {
  state_.metrics().ack_queue_depth.fetch_sub(static_cast<std::int64_t>(unacked_), std::memory_order_relaxed);
}

void PhoneConnection::send_error(std::string text) {
  send(std::make_shared<Slot>(Slot{"", std::make_shared<const std::string>(std::move(text))}));
}

void PhoneConnection::on_message(std::string_view text) {
  const auto read_at = std::chrono::steady_clock::now();
  auto parsed = protocol::parse_batch(text);
  if (!parsed) {
    state_.metrics().drop(drop_reason(parsed.error.code));
    return send_error(protocol::serialize_error(protocol::error_name(parsed.error.code), parsed.error.detail));
  }
  auto& batch = *parsed.value;
  auto token = state_.phone_token_for(tokens_, batch.user);
  if (!token) {
    state_.metrics().drop(DropReason::unauthorized);
    return send_error(
        protocol::serialize_error("unauthorized", "this token may not stream for " + batch.user, batch.seq));
  }
  if (!session_ || session_->user() != batch.user) session_ = state_.session(batch.user, true, &home_);
  if (!session_) return send_error(protocol::serialize_error("too_many_users", "max-known-users reached", batch.seq));
  batch.token = std::move(*token);  // which token's users it counts among (max-users-per-token)
  ++unacked_;
  state_.metrics().ack_queue_depth.fetch_add(1, std::memory_order_relaxed);
  // The ack comes from the store's thread: hop back onto this connection's strand.
  std::weak_ptr<PhoneConnection> weak = std::static_pointer_cast<PhoneConnection>(shared_from_this());
  auto strand = executor();
  session_->ingest({std::move(batch), Transport::websocket, read_at, [weak, strand](const protocol::Reply& reply) {
                      net::post(strand, [weak, reply] {
                        if (auto self = weak.lock()) self->on_reply(reply);
                      });
                    }});
}

void PhoneConnection::on_reply(const protocol::Reply& reply) {
  --unacked_;
  state_.metrics().ack_queue_depth.fetch_sub(1, std::memory_order_relaxed);
  if (closed_) return;
  send(std::make_shared<Slot>(Slot{"", std::make_shared<const std::string>(protocol::serialize_reply(reply))}));
  do_read();  // reading may have paused on the backlog
}

bool PhoneConnection::read_paused() const { return unacked_ + queue_.size() >= state_.config().ack_queue_limit; }

}  // namespace pdr::server

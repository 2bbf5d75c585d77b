#include "server/websocket_session.hpp"

#include <spdlog/spdlog.h>

#include "server/clock.hpp"
#include "server/rest_api.hpp"

namespace pdr::server {

namespace {

constexpr std::size_t kDashboardMessageMax = 4096;  // dashboards send nothing but control frames

}  // namespace

WebSocketSession::WebSocketSession(SharedState& state, tcp::socket&& socket, Role role,
                                   std::vector<std::string> tokens)
    : state_(state), ws_(std::move(socket)), home_(state.io().of(ws_.get_executor())), role_(role),
      tokens_(std::move(tokens)) {
  state_.metrics().connections.fetch_add(1, std::memory_order_relaxed);
}

WebSocketSession::~WebSocketSession() {
  auto& m = state_.metrics();
  m.connections.fetch_sub(1, std::memory_order_relaxed);
  m.subscriber_queue_depth.fetch_sub(role_ == Role::dashboard ? static_cast<std::int64_t>(queue_.size()) : 0);
  m.ack_queue_depth.fetch_sub(static_cast<std::int64_t>(unacked_), std::memory_order_relaxed);
}

void WebSocketSession::run(http::request<http::string_body> req) {
  if (role_ == Role::dashboard) {
    const std::string target(req.target());
    const std::string list = query_parameter(target, "users");
    for (std::size_t b = 0; b < list.size();) {
      const auto e = std::min(list.find(',', b), list.size());
      if (e > b) users_.insert(list.substr(b, e - b));
      b = e + 1;
    }
    event_arrays_ = query_parameter(target, "array") == "1";
  }
  websocket::stream_base::timeout timeout = websocket::stream_base::timeout::suggested(beast::role_type::server);
  timeout.handshake_timeout = seconds(state_.config().read_timeout_s);
  timeout.idle_timeout = seconds(state_.config().read_timeout_s);  // pings at half of it keep a quiet peer alive
  ws_.set_option(timeout);
  ws_.read_message_max(role_ == Role::phone ? protocol::kMaxBatchBytes : kDashboardMessageMax);
  ws_.set_option(websocket::stream_base::decorator(
      [](websocket::response_type& res) { res.set(http::field::server, "pdrd"); }));
  ws_.async_accept(req, beast::bind_front_handler(&WebSocketSession::on_accept, shared_from_this()));
}

void WebSocketSession::on_accept(beast::error_code ec) {
  if (ec) return fail(ec, "websocket accept");
  ws_.text(true);
  state_.add_connection(shared_from_this());
  if (role_ == Role::dashboard) {
    state_.subscribe(shared_from_this());
    subscribed_ = true;
  }
  do_read();
}

void WebSocketSession::do_read() {
  if (reading_ || closed_ || backlogged()) return;
  reading_ = true;
  ws_.async_read(buffer_, beast::bind_front_handler(&WebSocketSession::on_read, shared_from_this()));
}

void WebSocketSession::on_read(beast::error_code ec, std::size_t) {
  reading_ = false;
  if (ec) {
    closed_ = true;
    if (subscribed_) state_.unsubscribe(this);
    subscribed_ = false;
    if (ec == websocket::error::message_too_big) state_.metrics().drop(DropReason::too_large);
    if (ec == websocket::error::bad_frame_payload) state_.metrics().drop(DropReason::bad_utf8);  // closed with 1007
    return fail(ec, role_ == Role::phone ? "ingest read" : "subscriber read");
  }
  if (role_ == Role::phone) {
    const auto data = buffer_.cdata();
    on_batch({static_cast<const char*>(data.data()), data.size()});
  }
  buffer_.consume(buffer_.size());
  do_read();
}

void WebSocketSession::on_batch(std::string_view text) {
  const auto read_at = std::chrono::steady_clock::now();
  auto parsed = protocol::parse_batch(text);
  if (!parsed) {
    state_.metrics().drop(drop_reason(parsed.error.code));
    return send(std::make_shared<Slot>(
        Slot{"", std::make_shared<const std::string>(
                     protocol::serialize_error(protocol::error_name(parsed.error.code), parsed.error.detail))}));
  }
  auto& batch = *parsed.value;
  auto token = state_.phone_token_for(tokens_, batch.user);
  if (!token) {
    state_.metrics().drop(DropReason::unauthorized);
    return send(std::make_shared<Slot>(Slot{"", std::make_shared<const std::string>(protocol::serialize_error(
                                                    "unauthorized", "this token may not stream for " + batch.user, batch.seq))}));
  }
  if (!session_ || session_->user() != batch.user) session_ = state_.session(batch.user, true, &home_);
  if (!session_) {
    return send(std::make_shared<Slot>(Slot{
        "", std::make_shared<const std::string>(protocol::serialize_error("too_many_users", "max-known-users reached", batch.seq))}));
  }
  batch.token = std::move(*token);  // which token's users it counts among (max-users-per-token)
  ++unacked_;
  state_.metrics().ack_queue_depth.fetch_add(1, std::memory_order_relaxed);
  // The ack comes from the store's thread: hop back onto this connection's strand.
  std::weak_ptr<WebSocketSession> weak = shared_from_this();
  auto executor = ws_.get_executor();
  session_->ingest({std::move(batch), Transport::websocket, read_at, [weak, executor](const protocol::Reply& reply) {
                      net::post(executor, [weak, reply] {
                        if (auto self = weak.lock()) self->on_reply(reply);
                      });
                    }});
}

void WebSocketSession::on_reply(const protocol::Reply& reply) {
  --unacked_;
  state_.metrics().ack_queue_depth.fetch_sub(1, std::memory_order_relaxed);
  if (closed_) return;
  send(std::make_shared<Slot>(Slot{"", std::make_shared<const std::string>(protocol::serialize_reply(reply))}));
  do_read();  // reading may have paused on the backlog
}

bool WebSocketSession::backlogged() const {
  return role_ == Role::phone && unacked_ + queue_.size() >= state_.config().ack_queue_limit;
}

bool WebSocketSession::wants(const std::string& user) const { return users_.empty() || users_.count(user) > 0; }

void WebSocketSession::deliver(const std::string& user, bool is_position, std::shared_ptr<const std::string> message) {
  net::post(ws_.get_executor(), [self = shared_from_this(), user, is_position, message = std::move(message)] {
    if (self->closed_) return;
    if (is_position) {
      // Past the limit, a slow reader gets only the latest position of a user it has one
      // queued for; below it, every position (a fast reader loses nothing).
      auto it = self->queued_positions_.find(user);
      if (it != self->queued_positions_.end() && self->queue_.size() >= self->state_.config().subscriber_queue_limit) {
        it->second->message = message;
        self->state_.metrics().drop(DropReason::subscriber_replaced);
        return;
      }
      auto slot = std::make_shared<Slot>(Slot{user, message});
      self->queued_positions_[user] = slot;
      return self->send(std::move(slot));
    }
    ++self->queued_events_;
    self->send(std::make_shared<Slot>(Slot{"", message}));
    self->shrink_queue();
  });
}

void WebSocketSession::shrink_queue() {
  // Drop the oldest mode/notice events past the limit; never those being written (the front).
  for (auto it = queue_.begin() + static_cast<std::ptrdiff_t>(writing_);
       queued_events_ > state_.config().subscriber_queue_limit && it != queue_.end();) {
    if ((*it)->user.empty()) {
      it = queue_.erase(it);
      --queued_events_;
      state_.metrics().subscriber_queue_depth.fetch_sub(1, std::memory_order_relaxed);
      state_.metrics().drop(DropReason::subscriber_overflow);
    } else {
      ++it;
    }
  }
}

void WebSocketSession::send(std::shared_ptr<Slot> slot) {
  queue_.push_back(std::move(slot));
  if (role_ == Role::dashboard) state_.metrics().subscriber_queue_depth.fetch_add(1, std::memory_order_relaxed);
  if (writing_ > 0) return;  // on_write continues
  do_write();
}

void WebSocketSession::do_write() {
  // One message at a time, or, for a dashboard that asked for arrays, everything queued in
  // one message: a busy thread completes one write per pass over its other connections, so
  // a message per event caps a dashboard at a few hundred events per second.
  writing_ = event_arrays_ ? queue_.size() : 1;
  array_parts_.clear();
  for (std::size_t i = 0; i < writing_; ++i) {
    const auto& slot = queue_[i];
    // Once it is being written, a position slot can no longer be replaced.
    if (!slot->user.empty()) {
      if (auto it = queued_positions_.find(slot->user); it != queued_positions_.end() && it->second == slot) {
        queued_positions_.erase(it);
      }
    } else if (role_ == Role::dashboard) {
      --queued_events_;
    }
    if (event_arrays_) array_parts_.emplace_back(*slot->message);
  }
  if (event_arrays_) array_message_ = protocol::serialize_event_array(array_parts_);
  const std::string_view message = event_arrays_ ? std::string_view(array_message_) : *queue_.front()->message;
  ws_.async_write(net::buffer(message.data(), message.size()),
                  beast::bind_front_handler(&WebSocketSession::on_write, shared_from_this()));
}

void WebSocketSession::on_write(beast::error_code ec, std::size_t) {
  if (ec) {
    closed_ = true;
    if (subscribed_) state_.unsubscribe(this);
    subscribed_ = false;
    return fail(ec, "websocket write");
  }
  const auto written = static_cast<std::ptrdiff_t>(writing_);
  queue_.erase(queue_.begin(), queue_.begin() + written);
  writing_ = 0;
  if (role_ == Role::dashboard) {
    state_.metrics().subscriber_queue_depth.fetch_sub(written, std::memory_order_relaxed);
    state_.metrics().events_pushed.fetch_add(static_cast<std::uint64_t>(written), std::memory_order_relaxed);
    state_.metrics().messages_pushed.fetch_add(1, std::memory_order_relaxed);
  }
  if (!queue_.empty()) {
    do_write();
  } else if (shutting_down_) {
    return close_now();
  }
  do_read();
}

void WebSocketSession::shut_down() {
  net::post(ws_.get_executor(), [self = shared_from_this()] {
    self->shutting_down_ = true;
    if (self->queue_.empty()) self->close_now();  // else on_write closes after the last message
  });
}

void WebSocketSession::close_now() {
  if (closed_) return;
  closed_ = true;
  if (subscribed_) state_.unsubscribe(this);
  subscribed_ = false;
  // A pending read completes with websocket::error::closed once the peer answers.
  ws_.async_close(websocket::close_code::going_away,
                  [self = shared_from_this()](beast::error_code ec) { if (ec) fail(ec, "websocket close"); });
}

}  // namespace pdr::server

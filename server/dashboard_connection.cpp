#include "server/dashboard_connection.hpp"

#include <algorithm>

#include "server/rest_api.hpp"

namespace pdr::server {

namespace {

constexpr std::size_t kDashboardMessageMax = 4096;  // dashboards send nothing but control frames

}  // namespace

DashboardConnection::DashboardConnection(SharedState& state, HttpStream&& stream, const std::string& target)
    : WebSocketConnection(state, std::move(stream), kDashboardMessageMax, "subscriber read") {
  const std::string list = query_parameter(target, "users");
  for (std::size_t b = 0; b < list.size();) {
    const auto e = std::min(list.find(',', b), list.size());
    if (e > b) users_.insert(list.substr(b, e - b));
    b = e + 1;
  }
  event_arrays_ = query_parameter(target, "array") == "1";
}

DashboardConnection::~DashboardConnection() {
  state_.metrics().subscriber_queue_depth.fetch_sub(static_cast<std::int64_t>(queue_.size()));
}

std::shared_ptr<DashboardConnection> DashboardConnection::self() {
  return std::static_pointer_cast<DashboardConnection>(shared_from_this());
}

void DashboardConnection::on_open() {
  state_.subscribe(self());
  subscribed_ = true;
}

void DashboardConnection::on_closed() {
  if (subscribed_) state_.unsubscribe(this);
  subscribed_ = false;
}

bool DashboardConnection::wants(const std::string& user) const { return users_.empty() || users_.count(user) > 0; }

void DashboardConnection::deliver(const std::string& user, bool is_position,
                                  std::shared_ptr<const std::string> message) {
  net::post(executor(), [self = self(), user, is_position, message = std::move(message)] {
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

void DashboardConnection::shrink_queue() {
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

void DashboardConnection::on_queued() {
  state_.metrics().subscriber_queue_depth.fetch_add(1, std::memory_order_relaxed);
}

std::string_view DashboardConnection::compose(std::size_t& slots) {
  // One message at a time, or, for a dashboard that asked for arrays, everything queued in
  // one message: a busy thread completes one write per pass over its other connections, so
  // a message per event caps a dashboard at a few hundred events per second.
  slots = event_arrays_ ? queue_.size() : 1;
  array_parts_.clear();
  for (std::size_t i = 0; i < slots; ++i) {
    const auto& slot = queue_[i];
    // Once it is being written, a position slot can no longer be replaced.
    if (!slot->user.empty()) {
      if (auto it = queued_positions_.find(slot->user); it != queued_positions_.end() && it->second == slot) {
        queued_positions_.erase(it);
      }
    } else {
      --queued_events_;
    }
    if (event_arrays_) array_parts_.emplace_back(*slot->message);
  }
  if (!event_arrays_) return *queue_.front()->message;
  array_message_ = protocol::serialize_event_array(array_parts_);
  return array_message_;
}

void DashboardConnection::on_written(std::size_t slots) {
  auto& m = state_.metrics();
  m.subscriber_queue_depth.fetch_sub(static_cast<std::int64_t>(slots), std::memory_order_relaxed);
  m.events_pushed.fetch_add(static_cast<std::uint64_t>(slots), std::memory_order_relaxed);
  m.messages_pushed.fetch_add(1, std::memory_order_relaxed);
}

}  // namespace pdr::server

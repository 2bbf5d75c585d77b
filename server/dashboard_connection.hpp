#pragma once
// A dashboard on /v1/subscribe?users=a,b: it gets events, one per message or (array=1) all
// those queued as one array. A dashboard that reads slowly gets only the latest position of
// each user, and loses its oldest mode/notice events past subscriber-queue-limit.

#include <cstddef>
#include <memory>
#include <set>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "server/websocket_connection.hpp"

namespace pdr::server {

class DashboardConnection final : public WebSocketConnection, public Subscriber {
 public:
  /// `target`: the upgrade request's target, whose query says which users and how.
  DashboardConnection(SharedState& state, HttpStream&& stream, const std::string& target);
  ~DashboardConnection() override;

  bool wants(const std::string& user) const override;
  void deliver(const std::string& user, bool is_position, std::shared_ptr<const std::string> message) override;

 private:
  void on_open() override;
  void on_message(std::string_view) override {}  // dashboards send nothing but control frames
  void on_closed() override;
  void on_queued() override;
  void on_written(std::size_t slots) override;
  std::string_view compose(std::size_t& slots) override;
  void shrink_queue();
  std::shared_ptr<DashboardConnection> self();

  // Which users (empty: all); fixed before subscribing, so wants() needs no lock.
  std::set<std::string> users_;
  bool subscribed_ = false;

  // One JSON array per message (`array=1`) instead of one event per message.
  bool event_arrays_ = false;
  std::vector<std::string_view> array_parts_;  // the events of the array being built (kept for its capacity)
  std::string array_message_;                  // the array being written

  std::unordered_map<std::string, std::shared_ptr<Slot>> queued_positions_;
  std::size_t queued_events_ = 0;  // non-position slots in queue_
};

}  // namespace pdr::server

#pragma once
// Counters for /metrics: lock-free (relaxed atomics), written from any strand, rendered in
// the Prometheus text format.

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <string>
#include <string_view>

#include "protocol/wire_messages.hpp"

namespace pdr::server {

/// Why something a client sent was not used. The wire errors come first, in their order.
enum class DropReason {
  too_large = static_cast<int>(protocol::WireError::too_large),
  malformed_json,
  wrong_type,
  missing_field,
  unsupported_version,
  bad_id,
  datagram_too_short,
  bad_magic,
  bad_checksum,
  out_of_range,
  unauthorized,         // missing or wrong token
  too_many_users,       // max-users reached
  duplicate,            // batch already received
  lost,                 // sequence numbers never received (UDP)
  store_failed,         // the database refused a commit: not acknowledged
  subscriber_replaced,  // a slow dashboard's queued position replaced by a newer one
  subscriber_overflow,  // a slow dashboard's oldest queued mode/notice event dropped
  ack_not_sent,         // a UDP ack not sent: too many in flight, or the send failed
  bad_reading,          // a phone app's reading or CSV line that could not be used (fields, numbers)
  seq_jump,             // a batch whose seq jumps further ahead than max-seq-jump: refused
  phone_conflict,       // a batch from a second phone session while another streams for the user
  bad_utf8,             // a WebSocket text frame that is not UTF-8 (closed with 1007)
  bad_request,          // a REST request refused as malformed (400, 413, 431)
  tls_handshake,        // a TLS handshake that failed: an untrusted certificate, or not TLS after all
  count_
};
std::string_view drop_name(DropReason reason);
DropReason drop_reason(protocol::WireError error);

/// Cumulative histogram with fixed buckets, in seconds.
class LatencyHistogram {
 public:
  static constexpr std::array<double, 12> kBoundsS{0.0005, 0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1, 5};
  void record(std::chrono::steady_clock::duration d);
  /// Appends `name`_bucket/_sum/_count lines.
  void render(std::string& out, std::string_view name, std::string_view help) const;

 private:
  std::array<std::atomic<std::uint64_t>, kBoundsS.size() + 1> buckets_{};  // last: +Inf
  std::atomic<std::uint64_t> sum_us_{0};
};

struct Metrics {
  std::atomic<std::uint64_t> samples_in{0};
  std::atomic<std::uint64_t> batches_websocket{0};
  std::atomic<std::uint64_t> batches_udp{0};
  std::atomic<std::uint64_t> batches_app{0};      // made by the phone-app adapters (Sensor Logger, ...)
  std::atomic<std::uint64_t> events_out{0};       // produced by pipelines
  std::atomic<std::uint64_t> events_pushed{0};    // written to subscribers
  std::atomic<std::uint64_t> messages_pushed{0};  // carrying them (array=1: several events each)
  std::atomic<std::int64_t> sessions_live{0};     // users with a pipeline in memory
  std::atomic<std::int64_t> users_known{0};       // users with a session object
  std::atomic<std::int64_t> connections{0};       // open HTTP/WebSocket connections
  std::atomic<std::int64_t> subscribers{0};
  std::atomic<std::int64_t> subscriber_queue_depth{0};  // messages queued, all dashboards
  std::atomic<std::int64_t> ack_queue_depth{0};         // batches awaiting their ack, all phones
  std::atomic<std::int64_t> mqtt_connected{0};          // 1 while the MQTT broker has pdrd connected
  std::atomic<std::uint64_t> mqtt_published{0};         // positions handed to the broker's connection
  std::atomic<std::uint64_t> mqtt_unsent_offline{0};    // not published: the broker was not connected
  std::atomic<std::uint64_t> mqtt_unsent_backlog{0};    // not published: too many still waiting to go out
  std::array<std::atomic<std::uint64_t>, static_cast<std::size_t>(DropReason::count_)> drops{};
  LatencyHistogram ingest_latency;  // batch read -> its events published to subscribers
  LatencyHistogram commit_latency;  // batch read -> its results committed (the ack can go)

  void drop(DropReason reason, std::uint64_t n = 1) {
    drops[static_cast<std::size_t>(reason)].fetch_add(n, std::memory_order_relaxed);
  }
  std::uint64_t dropped(DropReason reason) const {
    return drops[static_cast<std::size_t>(reason)].load(std::memory_order_relaxed);
  }
  /// The Prometheus exposition text (version 0.0.4).
  std::string render() const;
};

}  // namespace pdr::server

#include "server/metrics.hpp"

#include <cstdio>

namespace pdr::server {

namespace {

constexpr auto relaxed = std::memory_order_relaxed;

void line(std::string& out, std::string_view name, std::string_view labels, double value) {
  char number[64];
  std::snprintf(number, sizeof number, "%.17g", value);
  out.append(name).append(labels).append(" ").append(number).append("\n");
}

void header(std::string& out, std::string_view name, std::string_view type, std::string_view help) {
  out.append("# HELP ").append(name).append(" ").append(help).append("\n");
  out.append("# TYPE ").append(name).append(" ").append(type).append("\n");
}

template <class T>
void single(std::string& out, std::string_view name, std::string_view type, std::string_view help,
            const std::atomic<T>& value) {
  header(out, name, type, help);
  line(out, name, "", static_cast<double>(value.load(relaxed)));
}

}  // namespace

std::string_view drop_name(DropReason reason) {
  if (reason < DropReason::unauthorized) return protocol::error_name(static_cast<protocol::WireError>(reason));
  switch (reason) {
    case DropReason::unauthorized: return "unauthorized";
    case DropReason::too_many_users: return "too_many_users";
    case DropReason::duplicate: return "duplicate";
    case DropReason::lost: return "lost";
    case DropReason::store_failed: return "store_failed";
    case DropReason::subscriber_replaced: return "subscriber_replaced";
    case DropReason::subscriber_overflow: return "subscriber_overflow";
    case DropReason::ack_not_sent: return "ack_not_sent";
    case DropReason::bad_reading: return "bad_reading";
    case DropReason::seq_jump: return "seq_jump";
    case DropReason::phone_conflict: return "phone_conflict";
    case DropReason::bad_utf8: return "bad_utf8";
    case DropReason::bad_request: return "bad_request";
    case DropReason::tls_handshake: return "tls_handshake";
    default: return "unknown";
  }
}

DropReason drop_reason(protocol::WireError error) { return static_cast<DropReason>(error); }

void LatencyHistogram::record(std::chrono::steady_clock::duration d) {
  const double s = std::chrono::duration<double>(d).count();
  std::size_t i = 0;
  while (i < kBoundsS.size() && s > kBoundsS[i]) ++i;
  buckets_[i].fetch_add(1, relaxed);
  sum_us_.fetch_add(static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::microseconds>(d).count()),
                    relaxed);
}

void LatencyHistogram::render(std::string& out, std::string_view name, std::string_view help) const {
  header(out, name, "histogram", help);
  const std::string bucket = std::string(name) + "_bucket";
  std::uint64_t cumulative = 0;
  for (std::size_t i = 0; i <= kBoundsS.size(); ++i) {
    cumulative += buckets_[i].load(relaxed);
    char le[48];
    if (i < kBoundsS.size()) {
      std::snprintf(le, sizeof le, "{le=\"%g\"}", kBoundsS[i]);
    } else {
      std::snprintf(le, sizeof le, "{le=\"+Inf\"}");
    }
    line(out, bucket, le, static_cast<double>(cumulative));
  }
  line(out, std::string(name) + "_sum", "", static_cast<double>(sum_us_.load(relaxed)) * 1e-6);
  line(out, std::string(name) + "_count", "", static_cast<double>(cumulative));
}

std::string Metrics::render() const {
  std::string out;
  header(out, "pdrd_build_info", "gauge", "Always 1; the label says which pdrd runs.");
  line(out, "pdrd_build_info", "{version=\"" PDR_VERSION "\"}", 1);
  single(out, "pdrd_samples_in_total", "counter", "Samples accepted into pipelines.", samples_in);
  header(out, "pdrd_batches_in_total", "counter", "Batches (WebSocket messages, UDP datagrams) accepted.");
  line(out, "pdrd_batches_in_total", "{transport=\"websocket\"}", static_cast<double>(batches_websocket.load(relaxed)));
  line(out, "pdrd_batches_in_total", "{transport=\"udp\"}", static_cast<double>(batches_udp.load(relaxed)));
  line(out, "pdrd_batches_in_total", "{transport=\"app\"}", static_cast<double>(batches_app.load(relaxed)));
  single(out, "pdrd_events_out_total", "counter", "Events (positions, mode changes, notices) produced.", events_out);
  single(out, "pdrd_events_pushed_total", "counter", "Events written to dashboard subscribers.", events_pushed);
  single(out, "pdrd_messages_pushed_total", "counter", "WebSocket messages carrying them.", messages_pushed);
  single(out, "pdrd_sessions_live", "gauge", "Users with a pipeline in memory.", sessions_live);
  single(out, "pdrd_users_known", "gauge", "Users seen since start (live or idle).", users_known);
  single(out, "pdrd_connections", "gauge", "Open HTTP and WebSocket connections.", connections);
  single(out, "pdrd_subscribers", "gauge", "Dashboard subscriptions, and the MQTT publisher.", subscribers);
  single(out, "pdrd_subscriber_queue_depth", "gauge", "Messages queued for dashboards, all together.",
         subscriber_queue_depth);
  single(out, "pdrd_ack_queue_depth", "gauge", "Batches waiting for their ack, all phones together.", ack_queue_depth);
  single(out, "pdrd_mqtt_connected", "gauge", "1 while connected to mqtt-url's broker.", mqtt_connected);
  single(out, "pdrd_mqtt_published_total", "counter", "Positions published to MQTT.", mqtt_published);
  header(out, "pdrd_mqtt_unsent_total", "counter", "Positions not published to MQTT, by reason.");
  line(out, "pdrd_mqtt_unsent_total", "{reason=\"offline\"}", static_cast<double>(mqtt_unsent_offline.load(relaxed)));
  line(out, "pdrd_mqtt_unsent_total", "{reason=\"backlog\"}", static_cast<double>(mqtt_unsent_backlog.load(relaxed)));
  header(out, "pdrd_drops_total", "counter", "Input not used, by reason.");
  for (std::size_t i = static_cast<std::size_t>(DropReason::too_large); i < drops.size(); ++i) {
    line(out, "pdrd_drops_total", "{reason=\"" + std::string(drop_name(static_cast<DropReason>(i))) + "\"}",
         static_cast<double>(drops[i].load(relaxed)));
  }
  ingest_latency.render(out, "pdrd_ingest_latency_seconds", "Batch read to its events published.");
  commit_latency.render(out, "pdrd_commit_latency_seconds", "Batch read to its results committed.");
  return out;
}

}  // namespace pdr::server

#pragma once
// `pdr load`: many phones streaming to one pdrd at once, plus one dashboard subscriber, on a
// few Asio threads (an io_context per thread, each phone on one of them: no thread per
// phone, no locks). Measures what the daemon accepts and how late positions reach the
// dashboard.
//
// Latency. A position comes out of the pipeline only after the step's peak is confirmed,
// i.e. some batches after its samples: that delay is the algorithm's, the same offline. So
// the generator runs the daemon's Pipeline (same settings, same mode model) on every phone's
// batches beforehand and knows after which batch each position is emitted (pdrd pushes a
// whole batch, then polls). Latency of position i = the time the subscriber received it -
// the time the batch that emits it was handed to the phone's connection. It covers the
// network, parsing, the pipeline, the commit and the push; not the step detector's delay.

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/pipeline.hpp"
#include "core/recording.hpp"

namespace pdr::cli {

struct LoadOptions {
  std::string host = "127.0.0.1";
  std::uint16_t port = 8780;
  std::uint16_t udp_port = 8781;
  bool udp = false;         // phones send UDP datagrams (no acks) instead of WebSocket
  std::size_t phones = 10;  // at most 99999
  double duration_s = 10;   // of sending, after every phone is connected
  double batch_s = 0.1;     // one batch per phone this often
  // Phone i starts sending i / phones of this after the first. Real phones connect at unrelated
  // moments; started together, every phone's mode window (one per 1.28 s of samples) would
  // fall due in the same instant, a burst no real deployment sees.
  double start_spread_s = 1.28;
  double rate_hz = 100;       // acc, gyr and mag, each
  std::size_t variants = 16;  // distinct time shifts of the recordings (offline pipeline runs)
  unsigned threads = 1;
  std::string token;            // phone token
  std::string dashboard_token;  // subscriber and /metrics
  bool event_arrays = true;     // the subscriber asks for all queued events in one message (array=1)
  int pid = 0;                  // pdrd's process id, for its CPU and RSS; 0: not measured
  double grace_s = 3;           // after sending stops, how long to wait for acks and positions
  PipelineSettings settings;    // must be the daemon's (same --mode-model) for exact latencies
};

struct LoadReport {
  std::size_t phones = 0, connected = 0, connect_failures = 0, disconnects = 0;
  double duration_s = 0;
  std::size_t batches_sent = 0, samples_sent = 0;
  std::size_t acked = 0, samples_acked = 0, duplicates = 0, ack_errors = 0, missing_acks = 0;  // WebSocket
  std::size_t positions_expected = 0, positions_received = 0, positions_unexpected = 0;
  std::size_t unreadable_events = 0;  // pushed messages that parse_events refused
  std::string subscriber_error;       // the subscriber's connection broke (empty: it did not)
  std::optional<double> latency_ms_p50, latency_ms_p99, latency_ms_p999;  // position latency (see above)
  std::optional<double> ack_ms_p50, ack_ms_p99;                           // batch sent -> its ack
  double timer_lag_ms_p99 = 0;  // how late the generator's own send timers fired: its overload
  // How late an otherwise idle thread of the generator woke from 5 ms sleeps during the run:
  // the machine's own scheduling delay, which every hop of a position's path can meet.
  std::optional<double> idle_wake_ms_p99, idle_wake_ms_p999;
  // /metrics differences over the run.
  double daemon_samples_in = 0, daemon_batches_in = 0, daemon_pushed = 0;
  std::map<std::string, double> daemon_drops;  // by reason, only those that moved
  std::optional<double> pdrd_cpu_pct, pdrd_rss_mb;
  double own_cpu_pct = 0;

  /// Accepted samples per second: acked (WebSocket) or taken by the daemon (UDP, /metrics).
  double samples_per_s() const;
  double positions_per_s() const { return duration_s > 0 ? positions_received / duration_s : 0; }
  /// Every loss together: ack errors, missing acks and positions, daemon drops.
  double dropped() const;
  nlohmann::json to_json() const;
};

/// Runs the load. `recordings` are resampled to options.rate_hz (resample_imu); phone i
/// streams variant i % variants: recording v % recordings, started at a different point and
/// looped. Throws std::runtime_error when pdrd cannot be reached at all.
LoadReport run_load(const std::vector<Recording>& recordings, const LoadOptions& options);

/// `samples` from samples[start] on, looped (the clock keeps increasing across the seam: each
/// lap is shifted by the recording's span plus one `period_s`), until `duration_s` of sensor
/// time is covered.
std::vector<RawSample> looped_stream(std::span<const RawSample> samples, std::size_t start, double duration_s,
                                     double period_s);

/// Prometheus text -> value per series ("name" or "name{labels}"); comments skipped.
std::map<std::string, double> parse_prometheus(std::string_view text);

/// utime + stime of a /proc/PID/stat line, in clock ticks; nullopt if it does not parse.
std::optional<std::uint64_t> proc_stat_cpu_ticks(std::string_view stat);

}  // namespace pdr::cli

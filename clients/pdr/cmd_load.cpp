// `pdr load`: simulates many phones streaming to a running pdrd (see load_generator.hpp).
#include <cmath>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "clients/io/load_recording.hpp"
#include "clients/pdr/args.hpp"
#include "clients/pdr/commands.hpp"
#include "clients/pdr/load_generator.hpp"
#include "clients/pdr/pipeline_options.hpp"

namespace pdr::cli {

namespace {

const std::string kUsage = std::string(
                               "pdr load --phones N --duration S RECORDING... [--host H] [--port P] [--udp-port P] "
                               "[--transport ws|udp] [--token T] [--dashboard-token T] [--pid PDRD_PID] "
                               "[--batch-s S] [--threads K] [--variants V] [--grace-s S] [--event-per-message] ") +
                           kPipelineOptionsUsage + " [--json]";

double bounded(const Args& args, const std::string& name, double fallback, double min, double max) {
  const double v = args.number(name).value_or(fallback);
  if (!(v >= min && v <= max)) {
    std::ostringstream text;
    text << "--" << name << " must be between " << min << " and " << max;
    throw UsageError(text.str());
  }
  return v;
}

std::size_t whole(const Args& args, const std::string& name, double fallback, double min, double max) {
  const double v = bounded(args, name, fallback, min, max);
  if (v != std::floor(v)) throw UsageError("--" + name + " must be a whole number");
  return static_cast<std::size_t>(v);
}

std::string cell(const std::optional<double>& v) {
  if (!v) return "-";
  std::ostringstream out;
  out << std::fixed << std::setprecision(1) << *v;
  return out.str();
}

}  // namespace

int cmd_load(const Words& words) {
  Args args(words, Options{{"phones", "N", "phones streaming at once, 1 to 99999 (required)"},
                           {"duration", "S", "seconds of streaming once all are connected (required)"},
                           {"host", "H", "pdrd's address (default 127.0.0.1)"},
                           {"port", "P", "pdrd's HTTP/WebSocket port (default 8780)"},
                           {"udp-port", "P", "pdrd's UDP port (default 8781)"},
                           {"transport", "ws|udp", "WebSocket with acks, or UDP datagrams (default ws)"},
                           {"token", "T", "phone token"},
                           {"dashboard-token", "T", "token of the subscriber that measures latency, and of /metrics"},
                           {"pid", "PDRD_PID", "pdrd's process id, to report its CPU and memory"},
                           {"batch-s", "S", "one batch per phone this often (default 0.1)"},
                           {"threads", "K", "sending threads, 1 to 64 (default 1)"},
                           {"variants", "V", "distinct time shifts of the recordings (default 16)"},
                           {"grace-s", "S", "wait for acks and positions after sending stops (default 3)"},
                           {"event-per-message", "", "subscribe for one event per message instead of arrays"},
                           {"json", "", "print JSON instead of text"}} +
                       kPipelineOptions);
  args.expect_positionals(1, 1000, kUsage);
  if (!args.option("phones") || !args.option("duration")) throw UsageError("usage: " + kUsage);
  LoadOptions o;
  o.phones = whole(args, "phones", 0, 1, 99999);
  o.duration_s = bounded(args, "duration", 0, 0.5, 86400);
  o.host = args.option_or("host", o.host);
  o.port = static_cast<std::uint16_t>(whole(args, "port", o.port, 1, 65535));
  o.udp_port = static_cast<std::uint16_t>(whole(args, "udp-port", o.udp_port, 1, 65535));
  const std::string transport = args.option_or("transport", "ws");
  if (transport != "ws" && transport != "udp") throw UsageError("--transport is ws or udp, not '" + transport + "'");
  o.udp = transport == "udp";
  o.token = args.option_or("token", "");
  o.dashboard_token = args.option_or("dashboard-token", "");
  o.pid = static_cast<int>(whole(args, "pid", 0, 0, 1 << 30));
  o.batch_s = bounded(args, "batch-s", o.batch_s, 0.01, 10);
  o.threads = static_cast<unsigned>(whole(args, "threads", o.threads, 1, 64));
  o.variants = whole(args, "variants", static_cast<double>(o.variants), 1, 1000);
  o.grace_s = bounded(args, "grace-s", o.grace_s, 0, 600);
  o.event_arrays = !args.flag("event-per-message");
  o.settings = pipeline_settings(args);

  std::vector<Recording> recordings;
  for (const auto& path : args.positionals()) recordings.push_back(io::load_recording(path));
  const LoadReport r = run_load(recordings, o);

  if (args.flag("json")) {
    std::cout << r.to_json().dump(2) << "\n";
  } else {
    const auto row = [](const std::string& name, const auto& value) {
      std::cout << "  " << std::left << std::setw(34) << name << value << "\n";
    };
    std::cout << "pdr load: " << r.phones << " phones (" << transport << "), " << r.duration_s << " s\n";
    row("connected / failed", std::to_string(r.connected) + " / " + std::to_string(r.connect_failures));
    row("batches sent / acked", std::to_string(r.batches_sent) + " / " + std::to_string(r.acked));
    row("samples/s accepted", cell(r.samples_per_s()));
    row("positions/s received", cell(r.positions_per_s()));
    row("latency ms p50/p99/p99.9",
        cell(r.latency_ms_p50) + " / " + cell(r.latency_ms_p99) + " / " + cell(r.latency_ms_p999));
    row("ack ms p50/p99", cell(r.ack_ms_p50) + " / " + cell(r.ack_ms_p99));
    row("positions expected/got", std::to_string(r.positions_expected) + " / " + std::to_string(r.positions_received));
    row("unexpected positions", r.positions_unexpected);
    if (r.unreadable_events) row("unreadable events", r.unreadable_events);
    if (!r.subscriber_error.empty()) row("subscriber broke", r.subscriber_error);
    row("ack errors / missing", std::to_string(r.ack_errors) + " / " + std::to_string(r.missing_acks));
    for (const auto& [reason, count] : r.daemon_drops) row("daemon drop: " + reason, count);
    row("dropped (all)", r.dropped());
    row("pdrd CPU % / RSS MB", cell(r.pdrd_cpu_pct) + " / " + cell(r.pdrd_rss_mb));
    row("pdr load CPU %", cell(r.own_cpu_pct));
    row("send timer lag ms p99", cell(r.timer_lag_ms_p99));
    row("idle wake-up late ms p99/p99.9", cell(r.idle_wake_ms_p99) + " / " + cell(r.idle_wake_ms_p999));
  }
  return r.dropped() == 0 ? 0 : 1;
}

}  // namespace pdr::cli

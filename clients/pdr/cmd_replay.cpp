// `pdr replay`: streams a recording to a running pdrd as a phone would, and reports what the
// daemon acknowledged.
#include <chrono>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "clients/io/load_recording.hpp"
#include "clients/pdr/args.hpp"
#include "clients/pdr/commands.hpp"
#include "clients/pdr/phone_stream.hpp"
#include "clients/pdr/progress.hpp"
#include "core/error_stats.hpp"
#include "core/recording_replay.hpp"
#include "server/client.hpp"

namespace pdr::cli {

namespace {

using Clock = std::chrono::steady_clock;
using nlohmann::json;

// Fewer than the daemon's default ack-queue-limit (64), so it never stops reading us.
constexpr std::size_t kMaxUnacked = 32;
constexpr auto kAckTimeout = std::chrono::seconds(10);

const char* const kUsage =
    "pdr replay RECORDING [--host H] [--port P] [--udp-port P] [--transport ws|udp] [--user U] [--device D] "
    "[--session S] [--token T] [--dashboard-token T] [--speed N] [--batch-s S] [--loss P] [--jitter-ms J] "
    "[--seed K] [--json]";

struct Tally {
  std::size_t batches = 0, sent = 0, lost_by_loss = 0, acked = 0, duplicates = 0, samples_sent = 0;
  std::map<std::string, std::size_t> errors;  // by code
  std::vector<double> ack_ms;
  double elapsed_s = 0;
  std::size_t error_count() const {
    std::size_t n = 0;
    for (const auto& [code, count] : errors) n += count;
    return n;
  }
};

std::uint16_t port_option(const Args& args, const std::string& name, std::uint16_t fallback) {
  const auto v = args.number(name);
  if (!v) return fallback;
  if (*v < 1 || *v > 65535 || *v != static_cast<std::uint16_t>(*v)) {
    throw UsageError("--" + name + " must be a port number (1-65535)");
  }
  return static_cast<std::uint16_t>(*v);
}

// WebSocket: sends on schedule with at most kMaxUnacked batches unacknowledged, reading acks
// while it waits; then waits for the last acks.
void replay_websocket(client::WebSocketClient& ws, const std::vector<protocol::IngestBatch>& batches,
                      const std::vector<SendSlot>& slots, Tally& tally) {
  std::vector<std::optional<Clock::time_point>> sent_at(batches.size());
  std::size_t unacked = 0;
  const auto on_reply = [&](const std::string& text) {
    const auto reply = protocol::parse_reply(text);
    if (unacked > 0) --unacked;
    if (!reply) {
      ++tally.errors["unreadable_reply"];
      return;
    }
    if (!reply.value->ack) {
      ++tally.errors[reply.value->error_code];
      return;
    }
    ++tally.acked;
    if (reply.value->ack->duplicate) ++tally.duplicates;
    const auto seq = reply.value->ack->seq;
    if (seq < sent_at.size() && sent_at[seq]) {
      tally.ack_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - *sent_at[seq]).count());
    }
  };
  const auto start = Clock::now();
  Progress progress("pdr replay: batches sent", slots.size());
  for (const SendSlot& slot : slots) {
    progress.update(tally.sent + tally.lost_by_loss);
    if (slot.lost) {
      ++tally.lost_by_loss;
      continue;
    }
    const auto due = start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(slot.send_at_s));
    // Read acks while waiting for the send time, or for room under kMaxUnacked.
    while (Clock::now() < due || unacked >= kMaxUnacked) {
      const auto wait = unacked >= kMaxUnacked ? std::chrono::duration_cast<std::chrono::milliseconds>(kAckTimeout)
                                               : std::chrono::ceil<std::chrono::milliseconds>(due - Clock::now());
      const auto text = ws.receive(wait);
      if (text) {
        on_reply(*text);
      } else if (unacked >= kMaxUnacked) {
        throw std::runtime_error("no reply from pdrd within 10 s");
      }
    }
    const auto& batch = batches[slot.batch];
    ws.send(protocol::serialize_batch(batch));
    sent_at[slot.batch] = Clock::now();
    ++unacked;
    ++tally.sent;
    tally.samples_sent += batch.samples.size();
  }
  const auto deadline = Clock::now() + kAckTimeout;
  while (unacked > 0 && Clock::now() < deadline) {
    if (auto text = ws.receive(std::chrono::ceil<std::chrono::milliseconds>(deadline - Clock::now()))) on_reply(*text);
  }
  ws.close();
  tally.elapsed_s = std::chrono::duration<double>(Clock::now() - start).count();
}

// UDP: fire and forget, on schedule.
void replay_udp(client::UdpClient& udp, const std::vector<protocol::IngestBatch>& batches,
                const std::vector<SendSlot>& slots, Tally& tally) {
  const auto start = Clock::now();
  Progress progress("pdr replay: datagrams sent", slots.size());
  for (const SendSlot& slot : slots) {
    progress.update(tally.sent + tally.lost_by_loss);
    if (slot.lost) {
      ++tally.lost_by_loss;
      continue;
    }
    std::this_thread::sleep_until(
        start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(slot.send_at_s)));
    const auto& batch = batches[slot.batch];
    udp.send(protocol::serialize_datagram(batch));
    ++tally.sent;
    tally.samples_sent += batch.samples.size();
  }
  tally.elapsed_s = std::chrono::duration<double>(Clock::now() - start).count();
}

// The daemon's view of the user (GET /v1/users/U), once it has taken every batch it will
// take: UDP has no acks, so wait (at most 10 s) until its counters have not moved for 1 s. A
// daemon short of CPU (sanitiser builds, a loaded host) can pause for a few hundred
// milliseconds with datagrams still queued; one unchanged read 100 ms later took that pause
// for the end (CI under ASan: 46 of 158 batches counted).
std::optional<json> daemon_status(const std::string& host, std::uint16_t port, const std::string& user,
                                  const std::string& token, std::uint64_t expected_next_seq) {
  constexpr auto kPoll = std::chrono::milliseconds(100);
  constexpr int kQuietPolls = 10;
  std::optional<json> status;
  int unchanged = 0;
  const auto deadline = Clock::now() + std::chrono::seconds(10);
  do {
    const auto reply = client::http_request(host, port, "GET", "/v1/users/" + user, "", token);
    if (reply.status != 200) return std::nullopt;
    const json now = json::parse(reply.body, nullptr, false);
    if (!now.is_object()) return std::nullopt;
    unchanged = status && *status == now ? unchanged + 1 : 0;
    status = now;
    if (unchanged >= kQuietPolls || now.value("next_seq", std::uint64_t{0}) >= expected_next_seq) break;
    std::this_thread::sleep_for(kPoll);
  } while (Clock::now() < deadline);
  return status;
}

double round_ms(double ms) { return std::round(ms * 100) / 100; }

std::string two_decimals(double v) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(2) << v;
  return out.str();
}

}  // namespace

int cmd_replay(const Words& words) {
  Args args(words, {{"host", "H", "pdrd's address (default 127.0.0.1)"},
                    {"port", "P", "pdrd's HTTP/WebSocket port (default 8780)"},
                    {"udp-port", "P", "pdrd's UDP port (default 8781)"},
                    {"transport", "ws|udp", "WebSocket batches with acks, or UDP datagrams (default ws)"},
                    {"user", "U", "the walker (default replay)"},
                    {"device", "D", "the phone's id (default pdr-replay)"},
                    {"session", "S", "the phone session (default replay-<unix time>)"},
                    {"token", "T", "phone token"},
                    {"dashboard-token", "T", "token to read the positions back (default: --token)"},
                    {"speed", "N", "times real time; 0: as fast as pdrd acknowledges (default 1)"},
                    {"batch-s", "S", "seconds of samples per batch (default 0.1)"},
                    {"loss", "P", "share of UDP datagrams dropped on purpose, 0 to 1 (default 0)"},
                    {"jitter-ms", "J", "random delay of each batch, ms (default 0)"},
                    {"seed", "K", "seed of the loss and jitter (default 1)"},
                    {"json", "", "print JSON instead of text"}});
  args.expect_positionals(1, 1, kUsage);
  const std::string host = args.option_or("host", "127.0.0.1");
  const std::uint16_t port = port_option(args, "port", 8780);
  const std::uint16_t udp_port = port_option(args, "udp-port", 8781);
  const std::string transport = args.option_or("transport", "ws");
  if (transport != "ws" && transport != "udp") throw UsageError("--transport is ws or udp, not '" + transport + "'");
  const double batch_s = args.number("batch-s").value_or(0.1);
  if (!(batch_s > 0 && batch_s <= 60)) throw UsageError("--batch-s must be in (0, 60] seconds");
  const double seed = args.number("seed").value_or(1);
  if (!(seed >= 0 && seed < 1.8e19)) throw UsageError("--seed must be a non-negative integer");
  const std::string user = args.option_or("user", "replay");
  const std::string device = args.option_or("device", "pdr-replay");
  const std::string session =
      args.option_or("session", "replay-" + std::to_string(std::chrono::duration_cast<std::chrono::seconds>(
                                                               std::chrono::system_clock::now().time_since_epoch())
                                                               .count()));
  const std::string token = args.option_or("token", "");
  const std::pair<std::string, std::string> ids[] = {{"user", user}, {"device", device}, {"session", session}};
  for (const auto& [name, id] : ids) {
    if (!protocol::valid_id(id)) throw UsageError("--" + name + ": 1 to 64 of A-Z a-z 0-9 . _ -");
  }

  const std::vector<RawSample> samples = interleave_samples(io::load_recording(args.positionals()[0]));
  if (samples.empty()) throw std::runtime_error("the recording has no samples");
  auto batches = make_batches(samples, batch_s, user, device, session);
  std::vector<double> ready_s;
  for (const auto& b : batches) ready_s.push_back(b.samples.back().t_s - samples.front().t_s);
  std::vector<SendSlot> slots;
  try {
    slots = schedule_sends(ready_s, args.number("speed").value_or(1), args.number("loss").value_or(0),
                           args.number("jitter-ms").value_or(0), static_cast<std::uint64_t>(seed), transport == "ws");
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--speed, --loss, --jitter-ms: ") + e.what());
  }

  Tally tally;
  tally.batches = batches.size();
  if (transport == "ws") {
    client::WebSocketClient ws(host, port, token.empty() ? "/v1/ingest" : "/v1/ingest?token=" + token);
    replay_websocket(ws, batches, slots, tally);
  } else {
    for (auto& b : batches) b.token = token;
    client::UdpClient udp(host, udp_port);
    replay_udp(udp, batches, slots, tally);
  }
  const auto status = daemon_status(host, port, user, args.option_or("dashboard-token", token), batches.size());

  const bool websocket = transport == "ws";
  const std::size_t missing = websocket ? tally.sent - std::min(tally.sent, tally.acked + tally.error_count()) : 0;
  json out{{"recording", args.positionals()[0]},
           {"transport", transport},
           {"user", user},
           {"session", session},
           {"batches", tally.batches},
           {"sent", tally.sent},
           {"lost_by_loss", tally.lost_by_loss},
           {"samples_sent", tally.samples_sent},
           {"elapsed_s", tally.elapsed_s},
           {"errors", tally.errors}};
  if (websocket) {
    out["acked"] = tally.acked;
    out["duplicates"] = tally.duplicates;
    out["missing_acks"] = missing;
    out["ack_ms_p50"] = round_ms(percentile(tally.ack_ms, 50));
    out["ack_ms_p99"] = round_ms(percentile(tally.ack_ms, 99));
  }
  if (status) out["daemon"] = *status;

  if (args.flag("json")) {
    std::cout << out.dump(2) << "\n";
  } else {
    const auto row = [](const std::string& name, const auto& value) {
      std::cout << "  " << std::left << std::setw(22) << name << value << "\n";
    };
    std::cout << "replay " << args.positionals()[0] << " -> " << transport << " " << host << " as user " << user
              << ", session " << session << "\n";
    row("batches", tally.batches);
    row("sent", tally.sent);
    row("lost by --loss", tally.lost_by_loss);
    row("samples sent", tally.samples_sent);
    if (websocket) {
      row("acked", tally.acked);
      row("duplicates", tally.duplicates);
      row("missing acks", missing);
      if (!tally.ack_ms.empty()) {
        row("ack ms p50 / p99",
            two_decimals(percentile(tally.ack_ms, 50)) + " / " + two_decimals(percentile(tally.ack_ms, 99)));
      }
    }
    row("errors", tally.error_count());
    for (const auto& [code, count] : tally.errors) row("  " + code, count);
    row("elapsed s", tally.elapsed_s);
    if (status) {
      row("daemon: batches", status->value("batches", json()).dump());
      row("daemon: duplicates", status->value("duplicates", json()).dump());
      row("daemon: lost", status->value("lost", json()).dump());
      row("daemon: positions", status->value("positions", json()).dump());
    }
  }
  return missing == 0 && tally.error_count() == 0 ? 0 : 1;
}

}  // namespace pdr::cli

#include "clients/pdr/load_generator.hpp"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <cmath>
#include <cstring>
#include <deque>
#include <fstream>
#include <memory>
#include <random>
#include <sstream>
#include <thread>

#include "clients/pdr/phone_stream.hpp"
#include "core/error_stats.hpp"
#include "server/client.hpp"
#include "server/net.hpp"

namespace pdr::cli {

namespace {

using namespace pdr::server;  // the Asio/Beast aliases of server/net.hpp
using Clock = std::chrono::steady_clock;
using nlohmann::json;

constexpr int kUserDigits = 5;  // phone number in the user name: at most 99999 phones

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
}

double ms_between(std::int64_t from_ns, std::int64_t to_ns) { return static_cast<double>(to_ns - from_ns) / 1e6; }

// One stream shared by several phones: its batches as wire text (with a placeholder user)
// and what the daemon emits after each.
struct Variant {
  std::vector<std::string> messages;                      // WebSocket text, or UDP datagram payload (JSON)
  std::vector<std::size_t> user_offset;                   // where the user's digits are in each message
  std::vector<std::size_t> samples;                       // per batch
  std::vector<double> ready_s;                            // per batch: its last sample, after the stream's first
  std::vector<std::vector<double>> position_t_s;          // per batch: the positions it emits (their t_s)
  std::vector<std::pair<std::size_t, double>> positions;  // in order: (batch, t_s)
};

struct Totals {
  std::atomic<std::size_t> connected{0}, connect_failures{0}, sent{0}, replied{0}, positions_expected{0},
      positions_received{0};
};

struct Phone {
  Phone(net::io_context& io, std::size_t phone_index, const Variant& phone_variant)
      : index(phone_index), variant(phone_variant), ws(io), timer(io), sent_ns(phone_variant.messages.size()) {}

  std::size_t index;
  const Variant& variant;
  websocket::stream<beast::tcp_stream> ws;
  net::steady_timer timer;
  beast::flat_buffer in;
  std::deque<std::string> out;
  bool alive = false;
  std::size_t next_batch = 0;
  std::vector<std::atomic<std::int64_t>> sent_ns;  // 0: not sent; read by the subscriber's thread
  std::size_t sent = 0, samples_sent = 0, acked = 0, samples_acked = 0, duplicates = 0, errors = 0;
  bool disconnected = false;
};

// An io_context and its thread; the phones on it are touched by that thread only.
struct Worker {
  net::io_context io{1};
  std::optional<net::ip::udp::socket> udp_socket;
  std::vector<double> ack_ms, timer_lag_ms;
  std::thread thread;
};

class Generator {
 public:
  Generator(const std::vector<Recording>& recordings, const LoadOptions& o) : o_(o) {
    if (o.phones == 0 || o.phones >= 100000) throw std::invalid_argument("phones must be 1 to 99999");
    std::mt19937 random(std::random_device{}());
    prefix_ = "ld" + std::to_string(random() % 900000 + 100000);  // fresh users: nothing restored
    prepare(recordings);
    const unsigned threads = std::max(1u, o.threads);
    for (unsigned i = 0; i < threads; ++i) workers_.push_back(std::make_unique<Worker>());
    for (std::size_t i = 0; i < o.phones; ++i) {
      auto& worker = *workers_[i % threads];
      phones_.push_back(std::make_unique<Phone>(worker.io, i, variants_[i % variants_.size()]));
    }
    received_.assign(o.phones, 0);
  }

  LoadReport run();

 private:
  std::string user(std::size_t i) const {
    std::string digits = std::to_string(i);
    return prefix_ + "-" + std::string(kUserDigits - digits.size(), '0') + digits;
  }
  void prepare(const std::vector<Recording>& recordings);
  void connect(Phone& p, const tcp::resolver::results_type& endpoints);
  void read_replies(Phone& p, Worker& w);
  void on_reply(Phone& p, Worker& w, std::string_view text);
  void schedule(Phone& p, Worker& w);
  void send(Phone& p, Worker& w);
  void write_next(Phone& p);
  void subscribe(const tcp::resolver::results_type& endpoints);
  void read_events();
  void on_message(std::string_view text);
  void on_event(const protocol::PushEvent& event, std::int64_t received_ns);
  std::string metrics() const;

  const LoadOptions& o_;
  std::string prefix_;
  std::vector<Variant> variants_;
  std::vector<std::unique_ptr<Worker>> workers_;
  std::vector<std::unique_ptr<Phone>> phones_;
  Totals totals_;
  std::atomic<bool> stopping_{false};
  Clock::time_point start_;
  // The subscriber lives on worker 0.
  std::optional<websocket::stream<beast::tcp_stream>> dashboard_;
  beast::flat_buffer dashboard_in_;
  std::atomic<bool> dashboard_ready_{false}, dashboard_failed_{false};
  std::vector<std::size_t> received_;  // per phone: index of the next expected position
  std::vector<double> latency_ms_;
  std::size_t unexpected_ = 0, unreadable_events_ = 0;
  std::string subscriber_error_;  // why the subscriber's connection ended early, if it did
};

void Generator::prepare(const std::vector<Recording>& recordings) {
  if (recordings.empty()) throw std::invalid_argument("no recording");
  std::vector<std::vector<RawSample>> streams;
  for (const auto& r : recordings) {
    streams.push_back(resample_imu(r, o_.rate_hz));
    if (streams.back().size() < 2) throw std::invalid_argument(r.name + ": too short to load-test with");
  }
  const std::size_t count = std::min(o_.phones, std::max<std::size_t>(1, o_.variants));
  const std::string placeholder = user(0);
  const std::string user_key = "\"user\":\"" + placeholder + "\"";
  for (std::size_t v = 0; v < count; ++v) {
    const auto& stream = streams[v % streams.size()];
    // Variants of one recording start evenly spread over it (golden-ratio steps).
    const double fraction = std::fmod(static_cast<double>(v / streams.size()) * 0.6180339887, 1.0);
    const auto start = static_cast<std::size_t>(fraction * static_cast<double>(stream.size() - 1));
    const auto samples = looped_stream(stream, start, o_.duration_s + 2 * o_.batch_s, 1 / o_.rate_hz);
    auto batches = make_batches(samples, o_.batch_s, placeholder, "load-phone", "load");
    Variant variant;
    const auto emitted = positions_per_batch(o_.settings, batches);
    for (std::size_t k = 0; k < batches.size(); ++k) {
      batches[k].token = o_.udp ? o_.token : "";
      std::string text = protocol::serialize_batch(batches[k]);
      const auto at = text.find(user_key);
      if (at == std::string::npos) throw std::logic_error("serialize_batch: user not found");
      variant.user_offset.push_back(at + user_key.size() - 1 - kUserDigits);
      variant.messages.push_back(std::move(text));
      variant.samples.push_back(batches[k].samples.size());
      variant.ready_s.push_back(batches[k].samples.back().t_s - samples.front().t_s);
      std::vector<double> t;
      for (const auto& p : emitted[k]) {
        t.push_back(p.t_s);
        variant.positions.emplace_back(k, p.t_s);
      }
      variant.position_t_s.push_back(std::move(t));
    }
    variants_.push_back(std::move(variant));
  }
}

void Generator::connect(Phone& p, const tcp::resolver::results_type& endpoints) {
  beast::get_lowest_layer(p.ws).async_connect(endpoints, [this, &p](beast::error_code ec, const tcp::endpoint&) {
    if (ec) {
      ++totals_.connect_failures;
      return;
    }
    send_small_messages_at_once(beast::get_lowest_layer(p.ws).socket(), ec);
    const std::string target = o_.token.empty() ? "/v1/ingest" : "/v1/ingest?token=" + o_.token;
    p.ws.async_handshake(o_.host + ":" + std::to_string(o_.port), target, [this, &p](beast::error_code handshake_ec) {
      if (handshake_ec) {
        ++totals_.connect_failures;
        return;
      }
      beast::get_lowest_layer(p.ws).expires_never();
      p.ws.text(true);
      p.alive = true;
      ++totals_.connected;
    });
  });
}

void Generator::read_replies(Phone& p, Worker& w) {
  p.ws.async_read(p.in, [this, &p, &w](beast::error_code ec, std::size_t) {
    if (ec) {
      p.alive = false;
      p.disconnected = !stopping_;
      return;
    }
    on_reply(p, w, std::string_view(static_cast<const char*>(p.in.cdata().data()), p.in.size()));
    p.in.consume(p.in.size());
    read_replies(p, w);
  });
}

void Generator::on_reply(Phone& p, Worker& w, std::string_view text) {
  ++totals_.replied;
  const auto reply = protocol::parse_reply(text);
  if (!reply || !reply.value->ack) {
    ++p.errors;
    return;
  }
  const auto seq = reply.value->ack->seq;
  ++p.acked;
  if (reply.value->ack->duplicate) ++p.duplicates;
  if (seq < p.sent_ns.size()) {
    p.samples_acked += p.variant.samples[seq];
    if (const auto sent = p.sent_ns[seq].load(std::memory_order_relaxed))
      w.ack_ms.push_back(ms_between(sent, now_ns()));
  }
}

void Generator::schedule(Phone& p, Worker& w) {
  if (p.next_batch >= p.variant.messages.size()) return;
  // Phones start spread evenly over start_spread_s, as phones that connect at unrelated moments do.
  const double phase_s = o_.start_spread_s * static_cast<double>(p.index) / static_cast<double>(o_.phones);
  const double at_s = phase_s + p.variant.ready_s[p.next_batch];
  if (at_s > o_.duration_s) return;
  const auto due = start_ + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(at_s));
  p.timer.expires_at(due);
  p.timer.async_wait([this, &p, &w, due](beast::error_code ec) {
    if (ec || stopping_) return;
    w.timer_lag_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - due).count());
    send(p, w);
    schedule(p, w);
  });
}

void Generator::send(Phone& p, Worker& w) {
  const std::size_t k = p.next_batch++;
  std::string text = p.variant.messages[k];
  const std::string digits = user(p.index).substr(prefix_.size() + 1);
  text.replace(p.variant.user_offset[k], kUserDigits, digits);
  p.sent_ns[k].store(now_ns(), std::memory_order_relaxed);
  totals_.positions_expected += p.variant.position_t_s[k].size();
  ++totals_.sent;
  ++p.sent;
  p.samples_sent += p.variant.samples[k];
  if (o_.udp) {
    std::string datagram(protocol::kDatagramHeaderBytes, '\0');
    datagram += text;
    const auto payload = std::as_bytes(std::span(datagram)).subspan(protocol::kDatagramHeaderBytes);
    const std::uint32_t crc = protocol::crc32(payload);
    std::memcpy(datagram.data(), protocol::kDatagramMagic, sizeof protocol::kDatagramMagic);
    for (std::size_t i = 0; i < 4; ++i) datagram[4 + i] = static_cast<char>((crc >> (24 - 8 * i)) & 0xFF);
    beast::error_code ec;
    w.udp_socket->send(net::buffer(datagram), 0, ec);
    if (ec) ++p.errors;
    return;
  }
  if (!p.alive) return;
  p.out.push_back(std::move(text));
  if (p.out.size() == 1) write_next(p);
}

void Generator::write_next(Phone& p) {
  p.ws.async_write(net::buffer(p.out.front()), [this, &p](beast::error_code ec, std::size_t) {
    if (ec) {
      p.alive = false;
      p.disconnected = !stopping_;
      p.out.clear();
      return;
    }
    p.out.pop_front();
    if (!p.out.empty()) write_next(p);
  });
}

void Generator::subscribe(const tcp::resolver::results_type& endpoints) {
  dashboard_.emplace(workers_[0]->io);
  beast::get_lowest_layer(*dashboard_).async_connect(endpoints, [this](beast::error_code ec, const tcp::endpoint&) {
    if (ec) {
      dashboard_failed_ = true;
      return;
    }
    send_small_messages_at_once(beast::get_lowest_layer(*dashboard_).socket(), ec);
    std::string target = o_.event_arrays ? "/v1/subscribe?array=1" : "/v1/subscribe?array=0";
    if (!o_.dashboard_token.empty()) target += "&token=" + o_.dashboard_token;
    dashboard_->async_handshake(o_.host + ":" + std::to_string(o_.port), target,
                                [this](beast::error_code handshake_ec) {
                                  if (handshake_ec) {
                                    dashboard_failed_ = true;
                                    return;
                                  }
                                  beast::get_lowest_layer(*dashboard_).expires_never();
                                  dashboard_ready_ = true;
                                  read_events();
                                });
  });
}

void Generator::read_events() {
  dashboard_->async_read(dashboard_in_, [this](beast::error_code ec, std::size_t) {
    if (ec) {
      if (!stopping_) subscriber_error_ = ec.message();
      return;
    }
    on_message(std::string_view(static_cast<const char*>(dashboard_in_.cdata().data()), dashboard_in_.size()));
    dashboard_in_.consume(dashboard_in_.size());
    read_events();
  });
}

void Generator::on_message(std::string_view text) {
  const std::int64_t received_ns = now_ns();
  const auto events = protocol::parse_events(text);
  if (!events) {
    ++unreadable_events_;
    return;
  }
  for (const auto& event : *events.value) on_event(event, received_ns);
}

void Generator::on_event(const protocol::PushEvent& event, std::int64_t received_ns) {
  const auto* position = std::get_if<PositionEvent>(&event.event);
  const std::string& who = event.user;
  if (!position || who.size() != prefix_.size() + 1 + kUserDigits || who.compare(0, prefix_.size(), prefix_) != 0) {
    return;  // a mode change or notice, or someone else's user
  }
  std::size_t index = 0;
  const char* digits = who.data() + prefix_.size() + 1;
  if (std::from_chars(digits, digits + kUserDigits, index).ec != std::errc() || index >= phones_.size()) return;
  ++totals_.positions_received;
  const Phone& phone = *phones_[index];
  // Positions come in time order; a slow subscriber may miss some (replaced by newer ones),
  // so look the position up by time after the last one matched.
  const auto& expected = phone.variant.positions;
  const auto it = std::lower_bound(expected.begin() + static_cast<std::ptrdiff_t>(received_[index]), expected.end(),
                                   position->t_s, [](const auto& p, double t) { return p.second < t; });
  if (it == expected.end() || it->second != position->t_s) {
    ++unexpected_;  // not a position the offline pipeline predicted: settings differ from the daemon's
    return;
  }
  received_[index] = static_cast<std::size_t>(it - expected.begin()) + 1;
  const auto sent = phone.sent_ns[it->first].load(std::memory_order_relaxed);
  if (sent == 0) {
    ++unexpected_;
    return;
  }
  latency_ms_.push_back(ms_between(sent, received_ns));
}

std::string Generator::metrics() const {
  const auto reply = client::http_request(o_.host, o_.port, "GET", "/metrics", "", o_.dashboard_token);
  if (reply.status != 200) throw std::runtime_error("GET /metrics: HTTP " + std::to_string(reply.status));
  return reply.body;
}

std::optional<std::uint64_t> pdrd_cpu_ticks(int pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  if (!pid || !std::getline(in, line)) return std::nullopt;
  return proc_stat_cpu_ticks(line);
}

std::optional<double> pdrd_rss_mb(int pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (pid && std::getline(in, line)) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stod(line.substr(6)) / 1024;  // kB
  }
  return std::nullopt;
}

double own_cpu_s() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  const auto seconds = [](const timeval& t) { return static_cast<double>(t.tv_sec) + t.tv_usec / 1e6; };
  return seconds(usage.ru_utime) + seconds(usage.ru_stime);
}

std::optional<double> percentile_or_none(const std::vector<double>& values, double p) {
  if (values.empty()) return std::nullopt;
  return percentile(values, p);
}

// Sleeps 5 ms at a time until `until`; returns how late each sleep ended, in ms. The calling
// thread does nothing else, so the lateness is the machine's (a virtual CPU descheduled by its
// host, a wake-up from idle), not the generator's work.
std::vector<double> sleep_probe(Clock::time_point until) {
  constexpr auto kNap = std::chrono::milliseconds(5);
  std::vector<double> late_ms;
  for (auto now = Clock::now(); now + kNap <= until; now = Clock::now()) {
    std::this_thread::sleep_for(kNap);
    late_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - now - kNap).count());
  }
  std::this_thread::sleep_until(until);
  return late_ms;
}

LoadReport Generator::run() {
  net::io_context resolver_io;
  const auto endpoints = tcp::resolver(resolver_io).resolve(o_.host, std::to_string(o_.port));
  std::vector<net::executor_work_guard<net::io_context::executor_type>> guards;
  for (auto& w : workers_) {
    guards.push_back(net::make_work_guard(w->io));
    if (o_.udp) {
      const auto udp_endpoints = net::ip::udp::resolver(resolver_io).resolve(o_.host, std::to_string(o_.udp_port));
      w->udp_socket.emplace(w->io);
      w->udp_socket->connect(*udp_endpoints.begin());
    }
    w->thread = std::thread([&io = w->io] { io.run(); });
  }
  const auto stop_workers = [&] {
    guards.clear();
    for (auto& w : workers_) w->io.stop();
    for (auto& w : workers_) w->thread.join();
  };

  LoadReport report;
  std::vector<double> idle_wake_ms;
  try {
    net::post(workers_[0]->io, [&] { subscribe(endpoints); });
    if (!o_.udp) {
      for (auto& p : phones_) net::post(p->ws.get_executor(), [this, &p, &endpoints] { connect(*p, endpoints); });
    }
    const auto connect_deadline = Clock::now() + std::chrono::seconds(30);
    while (Clock::now() < connect_deadline &&
           (!(dashboard_ready_ || dashboard_failed_) ||
            (!o_.udp && totals_.connected + totals_.connect_failures < phones_.size()))) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    if (!dashboard_ready_) throw std::runtime_error("the dashboard subscriber could not connect");
    if (!o_.udp && totals_.connected == 0) throw std::runtime_error("no phone could connect");

    const auto metrics_before = parse_prometheus(metrics());
    const auto cpu_before = pdrd_cpu_ticks(o_.pid);
    const double own_before = own_cpu_s();
    start_ = Clock::now() + std::chrono::milliseconds(50);
    for (std::size_t i = 0; i < phones_.size(); ++i) {
      Phone& p = *phones_[i];
      Worker& w = *workers_[i % workers_.size()];
      net::post(w.io, [this, &p, &w] {
        if (p.alive) read_replies(p, w);
        if (p.alive || o_.udp) schedule(p, w);
      });
    }
    idle_wake_ms =
        sleep_probe(start_ + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o_.duration_s)));
    const auto cpu_after = pdrd_cpu_ticks(o_.pid);
    const double own_after = own_cpu_s();
    report.pdrd_rss_mb = pdrd_rss_mb(o_.pid);
    const auto grace_end =
        Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o_.grace_s));
    while (Clock::now() < grace_end &&
           ((!o_.udp && totals_.replied < totals_.sent) || totals_.positions_received < totals_.positions_expected)) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    const auto metrics_after = parse_prometheus(metrics());
    stopping_ = true;

    report.duration_s = o_.duration_s;
    const double wall_s = o_.duration_s;
    if (cpu_before && cpu_after) {
      report.pdrd_cpu_pct =
          100.0 * static_cast<double>(*cpu_after - *cpu_before) / static_cast<double>(sysconf(_SC_CLK_TCK)) / wall_s;
    }
    report.own_cpu_pct = 100.0 * (own_after - own_before) / wall_s;
    const auto delta = [&](const std::string& series) {
      const auto a = metrics_after.find(series);
      const auto b = metrics_before.find(series);
      return (a == metrics_after.end() ? 0.0 : a->second) - (b == metrics_before.end() ? 0.0 : b->second);
    };
    report.daemon_samples_in = delta("pdrd_samples_in_total");
    report.daemon_batches_in =
        delta(std::string("pdrd_batches_in_total{transport=\"") + (o_.udp ? "udp" : "websocket") + "\"}");
    report.daemon_pushed = delta("pdrd_events_pushed_total");
    for (const auto& [series, value] : metrics_after) {
      const std::string head = "pdrd_drops_total{reason=\"";
      if (series.rfind(head, 0) != 0) continue;
      if (const double d = delta(series); d != 0)
        report.daemon_drops[series.substr(head.size(), series.size() - head.size() - 2)] = d;
    }
  } catch (...) {
    stop_workers();
    throw;
  }
  stop_workers();

  report.phones = phones_.size();
  report.connected = o_.udp ? phones_.size() : totals_.connected.load();
  report.connect_failures = totals_.connect_failures;
  std::vector<double> ack_ms, lag_ms;
  for (const auto& w : workers_) {
    ack_ms.insert(ack_ms.end(), w->ack_ms.begin(), w->ack_ms.end());
    lag_ms.insert(lag_ms.end(), w->timer_lag_ms.begin(), w->timer_lag_ms.end());
  }
  for (const auto& p : phones_) {
    report.batches_sent += p->sent;
    report.samples_sent += p->samples_sent;
    report.acked += p->acked;
    report.samples_acked += p->samples_acked;
    report.duplicates += p->duplicates;
    report.ack_errors += p->errors;
    report.disconnects += p->disconnected ? 1 : 0;
  }
  if (!o_.udp)
    report.missing_acks = report.batches_sent - std::min(report.batches_sent, report.acked + report.ack_errors);
  report.positions_expected = totals_.positions_expected;
  report.positions_received = totals_.positions_received;
  report.positions_unexpected = unexpected_;
  report.unreadable_events = unreadable_events_;
  report.subscriber_error = subscriber_error_;
  report.latency_ms_p50 = percentile_or_none(latency_ms_, 50);
  report.latency_ms_p99 = percentile_or_none(latency_ms_, 99);
  report.latency_ms_p999 = percentile_or_none(latency_ms_, 99.9);
  report.ack_ms_p50 = percentile_or_none(ack_ms, 50);
  report.ack_ms_p99 = percentile_or_none(ack_ms, 99);
  report.timer_lag_ms_p99 = percentile_or_none(lag_ms, 99).value_or(0);
  report.idle_wake_ms_p99 = percentile_or_none(idle_wake_ms, 99);
  report.idle_wake_ms_p999 = percentile_or_none(idle_wake_ms, 99.9);
  return report;
}

}  // namespace

std::vector<RawSample> looped_stream(std::span<const RawSample> samples, std::size_t start, double duration_s,
                                     double period_s) {
  std::vector<RawSample> out;
  if (samples.empty() || start >= samples.size()) return out;
  const double lap_s = samples.back().t_s - samples.front().t_s + period_s;
  const double end_s = samples[start].t_s + duration_s;
  for (double shift = 0;; shift += lap_s) {
    for (std::size_t i = out.empty() ? start : 0; i < samples.size(); ++i) {
      RawSample s = samples[i];
      s.t_s += shift;
      if (s.t_s > end_s) return out;
      out.push_back(s);
    }
  }
}

std::map<std::string, double> parse_prometheus(std::string_view text) {
  std::map<std::string, double> out;
  std::istringstream in{std::string(text)};
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    const auto space = line.rfind(' ');
    if (space == std::string::npos || space == 0) continue;
    double value = 0;
    const char* end = line.data() + line.size();
    if (std::from_chars(line.data() + space + 1, end, value).ptr != end) continue;
    out[line.substr(0, space)] = value;
  }
  return out;
}

std::optional<std::uint64_t> proc_stat_cpu_ticks(std::string_view stat) {
  // "pid (comm) state ppid ..." where comm may hold spaces and parentheses: fields count from
  // the last ')'. utime and stime are fields 14 and 15, i.e. the 12th and 13th after it.
  const auto close = stat.rfind(')');
  if (close == std::string_view::npos) return std::nullopt;
  std::istringstream in{std::string(stat.substr(close + 1))};
  std::string field;
  std::uint64_t ticks = 0;
  for (int i = 1; i <= 13; ++i) {
    if (!(in >> field)) return std::nullopt;
    if (i >= 12) {
      std::uint64_t v = 0;
      if (std::from_chars(field.data(), field.data() + field.size(), v).ptr != field.data() + field.size()) {
        return std::nullopt;
      }
      ticks += v;
    }
  }
  return ticks;
}

double LoadReport::samples_per_s() const {
  if (duration_s <= 0) return 0;
  return (connected > 0 && acked > 0 ? static_cast<double>(samples_acked) : daemon_samples_in) / duration_s;
}

double LoadReport::dropped() const {
  double n = static_cast<double>(ack_errors + missing_acks + connect_failures + disconnects) +
             static_cast<double>(positions_expected - std::min(positions_expected, positions_received));
  for (const auto& [reason, count] : daemon_drops) n += count;
  return n;
}

json LoadReport::to_json() const {
  const auto opt = [](const std::optional<double>& v) { return v ? json(std::round(*v * 100) / 100) : json(); };
  return json{{"phones", phones},
              {"connected", connected},
              {"connect_failures", connect_failures},
              {"disconnects", disconnects},
              {"duration_s", duration_s},
              {"batches_sent", batches_sent},
              {"samples_sent", samples_sent},
              {"acked", acked},
              {"duplicates", duplicates},
              {"ack_errors", ack_errors},
              {"missing_acks", missing_acks},
              {"samples_per_s", std::round(samples_per_s())},
              {"positions_expected", positions_expected},
              {"positions_received", positions_received},
              {"positions_unexpected", positions_unexpected},
              {"unreadable_events", unreadable_events},
              {"subscriber_error", subscriber_error},
              {"positions_per_s", std::round(positions_per_s() * 10) / 10},
              {"latency_ms_p50", opt(latency_ms_p50)},
              {"latency_ms_p99", opt(latency_ms_p99)},
              {"latency_ms_p999", opt(latency_ms_p999)},
              {"ack_ms_p50", opt(ack_ms_p50)},
              {"ack_ms_p99", opt(ack_ms_p99)},
              {"timer_lag_ms_p99", opt(timer_lag_ms_p99)},
              {"idle_wake_ms_p99", opt(idle_wake_ms_p99)},
              {"idle_wake_ms_p999", opt(idle_wake_ms_p999)},
              {"daemon_samples_in", daemon_samples_in},
              {"daemon_batches_in", daemon_batches_in},
              {"daemon_pushed", daemon_pushed},
              {"daemon_drops", daemon_drops},
              {"dropped", std::llround(dropped())},
              {"pdrd_cpu_pct", opt(pdrd_cpu_pct)},
              {"pdrd_rss_mb", opt(pdrd_rss_mb)},
              {"own_cpu_pct", std::round(own_cpu_pct * 10) / 10}};
}

LoadReport run_load(const std::vector<Recording>& recordings, const LoadOptions& options) {
  return Generator(recordings, options).run();
}

}  // namespace pdr::cli

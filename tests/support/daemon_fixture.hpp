#pragma once
// The real pdrd binary as a test fixture (shared by the daemon integration tests and the
// dashboard's browser test): a child process on ephemeral ports in its own data directory,
// and a phone that streams batches to it over WebSocket.
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "protocol/wire_messages.hpp"
#include "server/client.hpp"

extern char** environ;

namespace pdr::test {

using namespace std::chrono_literals;

inline constexpr const char* kHost = "127.0.0.1";
inline constexpr const char* kPhoneToken = "phone-secret";
inline constexpr const char* kDashboardToken = "dash-secret";
inline constexpr const char* kAdminToken = "admin-secret";
inline constexpr double kBatchPeriodS = 0.5;  // a phone sending twice a second

// The real daemon as a child process, on ephemeral ports, in its own data directory.
class Daemon {
 public:
  /// `extra_args` are more pdrd flags ("--mode-model=FILE").
  explicit Daemon(std::filesystem::path data_dir, std::vector<std::string> extra_args = {})
      : data_dir_(std::move(data_dir)), extra_args_(std::move(extra_args)) {
    start();
  }
  ~Daemon() { kill_now(SIGKILL); }
  Daemon(const Daemon&) = delete;
  Daemon& operator=(const Daemon&) = delete;

  void start() {
    const char* binary = std::getenv("PDRD");
    if (!binary || !*binary) binary = PDRD_BINARY;
    const std::string port_file = (data_dir_ / "ports").string();
    std::filesystem::remove(port_file);
    std::vector<std::string> args{binary,
                                  "--port=0",
                                  "--udp-port=0",
                                  "--port-file=" + port_file,
                                  "--data-dir=" + (data_dir_ / "db").string(),
                                  std::string("--phone-tokens=") + kPhoneToken,
                                  std::string("--dashboard-tokens=") + kDashboardToken,
                                  std::string("--admin-token=") + kAdminToken,
                                  "--commit-interval-ms=5",
                                  "--snapshot-interval-s=0.2",
                                  "--threads=2",
                                  "--log-level=warn"};
    args.insert(args.end(), extra_args_.begin(), extra_args_.end());
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    if (posix_spawn(&pid_, binary, nullptr, nullptr, argv.data(), environ) != 0) {
      throw std::runtime_error(std::string("cannot start ") + binary);
    }
    const auto deadline = std::chrono::steady_clock::now() + 20s;
    while (std::chrono::steady_clock::now() < deadline) {
      std::ifstream in(port_file);
      std::string http, udp;
      if (in >> http >> udp) {
        http_port = static_cast<std::uint16_t>(std::stoi(http.substr(5)));
        udp_port = static_cast<std::uint16_t>(std::stoi(udp.substr(4)));
        return;
      }
      int status = 0;
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        throw std::runtime_error("pdrd exited at start");
      }
      std::this_thread::sleep_for(20ms);
    }
    throw std::runtime_error("pdrd did not write its port file within 20 s");
  }

  /// Sends `signal` and returns at once (kill_now waits for the exit).
  void send_signal(int signal) const {
    if (pid_ > 0) ::kill(pid_, signal);
  }

  /// Sends `signal` and waits (at most 10 s) for the exit; returns the wait status.
  int kill_now(int signal) {
    if (pid_ <= 0) return 0;
    ::kill(pid_, signal);
    int status = 0;
    for (int i = 0; i < 1000 && waitpid(pid_, &status, WNOHANG) == 0; ++i) std::this_thread::sleep_for(10ms);
    if (waitpid(pid_, &status, WNOHANG) == 0) {
      ::kill(pid_, SIGKILL);
      waitpid(pid_, &status, 0);
    }
    pid_ = -1;
    return status;
  }

  pdr::client::HttpReply get(const std::string& target) const {
    return pdr::client::http_request(kHost, http_port, "GET", target, "", kDashboardToken);
  }
  nlohmann::json get_json(const std::string& target) const {
    const auto r = get(target);
    if (r.status != 200) throw std::runtime_error("GET " + target + ": " + std::to_string(r.status) + " " + r.body);
    return nlohmann::json::parse(r.body);
  }

  std::uint16_t http_port = 0;
  std::uint16_t udp_port = 0;

 private:
  std::filesystem::path data_dir_;
  std::vector<std::string> extra_args_;
  pid_t pid_ = -1;
};

// Every position stored for `user`, as GET /v1/users/{id}/track gives them.
inline std::vector<nlohmann::json> stored_track(const Daemon& d, const std::string& user) {
  return d.get_json("/v1/users/" + user + "/track").at("points").get<std::vector<nlohmann::json>>();
}

// The value of the /metrics line that starts with `line_start` (name and labels).
inline std::uint64_t metric(const Daemon& d, const std::string& line_start) {
  const std::string text = d.get("/metrics").body;
  const auto at = text.find("\n" + line_start + " ");
  if (at == std::string::npos) throw std::runtime_error("no metric " + line_start);
  return std::stoull(text.substr(at + line_start.size() + 2));
}

inline std::filesystem::path fresh_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / (name + "-" + std::to_string(std::random_device{}()));
  std::filesystem::create_directories(dir);
  return dir;
}

// Someone walking with the phone in front at two steps a second, for `seconds`, from `t0_s`.
inline std::vector<RawSample> walk(double seconds, double t0_s = 10) {
  std::vector<RawSample> samples;
  for (int k = 0; k < static_cast<int>(seconds * 100); ++k) {
    const double t = t0_s + k * 0.01;
    const double bounce = 2.5 * std::sin(2 * std::numbers::pi * 2 * t);
    samples.push_back({SensorType::Accelerometer, t, {0.3 * bounce, 0.2, 9.81 + bounce}});
    samples.push_back({SensorType::Gyroscope, t + 0.002, {0.01, 0.0, 0.02 * std::sin(0.5 * t)}});
    samples.push_back({SensorType::Magnetometer, t + 0.004, {20.0, 5.0, -40.0}});
  }
  return samples;
}

inline std::vector<protocol::IngestBatch> make_batches(const std::string& user, const std::vector<RawSample>& samples,
                                                       const std::string& session = "walk-1") {
  std::vector<protocol::IngestBatch> out;
  for (const auto& chunk : protocol::split_by_time(samples, kBatchPeriodS)) {
    out.push_back({user, "test-phone", session, out.size(), "", {chunk.begin(), chunk.end()}});
  }
  return out;
}

// Exact: doubles survive JSON unchanged, and the daemon runs the same pipeline on the same
// samples in the same order.
inline void expect_same_positions(const std::vector<PositionEvent>& got, const std::vector<PositionEvent>& want,
                                  const std::string& who) {
  ASSERT_EQ(got.size(), want.size()) << who;
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].t_s, want[i].t_s) << who << " #" << i;
    EXPECT_EQ(got[i].east_m, want[i].east_m) << who << " #" << i;
    EXPECT_EQ(got[i].north_m, want[i].north_m) << who << " #" << i;
    EXPECT_EQ(got[i].heading_deg, want[i].heading_deg) << who << " #" << i;
    EXPECT_EQ(got[i].length_m, want[i].length_m) << who << " #" << i;
    EXPECT_EQ(got[i].mode, want[i].mode) << who << " #" << i;
  }
}

// A phone on WebSocket, stop-and-wait: each batch's ack before the next.
class Phone {
 public:
  explicit Phone(const Daemon& d, const std::string& token = kPhoneToken)
      : ws_(kHost, d.http_port, "/v1/ingest?token=" + token) {}

  protocol::Reply send(const std::string& text) {
    ws_.send(text);
    const auto reply = ws_.receive(10s);
    if (!reply) throw std::runtime_error("no reply within 10 s");
    auto parsed = protocol::parse_reply(*reply);
    if (!parsed) throw std::runtime_error("bad reply: " + *reply);
    return *parsed.value;
  }
  protocol::Ack send(const protocol::IngestBatch& b) {
    const auto reply = send(protocol::serialize_batch(b));
    if (!reply.ack) throw std::runtime_error("batch " + std::to_string(b.seq) + " rejected: " + reply.error_code);
    if (reply.ack->seq != b.seq) throw std::runtime_error("ack for the wrong batch");
    return *reply.ack;
  }

 private:
  pdr::client::WebSocketClient ws_;
};

}  // namespace pdr::test

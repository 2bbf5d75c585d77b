// The real pdrd publishing to a real Mosquitto broker (Debian's `mosquitto`, started by the
// test on a free loopback port): each position, retained, on the user's topic, as OwnTracks'
// location JSON; a broker that is down is counted, not waited for, and reached once it is up
// (at start or after a restart); deleting a user clears the retained position.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <mosquitto.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <condition_variable>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>

#include "tests/support/daemon_fixture.hpp"

using namespace std::chrono_literals;
using namespace pdr::test;
using nlohmann::json;

namespace {

// A loopback port nobody listens on now.
std::uint16_t free_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t length = sizeof a;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &length) != 0) {
    throw std::runtime_error("no free port");
  }
  ::close(fd);
  return ntohs(a.sin_port);
}

// Debian's broker as a child process, on loopback only.
class Broker {
 public:
  explicit Broker(std::uint16_t port) : port_(port) { start(); }
  ~Broker() { stop(); }
  void start() {
    const std::string port = std::to_string(port_);
    std::vector<std::string> args{"mosquitto", "-p", port};
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t quiet;  // the broker's log would fill the test's output
    posix_spawn_file_actions_init(&quiet);
    posix_spawn_file_actions_addopen(&quiet, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&quiet, 2, "/dev/null", O_WRONLY, 0);
    const int spawned = posix_spawnp(&pid_, "mosquitto", &quiet, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&quiet);
    if (spawned != 0) throw std::runtime_error("cannot start mosquitto (deploy/install-deps.sh installs it)");
    for (int i = 0; i < 500; ++i) {  // until it accepts connections
      const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
      sockaddr_in a{};
      a.sin_family = AF_INET;
      a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
      a.sin_port = htons(port_);
      const bool up = ::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
      ::close(fd);
      if (up) return;
      std::this_thread::sleep_for(10ms);
    }
    throw std::runtime_error("mosquitto did not listen within 5 s");
  }
  // SIGTERM, then SIGKILL: mosquitto now and then takes a SIGTERM that comes just after it
  // starts listening and goes on serving, which would hang the test for good.
  void stop() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGTERM);
    for (int i = 0; i < 300 && waitpid(pid_, nullptr, WNOHANG) == 0; ++i) std::this_thread::sleep_for(10ms);
    if (waitpid(pid_, nullptr, WNOHANG) == 0) {
      ::kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
    pid_ = -1;
  }
  std::string url() const { return "mqtt://127.0.0.1:" + std::to_string(port_); }
  std::uint16_t port() const { return port_; }

 private:
  std::uint16_t port_;
  pid_t pid_ = -1;
};

// A subscriber at the broker: what arrives on `filter`, retained messages first.
class Listener {
 public:
  Listener(std::uint16_t port, const std::string& filter) {
    mosquitto_lib_init();
    client_ = mosquitto_new(nullptr, true, this);
    mosquitto_message_callback_set(client_, [](mosquitto*, void* self, const mosquitto_message* m) {
      auto& l = *static_cast<Listener*>(self);
      std::lock_guard lock(l.mutex_);
      l.messages_.push_back({m->topic, std::string(static_cast<const char*>(m->payload), m->payloadlen)});
      l.arrived_.notify_all();
    });
    if (mosquitto_connect(client_, "127.0.0.1", port, 30) != MOSQ_ERR_SUCCESS) throw std::runtime_error("connect");
    mosquitto_subscribe(client_, nullptr, filter.c_str(), 0);
    mosquitto_loop_start(client_);
  }
  ~Listener() {
    mosquitto_disconnect(client_);
    mosquitto_loop_stop(client_, false);
    mosquitto_destroy(client_);
  }
  /// The next message (topic, payload), or nullopt after `timeout`.
  std::optional<std::pair<std::string, std::string>> next(std::chrono::milliseconds timeout) {
    std::unique_lock lock(mutex_);
    if (!arrived_.wait_for(lock, timeout, [this] { return taken_ < messages_.size(); })) return std::nullopt;
    return messages_[taken_++];
  }

 private:
  mosquitto* client_;
  std::mutex mutex_;
  std::condition_variable arrived_;
  std::vector<std::pair<std::string, std::string>> messages_;
  std::size_t taken_ = 0;
};

bool wait_for(const std::function<bool()>& done, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(20ms);
  }
  return true;
}

void stream(const Daemon& daemon, const std::string& user, double t0_s) {
  Phone phone(daemon);
  for (const auto& b : make_batches(user, walk(20, t0_s), "walk-" + std::to_string(static_cast<int>(t0_s)))) {
    phone.send(b);
  }
}

}  // namespace

TEST(ServerMqttTest, EachPositionIsPublishedRetainedAsAnOwnTracksLocation) {
  Broker broker(free_port());
  const auto dir = fresh_dir("pdrd-mqtt");
  Daemon daemon(dir, {"--mqtt-url=" + broker.url(), "--geo-origin=48.8566,2.3522"});
  ASSERT_TRUE(wait_for([&] { return metric(daemon, "pdrd_mqtt_connected") == 1; }, 10s));

  Listener live(broker.port(), "pdrd/#");
  const auto before = std::chrono::system_clock::now();
  stream(daemon, "tess", 10);
  const auto track = stored_track(daemon, "tess");
  ASSERT_GE(track.size(), 10u);
  ASSERT_TRUE(wait_for([&] { return metric(daemon, "pdrd_mqtt_published_total") == track.size(); }, 5s));
  std::size_t received = 0;
  while (const auto m = live.next(2s)) {
    EXPECT_EQ(m->first, "pdrd/tess");
    ++received;
  }
  EXPECT_EQ(received, track.size());

  // A reader that comes later (Home Assistant after a restart) gets the last position.
  Listener later(broker.port(), "pdrd/+");
  const auto retained = later.next(5s);
  ASSERT_TRUE(retained);
  EXPECT_EQ(retained->first, "pdrd/tess");
  const json last = json::parse(retained->second);
  EXPECT_EQ(last.at("_type"), "location");
  EXPECT_EQ(last.at("tid"), "te");
  EXPECT_EQ(last.at("user"), "tess");
  EXPECT_EQ(last.at("t_s"), track.back().at("t_s"));
  EXPECT_EQ(last.at("east_m"), track.back().at("east_m"));
  EXPECT_EQ(last.at("north_m"), track.back().at("north_m"));
  EXPECT_NEAR(last.at("lat").get<double>(), 48.8566 + last.at("north_m").get<double>() / 111'250, 1e-5);
  EXPECT_NEAR(last.at("lon").get<double>(), 2.3522, 0.01);
  EXPECT_GE(last.at("acc").get<int>(), 1);
  const auto tst = std::chrono::system_clock::time_point(std::chrono::seconds(last.at("tst").get<std::int64_t>()));
  EXPECT_GE(tst, std::chrono::time_point_cast<std::chrono::seconds>(before));
  EXPECT_LE(tst, std::chrono::system_clock::now());

  // Deleting the user clears the retained position.
  const auto deleted = pdr::client::http_request(kHost, daemon.http_port, "DELETE", "/v1/users/tess", "", kAdminToken);
  ASSERT_EQ(deleted.status, 200) << deleted.body;
  ASSERT_TRUE(wait_for([&] { return metric(daemon, "pdrd_mqtt_published_total") == track.size() + 1; }, 5s));
  // pdrd counts the clearing message once the client library has it; the broker applies it a
  // moment later (under a sanitizer, on a loaded machine, after a reader may have subscribed),
  // so readers are asked again until one gets nothing.
  EXPECT_TRUE(wait_for([&] { return !Listener(broker.port(), "pdrd/+").next(1s); }, 10s))
      << "a retained position is left after DELETE";
}

TEST(ServerMqttTest, ABrokerThatIsDownIsCountedAndReachedOnceItIsUp) {
  Broker broker(free_port());
  broker.stop();
  const auto dir = fresh_dir("pdrd-mqtt-down");
  Daemon daemon(dir, {"--mqtt-url=" + broker.url()});

  // Phones are acknowledged and tracks stored while the broker is down.
  stream(daemon, "uma", 10);
  const auto offline = metric(daemon, "pdrd_mqtt_unsent_total{reason=\"offline\"}");
  EXPECT_EQ(offline, stored_track(daemon, "uma").size());
  EXPECT_GT(offline, 0u);
  EXPECT_EQ(metric(daemon, "pdrd_mqtt_connected"), 0u);

  broker.start();
  ASSERT_TRUE(wait_for([&] { return metric(daemon, "pdrd_mqtt_connected") == 1; }, 40s)) << "never reconnected";
  Listener live(broker.port(), "pdrd/uma");
  stream(daemon, "uma", 100);
  const auto m = live.next(5s);
  ASSERT_TRUE(m);
  // Without a geo-origin, a position relative to the start has no latitude or longitude.
  const json position = json::parse(m->second);
  EXPECT_EQ(position.at("_type"), "location");
  EXPECT_FALSE(position.contains("lat"));
  EXPECT_TRUE(position.contains("east_m"));

  // A broker that restarts is reconnected to.
  broker.stop();
  ASSERT_TRUE(wait_for([&] { return metric(daemon, "pdrd_mqtt_connected") == 0; }, 10s));
  broker.start();
  ASSERT_TRUE(wait_for([&] { return metric(daemon, "pdrd_mqtt_connected") == 1; }, 40s)) << "never reconnected";
}

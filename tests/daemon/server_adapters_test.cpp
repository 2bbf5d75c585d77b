// End-to-end tests of the phone-app adapters in the real pdrd: a test client speaks each
// app's protocol (Sensor Logger's HTTP push, HyperIMU's CSV over TCP, SensorServer's
// WebSocket server, which pdrd connects to), streams one recording, and the stored
// positions must equal the in-process Pipeline's on the same samples, exactly: the samples
// the pipeline gets are the app's times converted as the adapters' DeviceClock does
// (integer ns or ms from the first reading, divided once), in interleave_samples' order.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <thread>

#include "clients/io/datasets.hpp"
#include "clients/io/load_recording.hpp"
#include "core/recording_replay.hpp"
#include "protocol/sensor_logger.hpp"
#include "protocol/sensor_server.hpp"
#include "server/config.hpp"
#include "server/net.hpp"
#include "tests/support/daemon_fixture.hpp"

using nlohmann::json;
using pdr::RawSample;
using pdr::SensorType;
using namespace pdr::test;

namespace {

constexpr std::int64_t kUtcBaseNs = 1'765'000'000'000'000'000;  // Dec 2025, as Sensor Logger's clock
constexpr std::int64_t kBootBaseNs = 86'400'000'000'000;        // a phone up for a day (SensorServer)

std::int64_t ns_of(double t_s) { return std::llround(t_s * 1e9); }

// The pipeline's input for samples whose app times are `time_ns` (first reading = origin).
std::vector<RawSample> as_the_adapter_converts(std::vector<RawSample> samples, const std::vector<std::int64_t>& time_ns,
                                               std::int64_t origin_ns) {
  for (std::size_t i = 0; i < samples.size(); ++i) samples[i].t_s = static_cast<double>(time_ns[i] - origin_ns) / 1e9;
  std::stable_sort(samples.begin(), samples.end(), [](const RawSample& a, const RawSample& b) {
    return a.t_s < b.t_s || (a.t_s == b.t_s && a.sensor < b.sensor);
  });
  return samples;
}

std::vector<pdr::PositionEvent> reference_positions(const std::vector<RawSample>& samples) {
  pdr::Pipeline pipeline;
  std::vector<pdr::PipelineEvent> events;
  for (const auto& s : samples) pipeline.push(s);
  pipeline.poll(events);
  std::vector<pdr::PositionEvent> out;
  for (const auto& e : events) {
    if (const auto* p = std::get_if<pdr::PositionEvent>(&e)) out.push_back(*p);
  }
  return out;
}

// Waits (at most 20 s) until the user's samples_in stops growing at `at_least` or more.
json wait_for_samples(const Daemon& d, const std::string& user, std::uint64_t at_least) {
  json status;
  std::uint64_t last = 0;
  int stable = 0;
  for (int i = 0; i < 1000; ++i) {
    const auto r = d.get("/v1/users/" + user);
    if (r.status == 200) {
      status = json::parse(r.body);
      const auto n = status.at("samples_in").get<std::uint64_t>();
      stable = n == last ? stable + 1 : 0;
      last = n;
      if (n >= at_least && stable >= 10) return status;
    }
    std::this_thread::sleep_for(20ms);
  }
  ADD_FAILURE() << user << " never settled at " << at_least << " samples: " << status.dump();
  return status;
}

std::vector<pdr::PositionEvent> stored_positions(const Daemon& d, const std::string& user) {
  std::vector<pdr::PositionEvent> out;
  std::int64_t since = 0;
  for (;;) {
    const json page = d.get_json("/v1/users/" + user + "/track?since=" + std::to_string(since));
    for (const auto& point : page.at("points")) {
      auto e = pdr::protocol::parse_event(point.dump());
      if (!e) throw std::runtime_error("bad stored event: " + point.dump());
      out.push_back(std::get<pdr::PositionEvent>(e.value->event));
    }
    if (page.at("complete").get<bool>()) return out;
    since = page.at("next_since").get<std::int64_t>();
  }
}

std::uint16_t hyperimu_port(const std::filesystem::path& dir) {
  std::ifstream in(dir / "ports");
  std::string http, udp, hyperimu;
  if (!(in >> http >> udp >> hyperimu) || hyperimu.rfind("hyperimu=", 0) != 0) {
    throw std::runtime_error("no hyperimu port in the port file");
  }
  return static_cast<std::uint16_t>(std::stoi(hyperimu.substr(9)));
}

// A port free a moment ago (HyperIMU's listener is off at 0, so the test picks one).
std::uint16_t free_tcp_port() {
  boost::asio::io_context io;
  boost::asio::ip::tcp::acceptor probe(io, {boost::asio::ip::make_address("127.0.0.1"), 0});
  return probe.local_endpoint().port();
}

// A blocking TCP connection, for HyperIMU.
class TcpClient {
 public:
  explicit TcpClient(std::uint16_t port) : fd_(::socket(AF_INET, SOCK_STREAM, 0)) {
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(port);
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (fd_ < 0 || ::connect(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
      throw std::runtime_error("cannot connect to the HyperIMU port");
    }
  }
  ~TcpClient() { close(); }
  void send(std::string_view bytes) {
    while (!bytes.empty()) {
      const auto n = ::send(fd_, bytes.data(), bytes.size(), MSG_NOSIGNAL);
      if (n <= 0) throw std::runtime_error("HyperIMU send failed");
      bytes.remove_prefix(static_cast<std::size_t>(n));
    }
  }
  void close() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }

 private:
  int fd_;
};

pdr::Recording tyrex_or_skip() {
  const auto dir = pdr::io::datasets_dir();
  if (!dir) return {};
  return pdr::io::load_recording(*dir / "tyrex-attitude/Guillaume_Nexus5_NoDist_Texting");
}

std::string number(double v) { return json(v).dump(); }

}  // namespace

// Sensor Logger: one push per second of the recording, its entries grouped by sensor (as
// the app sends them), Android names (totalacceleration, magnetometeruncalibrated, ...).
// The stream is never ended (the app just stops pushing): once the app has been silent for
// AppIngest::kIdleFlush the daemon hands over the last slice it held, so every sample
// reaches the pipeline; the positions are the reference's (but the last ones, which only
// the end of the input would release).
TEST(ServerAdaptersDatasetTest, SensorLoggerPushesGiveThePipelinesPositions) {
  const auto rec = tyrex_or_skip();
  if (rec.accelerometer.empty()) GTEST_SKIP() << "no ../shared/datasets (or $PDR_DATASETS): skipping";
  const auto samples = pdr::interleave_samples(rec);
  std::vector<std::int64_t> time_ns;
  for (const auto& s : samples) time_ns.push_back(kUtcBaseNs + ns_of(s.t_s));

  // Pushes of 1 s, entries per sensor in the stream's order.
  std::vector<std::string> pushes;
  const double t0 = samples.front().t_s;
  std::int64_t origin_ns = -1;  // the adapter's clock origin: the first reading of the first push
  for (std::size_t begin = 0, k = 0; begin < samples.size(); ++k) {
    std::size_t end = begin;
    while (end < samples.size() && samples[end].t_s < t0 + static_cast<double>(k + 1)) ++end;
    json payload = json::array();
    for (SensorType sensor :
         {SensorType::Accelerometer, SensorType::Gyroscope, SensorType::Magnetometer, SensorType::Pressure}) {
      for (std::size_t i = begin; i < end; ++i) {
        const auto& s = samples[i];
        if (s.sensor != sensor) continue;
        if (origin_ns < 0) origin_ns = time_ns[i];
        json entry = {{"time", time_ns[i]}, {"accuracy", 3}};
        switch (sensor) {
          case SensorType::Accelerometer: entry["name"] = "totalacceleration"; break;
          case SensorType::Gyroscope: entry["name"] = "gyroscope"; break;
          case SensorType::Magnetometer: entry["name"] = "magnetometeruncalibrated"; break;
          case SensorType::Pressure: entry["name"] = "barometer"; break;
        }
        entry["values"] = sensor == SensorType::Pressure
                              ? json{{"pressure", s.value.x()}, {"relativeAltitude", 0.0}}
                              : json{{"x", s.value.x()}, {"y", s.value.y()}, {"z", s.value.z()}};
        payload.push_back(std::move(entry));
      }
    }
    pushes.push_back(json{{"messageId", k},
                          {"sessionId", "3f2b9c1e-0d1a-4f7e-9a55-1c2d3e4f5a6b"},
                          {"deviceId", "ad7e4997-ac64-4072-94f4-ebfbf84118ca"},
                          {"payload", std::move(payload)}}
                         .dump());
    begin = end;
  }
  const auto want = reference_positions(as_the_adapter_converts(samples, time_ns, origin_ns));

  const auto dir = fresh_dir("pdrd-sensorlogger");
  Daemon daemon(dir, {"--device-users=ad7e4997-ac64-4072-94f4-ebfbf84118ca=alice"});
  const std::string target = std::string("/v1/ingest/sensorlogger?token=") + kPhoneToken;
  for (const auto& body : pushes) {
    const auto r = pdr::client::http_request(kHost, daemon.http_port, "POST", target, body);
    ASSERT_EQ(r.status, 200) << r.body;
    EXPECT_EQ(json::parse(r.body).at("dropped"), 0);
  }
  // The app re-sending a push it had no answer for: acknowledged, not used again.
  const auto again = pdr::client::http_request(kHost, daemon.http_port, "POST", target, pushes.back());
  ASSERT_EQ(again.status, 200);
  EXPECT_TRUE(json::parse(again.body).at("duplicate").get<bool>());

  const json status = wait_for_samples(daemon, "alice", samples.size());
  EXPECT_EQ(status.at("samples_in"), samples.size());
  EXPECT_EQ(status.at("transport"), "sensor_logger");
  EXPECT_EQ(status.at("lost"), 0);
  const auto got = stored_positions(daemon, "alice");
  ASSERT_GT(want.size(), 20u);
  ASSERT_GE(got.size() + 5, want.size()) << "more than the last few positions missing";
  expect_same_positions(got, {want.begin(), want.begin() + static_cast<std::ptrdiff_t>(got.size())}, "sensorlogger");
  std::filesystem::remove_all(dir);
}

// HyperIMU: one line per accelerometer sample with the latest gyroscope and magnetometer
// (the app samples every sensor at each tick), ms timestamps, sent in odd-sized TCP chunks
// with both terminators. Closing the connection ends the session: every sample is used.
TEST(ServerAdaptersDatasetTest, HyperImuLinesGiveThePipelinesPositions) {
  const auto rec = tyrex_or_skip();
  if (rec.accelerometer.empty()) GTEST_SKIP() << "no ../shared/datasets (or $PDR_DATASETS): skipping";
  ASSERT_FALSE(rec.gyroscope.empty());
  ASSERT_FALSE(rec.magnetometer.empty());
  constexpr std::int64_t kBaseMs = kUtcBaseNs / 1'000'000;
  std::string stream;
  std::vector<RawSample> sent;
  std::vector<std::int64_t> time_ns;
  std::size_t g = 0, m = 0;
  for (std::size_t i = 0; i < rec.accelerometer.size(); ++i) {
    const auto& a = rec.accelerometer[i];
    while (g + 1 < rec.gyroscope.size() && rec.gyroscope[g + 1].t_s <= a.t_s) ++g;
    while (m + 1 < rec.magnetometer.size() && rec.magnetometer[m + 1].t_s <= a.t_s) ++m;
    const std::int64_t ms = kBaseMs + std::llround(a.t_s * 1e3);
    const Eigen::Vector3d values[3] = {a.value, rec.gyroscope[g].value, rec.magnetometer[m].value};
    const SensorType sensors[3] = {SensorType::Accelerometer, SensorType::Gyroscope, SensorType::Magnetometer};
    stream += std::to_string(ms);
    for (int k = 0; k < 3; ++k) {
      for (int c = 0; c < 3; ++c) stream += "," + number(values[k][c]);
      sent.push_back({sensors[k], 0, values[k]});
      time_ns.push_back(ms * 1'000'000);
    }
    stream += i % 2 ? "#" : "\r\n";
  }
  const auto want = reference_positions(as_the_adapter_converts(sent, time_ns, time_ns.front()));

  const auto dir = fresh_dir("pdrd-hyperimu");
  // The phone's own field order (hyperimu-device-formats) wins over the global one, which
  // would read these lines wrongly.
  Daemon daemon(dir, {"--hyperimu-port=" + std::to_string(free_tcp_port()), "--device-users=hyperimu-127.0.0.1=bob",
                      "--hyperimu-format=accelerometer",
                      "--hyperimu-device-formats=hyperimu-127.0.0.1=timestamp;accelerometer;gyroscope;magnetometer"});
  {
    TcpClient phone(hyperimu_port(dir));
    std::mt19937 random(7);
    for (std::size_t at = 0; at < stream.size();) {
      const std::size_t n = std::min<std::size_t>(stream.size() - at, 1 + random() % 3000);
      phone.send(std::string_view(stream).substr(at, n));
      at += n;
    }
  }
  const json status = wait_for_samples(daemon, "bob", sent.size());
  EXPECT_EQ(status.at("samples_in"), sent.size());
  EXPECT_EQ(status.at("transport"), "hyperimu");
  ASSERT_GT(want.size(), 20u);
  expect_same_positions(stored_positions(daemon, "bob"), want, "hyperimu");
  std::filesystem::remove_all(dir);
}

// A phone whose app sends another layout than hyperimu-format: every line is refused, and
// GET /v1/devices says why in words, where the user would otherwise just never appear.
TEST(ServerAdaptersTest, DevicesSayWhyAHyperImuPhoneIsRefused) {
  const auto dir = fresh_dir("pdrd-hyperimu-wrong");
  Daemon daemon(dir, {"--hyperimu-port=" + std::to_string(free_tcp_port()), "--device-users=hyperimu-127.0.0.1=dan"});
  {
    TcpClient phone(hyperimu_port(dir));
    // The app with its MAC address option on: one field more than the default format's ten.
    for (int i = 0; i < 50; ++i) {
      phone.send("a4:50:46:12:9b:01," + std::to_string(1698501144401 + 10 * i) + ",0.1,9.7,1.0,0,0,0,20,5,-40\r\n");
    }
  }
  json device;
  for (int i = 0; i < 500 && device.is_null(); ++i) {  // at most 5 s
    const json all = daemon.get_json("/v1/devices");
    for (const auto& d : all.at("devices")) {
      if (d.at("device") == "hyperimu-127.0.0.1" && d.at("refused").get<int>() == 50) device = d;
    }
    if (device.is_null()) std::this_thread::sleep_for(10ms);
  }
  ASSERT_FALSE(device.is_null()) << daemon.get_json("/v1/devices").dump();
  EXPECT_EQ(device.at("user"), "dan");
  EXPECT_EQ(device.at("transport"), "hyperimu");
  EXPECT_EQ(device.at("accepted"), 0);
  EXPECT_EQ(metric(daemon, R"(pdrd_device_refused_total{device="hyperimu-127.0.0.1",transport="hyperimu"})"), 50u);
  EXPECT_EQ(metric(daemon, R"(pdrd_device_accepted_total{device="hyperimu-127.0.0.1",transport="hyperimu"})"), 0u);
  EXPECT_EQ(device.at("last_error"),
            "11 values per line, hyperimu-format 'timestamp,accelerometer,gyroscope,magnetometer' expects 10 (it "
            "starts with a MAC address: put mac first in hyperimu-format): set hyperimu-format (or the phone's "
            "hyperimu-device-formats) to the app's sensors in its order");
  std::filesystem::remove_all(dir);
}

// Sensor Logger on iOS sends acceleration without gravity plus gravity, both turned round
// unless its "Standardise Units & Frames" is on (off by default), and nothing in the push
// says which. The same walk pushed as Android's total acceleration, as iOS with the switch
// on and as iOS with it off must give one track: pdrd tells the frames from the magnetic
// dip (the walk's field points below the horizon, as in the north), and without the
// calibrated field to tell, takes the app's default.
TEST(ServerAdaptersTest, SensorLoggerOnIosGivesOneTrackWhateverItsFramesSwitch) {
  const auto samples = walk(30);
  // Gravity of 8 m/s^2 up the screen: acc - g + g is acc again to the bit (Sterbenz), so that
  // the three tracks can be compared exactly.
  const Eigen::Vector3d g{0, 0, 8};
  enum class App { android, ios_standardised, ios_default, ios_default_raw_field_only };
  const auto pushes = [&](App app) {
    std::vector<std::string> out;
    const double t0 = samples.front().t_s;
    json payload = json::array();
    std::size_t k = 0;
    const auto xyz = [](const Eigen::Vector3d& v) { return json{{"x", v.x()}, {"y", v.y()}, {"z", v.z()}}; };
    for (std::size_t i = 0; i <= samples.size(); ++i) {
      if (i == samples.size() || samples[i].t_s >= t0 + static_cast<double>(k + 1)) {
        out.push_back(json{{"messageId", k}, {"sessionId", "s1"}, {"deviceId", "phone"}, {"payload", payload}}.dump());
        payload = json::array();
        ++k;
        if (i == samples.size()) break;
      }
      const auto& s = samples[i];
      const std::int64_t t = kUtcBaseNs + ns_of(s.t_s);
      if (s.sensor == SensorType::Accelerometer) {
        if (app == App::android) {
          payload.push_back({{"name", "totalacceleration"}, {"time", t}, {"values", xyz(s.value)}, {"accuracy", 3}});
        } else {
          const double turn = app == App::ios_standardised ? 1 : -1;
          payload.push_back({{"name", "accelerometer"}, {"time", t}, {"values", xyz(turn * (s.value - g))}});
          payload.push_back({{"name", "gravity"}, {"time", t}, {"values", xyz(turn * g)}});
        }
      } else if (s.sensor == SensorType::Gyroscope) {
        payload.push_back({{"name", "gyroscope"}, {"time", t}, {"values", xyz(s.value)}});
      } else {
        payload.push_back({{"name", "magnetometeruncalibrated"}, {"time", t}, {"values", xyz(s.value)}});
        if (app != App::ios_default_raw_field_only) {
          payload.push_back({{"name", "magnetometer"}, {"time", t}, {"values", xyz(s.value)}});
        }
      }
    }
    return out;
  };
  const auto dir = fresh_dir("pdrd-sensorlogger-ios");
  Daemon daemon(dir);
  const std::map<std::string, App> users{{"andy", App::android},
                                         {"ines", App::ios_standardised},
                                         {"iris", App::ios_default},
                                         {"ivan", App::ios_default_raw_field_only}};
  for (const auto& [user, app] : users) {
    const std::string target = std::string("/v1/ingest/sensorlogger?token=") + kPhoneToken + "&user=" + user;
    for (auto body : pushes(app)) {
      body.replace(body.find("\"phone\""), 7, "\"phone-" + user + "\"");  // a device per user
      const auto r = pdr::client::http_request(kHost, daemon.http_port, "POST", target, body);
      ASSERT_EQ(r.status, 200) << r.body;
    }
  }
  // A session shorter than the evidence pdrd waits for: the app stops pushing, and what was
  // held reaches the pipeline all the same.
  const auto short_session = pushes(App::ios_default);
  for (std::size_t k = 0; k < 3; ++k) {
    std::string body = short_session[k];
    body.replace(body.find("\"phone\""), 7, "\"phone-isla\"");
    const std::string target = std::string("/v1/ingest/sensorlogger?token=") + kPhoneToken + "&user=isla";
    ASSERT_EQ(pdr::client::http_request(kHost, daemon.http_port, "POST", target, body).status, 200);
  }
  for (const auto& [user, app] : users) wait_for_samples(daemon, user, samples.size());
  std::size_t short_samples = 0;
  for (const auto& r : samples) short_samples += r.t_s < samples.front().t_s + 3;
  EXPECT_EQ(wait_for_samples(daemon, "isla", short_samples).at("samples_in"), short_samples);
  const auto android = stored_positions(daemon, "andy");
  ASSERT_GE(android.size(), 40u);
  expect_same_positions(stored_positions(daemon, "ines"), android, "iOS, Standardise Units & Frames on");
  expect_same_positions(stored_positions(daemon, "iris"), android, "iOS, Standardise Units & Frames off");
  // Without the calibrated field the dip cannot tell: iOS's default is taken.
  expect_same_positions(stored_positions(daemon, "ivan"), android, "iOS, switch off, no calibrated field");

  std::map<std::string, json> frames;
  const json devices = daemon.get_json("/v1/devices");
  for (const auto& d : devices.at("devices")) frames[d.at("user").get<std::string>()] = d.at("frames");
  ASSERT_EQ(frames.size(), 5u) << devices;
  EXPECT_TRUE(frames.at("andy").is_null());
  EXPECT_NE(frames.at("ines").get<std::string>().find("taken as sent"), std::string::npos) << frames.at("ines");
  EXPECT_NE(frames.at("iris").get<std::string>().find("turned round, by the magnetic dip"), std::string::npos)
      << frames.at("iris");
  EXPECT_NE(frames.at("ivan").get<std::string>().find("turned round, by default"), std::string::npos)
      << frames.at("ivan");
  std::filesystem::remove_all(dir);
}

// Sensor Logger's location sensor: a location as good as location-fix-accuracy-m is a position
// fix (at most one every 10 s: the pushes here come within a second), a worse one is left.
TEST(ServerAdaptersTest, SensorLoggerLocationsGoodEnoughArePositionFixes) {
  const auto samples = walk(20);
  const pdr::GeoPoint origin{48.0, 11.0};
  const pdr::GeoPoint outside = pdr::to_geographic(origin, {10.0, 20.0});
  const auto pushes = [&](double accuracy_m) {
    std::vector<std::string> out;
    const auto xyz = [](const Eigen::Vector3d& v) { return json{{"x", v.x()}, {"y", v.y()}, {"z", v.z()}}; };
    json payload = json::array();
    const double t0 = samples.front().t_s;
    for (std::size_t i = 0; i <= samples.size(); ++i) {
      if (i == samples.size() || samples[i].t_s >= t0 + static_cast<double>(out.size() + 1)) {
        const std::int64_t t = kUtcBaseNs + ns_of(t0 + static_cast<double>(out.size()) + 0.5);
        payload.push_back(
            {{"name", "location"},
             {"time", t},
             {"values",
              {{"latitude", outside.lat_deg}, {"longitude", outside.lon_deg}, {"horizontalAccuracy", accuracy_m}}}});
        out.push_back(
            json{{"messageId", out.size()}, {"sessionId", "s1"}, {"deviceId", "phone"}, {"payload", payload}}.dump());
        payload = json::array();
        if (i == samples.size()) break;
      }
      const auto& s = samples[i];
      const std::int64_t t = kUtcBaseNs + ns_of(s.t_s);
      const char* name = s.sensor == SensorType::Accelerometer ? "totalacceleration"
                         : s.sensor == SensorType::Gyroscope   ? "gyroscope"
                                                               : "magnetometeruncalibrated";
      payload.push_back({{"name", name}, {"time", t}, {"values", xyz(s.value)}, {"accuracy", 3}});
    }
    return out;
  };
  const auto dir = fresh_dir("pdrd-sensorlogger-location");
  Daemon daemon(dir, {"--geo-origin=48,11"});
  for (const auto& [user, accuracy_m] : std::vector<std::pair<std::string, double>>{{"gina", 4.0}, {"bill", 50.0}}) {
    const std::string target = std::string("/v1/ingest/sensorlogger?token=") + kPhoneToken + "&user=" + user;
    for (auto body : pushes(accuracy_m)) {
      body.replace(body.find("\"phone\""), 7, "\"phone-" + user + "\"");
      const auto r = pdr::client::http_request(kHost, daemon.http_port, "POST", target, body);
      ASSERT_EQ(r.status, 200) << r.body;
    }
    wait_for_samples(daemon, user, samples.size());
  }
  const auto fixes_of = [&](const std::string& user) {
    std::vector<json> fixes;
    const json track = daemon.get_json("/v1/users/" + user + "/track");  // kept: the loop reads into it
    for (const auto& p : track.at("points")) {
      if (p.at("steps").get<int>() == 0) fixes.push_back(p);
    }
    return fixes;
  };
  const auto gina = fixes_of("gina");
  ASSERT_EQ(gina.size(), 1u) << "one fix within 10 s";
  EXPECT_LT(std::hypot(gina[0].at("east_m").get<double>() - 10.0, gina[0].at("north_m").get<double>() - 20.0), 1.0)
      << gina[0];
  EXPECT_TRUE(fixes_of("bill").empty()) << "50 m is no fix";
  std::filesystem::remove_all(dir);
}

// SensorServer: the test is the phone's WebSocket server; pdrd connects to it (listed in
// sensorserver-phones), gets one message per reading with ns-since-boot timestamps, and
// after the phone closes, uses every sample and reconnects.
TEST(ServerAdaptersDatasetTest, SensorServerReadingsGiveThePipelinesPositions) {
  const auto rec = tyrex_or_skip();
  if (rec.accelerometer.empty()) GTEST_SKIP() << "no ../shared/datasets (or $PDR_DATASETS): skipping";
  const auto samples = pdr::interleave_samples(rec);
  std::vector<std::int64_t> time_ns;
  std::vector<std::string> messages;
  for (const auto& s : samples) {
    time_ns.push_back(kBootBaseNs + ns_of(s.t_s));
    const char* type = s.sensor == SensorType::Accelerometer  ? "android.sensor.accelerometer"
                       : s.sensor == SensorType::Gyroscope    ? "android.sensor.gyroscope"
                       : s.sensor == SensorType::Magnetometer ? "android.sensor.magnetic_field_uncalibrated"
                                                              : "android.sensor.pressure";
    json values = s.sensor == SensorType::Pressure ? json::array({s.value.x()})
                  : s.sensor == SensorType::Magnetometer
                      ? json::array({s.value.x(), s.value.y(), s.value.z(), 0.0, 0.0, 0.0})
                      : json::array({s.value.x(), s.value.y(), s.value.z()});
    messages.push_back(json{{"type", type}, {"values", values}, {"accuracy", 3}, {"timestamp", time_ns.back()}}.dump());
  }
  const auto want = reference_positions(as_the_adapter_converts(samples, time_ns, time_ns.front()));

  namespace net = boost::asio;
  namespace websocket = boost::beast::websocket;
  net::io_context io;
  net::ip::tcp::acceptor acceptor(io, {net::ip::make_address("127.0.0.1"), 0});
  const auto phone_port = acceptor.local_endpoint().port();
  std::string requested_target;
  std::atomic<int> connections{0};
  acceptor.non_blocking(true);
  // Bounded: a daemon that never connects fails the test instead of hanging it.
  auto accept_within_10s = [&]() -> std::optional<net::ip::tcp::socket> {
    for (int i = 0; i < 1000; ++i) {
      boost::system::error_code ec;
      net::ip::tcp::socket socket = acceptor.accept(ec);
      if (!ec) {
        socket.non_blocking(false);
        return socket;
      }
      std::this_thread::sleep_for(10ms);
    }
    return std::nullopt;
  };
  // Started first: its connection waits in the acceptor's backlog; nothing throws after the
  // phone thread starts, so it is always joined.
  const auto dir = fresh_dir("pdrd-sensorserver");
  const std::vector<std::string> types{"android.sensor.accelerometer", "android.sensor.gyroscope",
                                       "android.sensor.magnetic_field_uncalibrated", "android.sensor.pressure"};
  Daemon daemon(dir, {"--sensorserver-phones=carol@127.0.0.1:" + std::to_string(phone_port),
                      "--sensorserver-types=android.sensor.accelerometer,android.sensor.gyroscope,"
                      "android.sensor.magnetic_field_uncalibrated,android.sensor.pressure"});
  std::thread phone([&] {
    try {
      for (int n = 0; n < 2; ++n) {
        auto socket = accept_within_10s();
        if (!socket) return;
        websocket::stream<net::ip::tcp::socket> ws(std::move(*socket));
        ++connections;
        if (n == 1) return;  // pdrd came back after the close: that is all we wanted to see
        boost::beast::http::request<boost::beast::http::string_body> upgrade;
        boost::beast::flat_buffer buffer;
        boost::beast::http::read(ws.next_layer(), buffer, upgrade);
        requested_target = std::string(upgrade.target());
        ws.accept(upgrade);
        ws.text(true);
        for (const auto& m : messages) ws.write(net::buffer(m));
        ws.close(websocket::close_code::normal);
        // Drain until pdrd's close reply.
        boost::beast::error_code ec;
        while (!ec) ws.read(buffer, ec);
      }
    } catch (const std::exception& e) {
      ADD_FAILURE() << "test phone: " << e.what();
    }
  });

  const json status = wait_for_samples(daemon, "carol", samples.size());
  phone.join();
  EXPECT_EQ(requested_target, pdr::protocol::sensor_server_target(types));
  EXPECT_EQ(connections.load(), 2);  // reconnected after the phone closed
  EXPECT_EQ(status.at("samples_in"), samples.size());
  EXPECT_EQ(status.at("transport"), "sensor_server");
  ASSERT_GT(want.size(), 20u);
  expect_same_positions(stored_positions(daemon, "carol"), want, "sensorserver");
  std::filesystem::remove_all(dir);
}

// SensorServer closes at once, with 4001 and a reason, a connection that asks for a sensor
// the phone lacks. A handshake is then no sign of a working connection: pdrd waits longer
// each time (0.5 s, then 1 s, ...) instead of reconnecting twice a second for ever.
TEST(ServerAdaptersTest, SensorServerClosingAtOnceBacksOff) {
  namespace net = boost::asio;
  namespace websocket = boost::beast::websocket;
  net::io_context io;
  net::ip::tcp::acceptor acceptor(io, {net::ip::make_address("127.0.0.1"), 0});
  const auto phone_port = acceptor.local_endpoint().port();
  acceptor.non_blocking(true);
  const auto dir = fresh_dir("pdrd-sensorserver-closes");
  Daemon daemon(dir, {"--sensorserver-phones=carol@127.0.0.1:" + std::to_string(phone_port)});
  std::vector<std::chrono::steady_clock::time_point> connected;
  for (int i = 0; i < 1500 && connected.size() < 3; ++i) {  // at most 15 s
    boost::system::error_code ec;
    net::ip::tcp::socket socket = acceptor.accept(ec);
    if (ec) {
      std::this_thread::sleep_for(10ms);
      continue;
    }
    socket.non_blocking(false);
    connected.push_back(std::chrono::steady_clock::now());
    websocket::stream<net::ip::tcp::socket> ws(std::move(socket));
    ws.accept(ec);
    if (!ec) ws.close({static_cast<websocket::close_code>(4001), "sensor not available: android.sensor.gyroscope"}, ec);
    boost::beast::flat_buffer buffer;
    while (!ec) ws.read(buffer, ec);  // until pdrd's close reply
  }
  ASSERT_EQ(connected.size(), 3u) << "pdrd did not reconnect";
  // Lower bounds only: a slow machine lengthens the gaps, it cannot shorten them.
  EXPECT_GE(connected[2] - connected[1], 900ms) << "the backoff did not grow after a close right after the handshake";
  std::filesystem::remove_all(dir);
}

// Hostile Sensor Logger requests are refused with their reason; the daemon stays up.
TEST(ServerAdaptersTest, SensorLoggerEndpointRefusesBadRequests) {
  const auto dir = fresh_dir("pdrd-sensorlogger-bad");
  Daemon daemon(dir);
  const std::string target = std::string("/v1/ingest/sensorlogger?token=") + kPhoneToken;
  auto post = [&](const std::string& t, const std::string& body) {
    return pdr::client::http_request(kHost, daemon.http_port, "POST", t, body);
  };
  EXPECT_EQ(post("/v1/ingest/sensorlogger", "{}").status, 401);
  EXPECT_EQ(post("/v1/ingest/sensorlogger?token=wrong", "{}").status, 401);
  EXPECT_EQ(post(std::string("/v1/ingest/sensorlogger?token=") + kDashboardToken, "{}").status, 403);
  EXPECT_EQ(post(target, "{\"messageId\":").status, 400);
  EXPECT_EQ(post(target, R"({"messageId":"1","sessionId":"s","deviceId":"d","payload":[]})").status, 400);
  EXPECT_EQ(post(target + "&user=../etc", R"({"messageId":1,"sessionId":"s","deviceId":"d","payload":[]})").status,
            400);
  // Larger than REST bodies may be, within the push limit: accepted.
  std::string big = R"({"messageId":1,"sessionId":"s","deviceId":"d","payload":[)";
  for (int i = 0; i < 2000; ++i) {
    big += (i ? "," : "") + std::string(R"({"name":"totalacceleration","time":)") +
           std::to_string(1'000'000 + std::int64_t{i} * 10'000'000) + R"(,"values":{"x":0.1,"y":0.2,"z":9.81}})";
  }
  big += "]}";
  ASSERT_GT(big.size(), 65536u);
  const auto ok = post(target + "&user=dave", big);
  ASSERT_EQ(ok.status, 200) << ok.body;
  EXPECT_EQ(json::parse(ok.body).at("accepted"), 2000);
  EXPECT_EQ(json::parse(ok.body).at("user"), "dave");
  EXPECT_EQ(post(target, std::string(pdr::protocol::kMaxSensorLoggerBodyBytes + 10, ' ')).status, 413);
  EXPECT_EQ(daemon.get("/healthz").status, 200);
  wait_for_samples(daemon, "dave", 1000);
  std::filesystem::remove_all(dir);
}

// The adapters' settings are checked at start, naming the setting.
TEST(ServerAdaptersTest, AdapterSettingsAreValidated) {
  using pdr::server::Config;
  using pdr::server::ConfigError;
  Config c;
  c.device_users = {"ad7e4997=alice", "hyperimu-10.0.0.2=bob"};
  EXPECT_NO_THROW(pdr::server::validate(c));
  EXPECT_EQ(pdr::server::user_for_device(c, "ad7e4997"), "alice");
  EXPECT_EQ(pdr::server::user_for_device(c, "hyperimu-10.0.0.2"), "bob");
  EXPECT_EQ(pdr::server::user_for_device(c, "ad7e"), "ad7e");  // a prefix is not an entry
  EXPECT_TRUE(pdr::server::device_listed(c, "ad7e4997"));
  EXPECT_FALSE(pdr::server::device_listed(c, "other"));
  for (const char* bad : {"alice", "=alice", "d=", "d=../x"}) {
    Config b;
    b.device_users = {bad};
    EXPECT_THROW(pdr::server::validate(b), ConfigError) << bad;
  }
  Config f;
  f.hyperimu_device_formats = {"hyperimu-10.0.0.2=timestamp;accelerometer;pressure"};
  EXPECT_EQ(pdr::server::hyperimu_format_for(f, "hyperimu-10.0.0.2"), "timestamp,accelerometer,pressure");
  EXPECT_EQ(pdr::server::hyperimu_format_for(f, "hyperimu-10.0.0.3"), f.hyperimu_format);
  EXPECT_NO_THROW(pdr::server::validate(f));
  for (const char* bad : {"hyperimu-10.0.0.2", "hyperimu-10.0.0.2=compass", "=accelerometer"}) {
    Config b;
    b.hyperimu_device_formats = {bad};
    EXPECT_THROW(pdr::server::validate(b), ConfigError) << bad;
  }
  f.hyperimu_format = "timestamp,compass";
  EXPECT_THROW(pdr::server::validate(f), ConfigError);
  const auto phone = pdr::server::parse_sensor_server_phone("carol@192.168.1.20:8080");
  EXPECT_EQ(phone.user, "carol");
  EXPECT_EQ(phone.host, "192.168.1.20");
  EXPECT_EQ(phone.port, 8080);
  for (const char* bad :
       {"192.168.1.20:8080", "carol@192.168.1.20", "carol@:8080", "carol@h:0", "carol@h:99999", "car ol@h:1"}) {
    EXPECT_THROW(pdr::server::parse_sensor_server_phone(bad), ConfigError) << bad;
  }
  Config t;
  t.sensorserver_types = {"android.sensor.light"};
  EXPECT_THROW(pdr::server::validate(t), ConfigError);
}

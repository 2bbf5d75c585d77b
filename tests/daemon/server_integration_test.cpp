// End-to-end tests of the real pdrd binary on loopback: real recordings streamed over
// WebSocket and UDP at once, a dashboard subscribed, calibration over REST, kill -9 and
// restart, hostile input alongside good sessions. Each test is bounded in time.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <map>
#include <mutex>
#include <numbers>
#include <sstream>

#include "clients/io/datasets.hpp"
#include "clients/io/files.hpp"
#include "clients/io/load_recording.hpp"
#include "core/recording_replay.hpp"
#include "protocol/recording_formats.hpp"
#include "protocol/user_calibration_json.hpp"
#include "tests/support/daemon_fixture.hpp"
#include "tests/support/run_binary.hpp"

using namespace std::chrono_literals;
using namespace pdr::test;
using nlohmann::json;
using pdr::protocol::IngestBatch;

namespace {

// A calibration the pipeline accepts (PUT validates it with protocol::parse_user_calibration).
const char* const kCalibration = R"({"declination_deg":2.5})";

// A dashboard collecting every pushed event on its own thread; `event_arrays` subscribes with
// array=1 (several events per message).
class Dashboard {
 public:
  Dashboard(const Daemon& d, const std::string& users, bool event_arrays)
      : ws_(kHost, d.http_port,
            "/v1/subscribe?users=" + users + "&token=" + kDashboardToken + (event_arrays ? "&array=1" : "")),
        thread_([this] { run(); }) {}
  ~Dashboard() {
    stop_ = true;
    thread_.join();
  }
  std::vector<pdr::PositionEvent> positions(const std::string& user) {
    std::lock_guard lock(mutex_);
    return positions_[user];
  }
  std::size_t malformed() const { return malformed_; }
  std::size_t messages() const { return messages_; }
  std::size_t array_messages() const { return array_messages_; }

 private:
  void run() {
    while (!stop_) {
      std::optional<std::string> text;
      try {
        text = ws_.receive(50ms);
      } catch (const std::exception&) {
        return;
      }
      if (!text) continue;
      ++messages_;
      if (text->starts_with('[')) ++array_messages_;
      auto events = pdr::protocol::parse_events(*text);
      if (!events) {
        ++malformed_;
        continue;
      }
      for (const auto& e : *events.value) {
        if (const auto* p = std::get_if<pdr::PositionEvent>(&e.event)) {
          std::lock_guard lock(mutex_);
          positions_[e.user].push_back(*p);
        }
      }
    }
  }

  pdr::client::WebSocketClient ws_;
  std::atomic<bool> stop_{false};
  std::atomic<std::size_t> malformed_{0}, messages_{0}, array_messages_{0};
  std::mutex mutex_;
  std::map<std::string, std::vector<pdr::PositionEvent>> positions_;
  std::thread thread_;
};

std::vector<pdr::PositionEvent> positions_of(const std::vector<pdr::PipelineEvent>& events) {
  std::vector<pdr::PositionEvent> out;
  for (const auto& e : events) {
    if (const auto* p = std::get_if<pdr::PositionEvent>(&e)) out.push_back(*p);
  }
  return out;
}

// Waits (at most 10 s) until the user's session has taken batches up to `next_seq`.
json wait_for_seq(const Daemon& d, const std::string& user, std::uint64_t next_seq) {
  json status;
  for (int i = 0; i < 500; ++i) {
    status = d.get_json("/v1/users/" + user);
    if (status.at("next_seq").get<std::uint64_t>() >= next_seq) return status;
    std::this_thread::sleep_for(20ms);
  }
  ADD_FAILURE() << user << " never reached seq " << next_seq << ": " << status.dump();
  return status;
}

pdr::Recording load_or_skip(const std::string& relative) {
  const auto dir = pdr::io::datasets_dir();
  if (!dir) throw std::runtime_error("skip");
  return pdr::io::load_recording(*dir / relative);
}

}  // namespace

// Alice walks with a tyrex recording: first half over WebSocket, a calibration upload in
// between, second half over UDP (transport switch mid-walk). Bob streams an Oxford
// recording over UDP at the same time, with datagrams duplicated and swapped. A dashboard
// sees both; everything must equal the core Pipeline run in-process.
TEST(ServerIntegrationDatasetTest, StreamsTwoRecordingsOverWebSocketAndUdpConcurrently) {
  if (!pdr::io::datasets_dir()) GTEST_SKIP() << "no ../shared/datasets (or $PDR_DATASETS): skipping";
  const auto alice_rec = load_or_skip("tyrex-attitude/Guillaume_Nexus5_NoDist_Texting");
  const auto bob_rec = load_or_skip("oxford-steps/Samsung_Carmelo_Hard_InHand_1");
  const auto alice_samples = pdr::interleave_samples(alice_rec);
  const auto bob_samples = pdr::interleave_samples(bob_rec);
  const auto alice_batches = make_batches("alice", alice_samples);
  const auto bob_batches = make_batches("bob", bob_samples);
  const std::size_t switch_at = alice_batches.size() / 2;

  // The reference: the same pipeline in-process, calibration applied at the same point.
  pdr::Pipeline alice_ref;
  std::vector<pdr::PipelineEvent> alice_events;
  for (std::size_t i = 0; i < alice_batches.size(); ++i) {
    if (i == switch_at) alice_ref.apply_calibration(pdr::protocol::parse_user_calibration(json::parse(kCalibration)));
    for (const auto& s : alice_batches[i].samples) alice_ref.push(s);
    alice_ref.poll(alice_events);
  }
  pdr::Pipeline bob_ref;
  const auto bob_want = positions_of(pdr::run_recording(bob_ref, bob_rec));
  const auto alice_want = positions_of(alice_events);

  const auto dir = fresh_dir("pdrd-it");
  Daemon daemon(dir);
  Dashboard dashboard(daemon, "alice,bob", false);
  Dashboard arrays(daemon, "alice,bob", true);
  std::this_thread::sleep_for(100ms);  // the subscription is registered after the handshake

  std::thread bob([&] {
    pdr::client::UdpClient udp(kHost, daemon.udp_port);
    for (std::size_t i = 0; i < bob_batches.size(); ++i) {
      IngestBatch b = bob_batches[i];
      b.token = kPhoneToken;
      // Swap each 4th pair and send every 5th twice: the daemon must put them back in order.
      if (i % 4 == 1 && i + 1 < bob_batches.size()) {
        IngestBatch next = bob_batches[i + 1];
        next.token = kPhoneToken;
        udp.send(pdr::protocol::serialize_datagram(next));
        udp.send(pdr::protocol::serialize_datagram(b));
        ++i;
      } else {
        udp.send(pdr::protocol::serialize_datagram(b));
        if (i % 5 == 0) udp.send(pdr::protocol::serialize_datagram(b));
      }
      std::this_thread::sleep_for(1ms);  // a burst, but not one that overflows loopback buffers
    }
  });

  Phone phone(daemon);
  for (std::size_t i = 0; i < switch_at; ++i) {
    const auto ack = phone.send(alice_batches[i]);
    EXPECT_FALSE(ack.duplicate);
  }
  // Calibration: a bad one is refused naming the problem; a good one is applied at once.
  const auto bad =
      pdr::client::http_request(kHost, daemon.http_port, "PUT", "/v1/users/alice/calibration", "[]", kAdminToken);
  EXPECT_EQ(bad.status, 400);
  EXPECT_NE(bad.body.find("calibration"), std::string::npos) << bad.body;
  const auto not_admin = pdr::client::http_request(kHost, daemon.http_port, "PUT", "/v1/users/alice/calibration",
                                                   kCalibration, kDashboardToken);
  EXPECT_EQ(not_admin.status, 403);
  const auto put = pdr::client::http_request(kHost, daemon.http_port, "PUT", "/v1/users/alice/calibration",
                                             kCalibration, kAdminToken);
  ASSERT_EQ(put.status, 200) << put.body;
  // HEAD: the GET's fields, no body.
  const auto get = daemon.get("/v1/users/alice/calibration");
  const auto head =
      pdr::client::http_request(kHost, daemon.http_port, "HEAD", "/v1/users/alice/calibration", "", kDashboardToken);
  EXPECT_EQ(head.status, 200);
  EXPECT_TRUE(head.body.empty());
  EXPECT_EQ(head.fields.at("Content-Length"), std::to_string(get.body.size()));
  const auto anonymous = pdr::client::http_request(kHost, daemon.http_port, "GET", "/v1/users/alice");
  EXPECT_EQ(anonymous.status, 401);
  EXPECT_EQ(anonymous.fields.at("WWW-Authenticate"), "Bearer realm=\"pdrd\"");
  // A duplicate over WebSocket is acknowledged as such and not processed again.
  EXPECT_TRUE(phone.send(alice_batches[switch_at - 1]).duplicate);
  {
    pdr::client::UdpClient udp(kHost, daemon.udp_port);
    for (std::size_t i = switch_at; i < alice_batches.size(); ++i) {
      IngestBatch b = alice_batches[i];
      b.token = kPhoneToken;
      udp.send(pdr::protocol::serialize_datagram(b));
      std::this_thread::sleep_for(1ms);
    }
  }
  bob.join();

  const json alice = wait_for_seq(daemon, "alice", alice_batches.size());
  const json bob_status = wait_for_seq(daemon, "bob", bob_batches.size());
  EXPECT_EQ(alice.at("calibration_revision"), 1);
  EXPECT_EQ(alice.at("transport"), "udp");
  EXPECT_EQ(alice.at("samples_in"), alice_samples.size());  // every sample reached the pipeline once
  EXPECT_EQ(alice.at("lost"), 0);
  EXPECT_EQ(bob_status.at("samples_in"), bob_samples.size());
  EXPECT_EQ(bob_status.at("lost"), 0);
  EXPECT_GT(bob_status.at("duplicates").get<int>(), 0);
  EXPECT_GT(bob_status.at("reordered").get<int>(), 0);

  std::this_thread::sleep_for(300ms);  // the last pushes in flight
  expect_same_positions(dashboard.positions("alice"), alice_want, "alice pushed");
  expect_same_positions(dashboard.positions("bob"), bob_want, "bob pushed");
  EXPECT_EQ(dashboard.malformed(), 0u);
  EXPECT_EQ(dashboard.array_messages(), 0u);
  expect_same_positions(arrays.positions("alice"), alice_want, "alice pushed in arrays");
  expect_same_positions(arrays.positions("bob"), bob_want, "bob pushed in arrays");
  EXPECT_EQ(arrays.malformed(), 0u);
  EXPECT_GT(arrays.messages(), 0u);
  EXPECT_EQ(arrays.array_messages(), arrays.messages());
  EXPECT_EQ(metric(daemon, "pdrd_drops_total{reason=\"subscriber_replaced\"}"), 0u);
  EXPECT_EQ(stored_track(daemon, "alice").size(), alice_want.size());
  EXPECT_EQ(metric(daemon, "pdrd_samples_in_total"), alice_samples.size() + bob_samples.size());

  // kill -9, restart on the same data: calibration and tracks intact.
  const auto alice_track = stored_track(daemon, "alice");
  const auto bob_track = stored_track(daemon, "bob");
  const auto calibration = daemon.get_json("/v1/users/alice/calibration");
  daemon.kill_now(SIGKILL);
  daemon.start();
  EXPECT_EQ(daemon.get_json("/v1/users/alice/calibration"), calibration);
  EXPECT_EQ(calibration.at("calibration"), json::parse(kCalibration));
  EXPECT_EQ(stored_track(daemon, "alice"), alice_track);
  EXPECT_EQ(stored_track(daemon, "bob"), bob_track);
  // The session resumes from its snapshot: an old batch is a duplicate, the next one is new.
  Phone again(daemon);
  EXPECT_TRUE(again.send(alice_batches.front()).duplicate);
  IngestBatch next = alice_batches.back();
  next.seq = alice_batches.size();
  EXPECT_FALSE(again.send(next).duplicate);
  EXPECT_EQ(daemon.get_json("/v1/users/alice").at("calibration_revision"), 1);
  std::filesystem::remove_all(dir);
}

// A dashboard that falls behind, with arrays on. Queue limit 1: whatever waits behind the
// message being written is behind. One batch of 40 s of walking gives a burst of positions:
// the dashboard gets them in order, the last one included, and every one it does not get is
// counted as replaced, so none is lost without a count.
TEST(ServerDaemonTest, ADashboardBehindGetsTheLatestPositionsAndTheRestAreCounted) {
  std::vector<pdr::RawSample> samples;
  for (int k = 0; k < 4000; ++k) {  // a phone held flat, 2 steps/s, 100 Hz
    const double t = k * 0.01;
    const double bounce = 2.5 * std::sin(2 * std::numbers::pi * 2 * t);
    samples.push_back({pdr::SensorType::Accelerometer, t, {0.3 * bounce, 0.2, 9.81 + bounce}});
  }
  pdr::Pipeline reference;  // pdrd without --mode-model, a whole batch pushed, then polled
  for (const auto& s : samples) reference.push(s);
  std::vector<pdr::PipelineEvent> events;
  reference.poll(events);
  const auto want = positions_of(events);
  ASSERT_GT(want.size(), 20u);

  const auto dir = fresh_dir("pdrd-behind");
  // One io thread: the batch's positions are all handed to the dashboard before its first write
  // completes (a completion is queued behind them, never run inline), so the burst is behind
  // by construction. With two threads the dashboard's writes may keep up, and then nothing is
  // replaced.
  Daemon daemon(dir, {"--subscriber-queue-limit=1", "--threads=1"});
  Dashboard dashboard(daemon, "walker", true);
  std::this_thread::sleep_for(100ms);  // the subscription is registered after the handshake
  Phone phone(daemon);
  phone.send(IngestBatch{"walker", "test-phone", "walk-1", 0, "", samples});
  wait_for_seq(daemon, "walker", 1);
  std::this_thread::sleep_for(300ms);  // the last pushes in flight

  const auto got = dashboard.positions("walker");
  const auto replaced = metric(daemon, "pdrd_drops_total{reason=\"subscriber_replaced\"}");
  EXPECT_GT(replaced, 0u);
  EXPECT_EQ(got.size() + replaced, want.size());
  std::vector<pdr::PositionEvent> kept;  // the pipeline's positions the dashboard got, in its order
  std::size_t next = 0;
  for (const auto& p : got) {
    while (next < want.size() && want[next].t_s != p.t_s) ++next;
    ASSERT_LT(next, want.size()) << "a position out of order, or not the pipeline's: t " << p.t_s;
    kept.push_back(want[next++]);
  }
  expect_same_positions(got, kept, "walker pushed while behind");
  ASSERT_FALSE(got.empty());
  EXPECT_EQ(got.back().t_s, want.back().t_s);
  EXPECT_EQ(dashboard.malformed(), 0u);
  EXPECT_EQ(dashboard.array_messages(), dashboard.messages());
  std::filesystem::remove_all(dir);
}

// Two users walk in one site (pdrd.conf's sites and default-site): each of their positions is
// the same, to the bit, in the WebSocket push, the REST track and the GeoJSON export, with the
// site's latitude/longitude and default floor; and `pdr run --site` on the same samples gives
// the same track (to TRACK.csv's nine decimals of a degree).
TEST(ServerDaemonTest, TwoUsersInOneSiteAgreeInPushRestGeoJsonAndPdrRunSite) {
  const auto dir = fresh_dir("pdrd-site");
  const auto site_file = dir / "square.json";
  pdr::io::write_file(site_file, R"({"name":"Square","origin":{"lat_deg":48.0,"lon_deg":11.0},"default_floor":1,
                                    "floors":[{"number":1}]})");
  Daemon daemon(dir, {"--sites=square=" + site_file.string(), "--default-site=square"});
  Dashboard dashboard(daemon, "alice,bob", true);
  std::this_thread::sleep_for(100ms);  // the subscription is registered after the handshake
  const std::map<std::string, std::vector<pdr::RawSample>> walks = {{"alice", walk(20)}, {"bob", walk(15, 40)}};
  {
    Phone phone(daemon);
    for (const auto& [user, samples] : walks) {
      for (const auto& b : make_batches(user, samples)) phone.send(b);
    }
  }
  for (const auto& [user, samples] : walks) wait_for_seq(daemon, user, make_batches(user, samples).size());
  std::this_thread::sleep_for(300ms);  // the last pushes in flight

  const pdr::GeoPoint origin{48.0, 11.0};
  for (const auto& [user, samples] : walks) {
    const json points = daemon.get_json("/v1/users/" + user + "/track").at("points");
    const json features = daemon.get_json("/v1/users/" + user + "/track?format=geojson").at("features");
    const auto pushed = dashboard.positions(user);
    ASSERT_GT(points.size(), 10u) << user;
    ASSERT_EQ(pushed.size(), points.size()) << user;
    ASSERT_EQ(features.size(), points.size() + 1) << user;  // the LineString first
    for (std::size_t i = 0; i < points.size(); ++i) {
      const json& p = points[i];
      EXPECT_EQ(p.at("site"), "square");
      EXPECT_EQ(p.at("floor"), 1) << "the site's default floor";
      const pdr::GeoPoint want =
          pdr::to_geographic(origin, {p.at("east_m").get<double>(), p.at("north_m").get<double>()});
      EXPECT_EQ(p.at("lat_deg").get<double>(), want.lat_deg) << user << " #" << i;
      EXPECT_EQ(p.at("lon_deg").get<double>(), want.lon_deg) << user << " #" << i;
      ASSERT_TRUE(pushed[i].geo) << user << " #" << i;
      EXPECT_EQ(pushed[i].geo->lat_deg, want.lat_deg) << user << " #" << i;
      EXPECT_EQ(pushed[i].geo->lon_deg, want.lon_deg) << user << " #" << i;
      EXPECT_EQ(pushed[i].floor, 1);
      EXPECT_EQ(features[i + 1].at("geometry").at("coordinates"), (json{want.lon_deg, want.lat_deg}))
          << user << " #" << i;
    }

    // Offline, the same samples in the same site.
    pdr::Recording recording;
    recording.name = user;
    recording.format = "pdr-recording";
    for (const auto& sample : samples) {
      auto& stream = sample.sensor == pdr::SensorType::Accelerometer ? recording.accelerometer
                     : sample.sensor == pdr::SensorType::Gyroscope   ? recording.gyroscope
                                                                     : recording.magnetometer;
      stream.push_back({sample.t_s, sample.value});
    }
    const auto recording_file = dir / (user + ".pdrrec");
    const auto track_file = dir / (user + ".csv");
    pdr::io::write_file(recording_file, pdr::protocol::serialize_pdr_recording(recording));
    const auto run = run_binary(PDR_BINARY, "run " + recording_file.string() + " --model none --site " +
                                                site_file.string() + " --out " + track_file.string());
    ASSERT_EQ(run.exit_code, 0) << run.out;
    std::istringstream rows(pdr::io::read_file(track_file));
    std::string row;
    std::getline(rows, row);
    EXPECT_EQ(row, "t_s,x_m,y_m,heading_deg,length_m,steps,state,pose,lat_deg,lon_deg,floor,t_unix_s");
    std::size_t i = 0;
    for (; std::getline(rows, row) && i < points.size(); ++i) {
      std::vector<std::string> fields;
      std::istringstream cells(row);
      for (std::string cell; std::getline(cells, cell, ',');) fields.push_back(cell);
      ASSERT_GE(fields.size(), 11u) << row;
      EXPECT_NEAR(std::stod(fields[8]), points[i].at("lat_deg").get<double>(), 1e-9) << user << " #" << i;
      EXPECT_NEAR(std::stod(fields[9]), points[i].at("lon_deg").get<double>(), 1e-9) << user << " #" << i;
      EXPECT_EQ(fields[10], "1") << user << " #" << i;
    }
    // The offline run also flushes the filters at the end (Pipeline::finish): a step more at most.
    EXPECT_EQ(i, points.size()) << user;
  }
  std::filesystem::remove_all(dir);
}

// A user in a site whose floor has a plan is map-matched live: a corridor 3 m wide laid 12 degrees
// off the walk's own heading. Dead reckoning leaves it within the walk; what pdrd pushes and
// stores stays in it, the pipeline's own position beside it (raw_east_m, raw_north_m).
TEST(ServerDaemonTest, AUserInASiteWithAPlanIsKeptInItsCorridorsLive) {
  const auto samples = walk(30);
  pdr::Pipeline offline;  // pdrd without --mode-model
  for (const auto& s : samples) offline.push(s);
  std::vector<pdr::PipelineEvent> events;
  offline.poll(events);
  const auto raw = positions_of(events);
  ASSERT_GT(raw.size(), 30u);
  const double walk_deg = std::atan2(raw.back().east_m, raw.back().north_m) * 180 / std::numbers::pi;
  // The corridor: from 2 m behind the start to 60 m ahead, along walk_deg + 12.
  const double a = (walk_deg + 12) * std::numbers::pi / 180;
  const Eigen::Vector2d along(std::sin(a), std::cos(a)), across(std::cos(a), -std::sin(a));
  const pdr::GeoPoint origin{48.0, 11.0};
  json ring = json::array();
  for (const auto& [s_m, c_m] : std::vector<std::pair<double, double>>{{-2, -1.5}, {60, -1.5}, {60, 1.5}, {-2, 1.5}}) {
    const pdr::GeoPoint g = pdr::to_geographic(origin, s_m * along + c_m * across);
    ring.push_back({g.lon_deg, g.lat_deg});
  }
  const json plan = {
      {"type", "FeatureCollection"},
      {"features", {{{"type", "Feature"}, {"geometry", {{"type", "Polygon"}, {"coordinates", {ring}}}}}}}};
  const json site = {{"origin", {{"lat_deg", 48.0}, {"lon_deg", 11.0}}}, {"floors", {{{"number", 0}, {"plan", plan}}}}};

  const auto dir = fresh_dir("pdrd-matched");
  Daemon daemon(dir, {"--default-site=hall"});
  ASSERT_EQ(
      pdr::client::http_request(kHost, daemon.http_port, "PUT", "/v1/sites/hall", site.dump(), kAdminToken).status,
      200);
  Dashboard dashboard(daemon, "walker", true);
  std::this_thread::sleep_for(100ms);
  const auto batches = make_batches("walker", samples);
  Phone phone(daemon);
  phone.send(batches[0]);
  // Placed at the corridor's start: the matcher starts on the fix.
  const auto fix = pdr::client::http_request(kHost, daemon.http_port, "POST", "/v1/users/walker/fix",
                                             R"({"east_m":0,"north_m":0,"sigma_m":0.5})", kAdminToken);
  ASSERT_EQ(fix.status, 200) << fix.body;
  for (std::size_t i = 1; i < batches.size(); ++i) phone.send(batches[i]);
  wait_for_seq(daemon, "walker", batches.size());
  std::this_thread::sleep_for(300ms);

  const json points = daemon.get_json("/v1/users/walker/track").at("points");
  ASSERT_GT(points.size(), 30u);
  double raw_off_m = 0, matched_off_m = 0;
  for (const auto& p : points) {
    if (p.at("steps").get<int>() == 0) continue;  // the fix
    ASSERT_TRUE(p.contains("raw_east_m")) << p;
    const Eigen::Vector2d matched(p.at("east_m").get<double>(), p.at("north_m").get<double>());
    const Eigen::Vector2d unmatched(p.at("raw_east_m").get<double>(), p.at("raw_north_m").get<double>());
    matched_off_m = std::max(matched_off_m, std::abs(matched.dot(across)));
    raw_off_m = std::max(raw_off_m, std::abs(unmatched.dot(across)));
  }
  EXPECT_GT(raw_off_m, 3.0) << "the walk alone leaves the corridor";
  EXPECT_LT(matched_off_m, 1.5) << "matched, it stays inside";
  // The push is the stored position, matched.
  const auto pushed = dashboard.positions("walker");
  ASSERT_EQ(pushed.size(), points.size());
  EXPECT_EQ(pushed.back().east_m, points.back().at("east_m").get<double>());
  ASSERT_TRUE(pushed.back().unmatched_en);
  EXPECT_EQ(pushed.back().unmatched_en->x(), points.back().at("raw_east_m").get<double>());
  std::filesystem::remove_all(dir);
}

// Hostile input while a good phone streams: each is refused with its reason or counted,
// the good session is untouched, and the daemon stays up.
TEST(ServerDaemonTest, RejectsHostileInputWhileAGoodSessionGoesOn) {
  std::vector<pdr::RawSample> samples;
  for (int i = 0; i < 2000; ++i) {
    samples.push_back({pdr::SensorType::Accelerometer, i * 0.01, {0.1 * std::sin(i * 0.3), 0.2, 9.81}});
  }
  const auto batches = make_batches("good", samples);
  const auto dir = fresh_dir("pdrd-hostile");
  Daemon daemon(dir);
  Phone good(daemon);
  std::size_t sent = 0;
  auto send_good = [&] { good.send(batches[sent++]); };

  send_good();
  {
    Phone evil(daemon);
    EXPECT_EQ(evil.send("{not json").error_code, "malformed_json");
    send_good();
    EXPECT_EQ(
        evil.send(
                R"({"type":"batch","v":1,"user":"x","device":"d","session":"s","seq":1,"samples":{"acc":[[0,1,2,1e999]]}})")
            .error_code,
        "malformed_json");  // beyond a double: not accepted as JSON
    EXPECT_EQ(
        evil.send(R"({"type":"batch","v":1,"user":"x","device":"d","session":"s","seq":"1","samples":{}})").error_code,
        "wrong_type");
    EXPECT_EQ(evil.send(R"({"type":"batch","v":1,"user":"../../etc","device":"d","session":"s","seq":1,"samples":{}})")
                  .error_code,
              "bad_id");
    send_good();
  }
  {
    // Over the message limit: the connection is closed (WebSocket 1009), nothing else.
    Phone huge(daemon);
    EXPECT_THROW(huge.send(std::string(pdr::protocol::kMaxBatchBytes + 10, ' ')), std::runtime_error);
  }
  EXPECT_THROW(pdr::client::WebSocketClient(kHost, daemon.http_port, "/v1/ingest?token=wrong"), std::runtime_error);
  EXPECT_THROW(pdr::client::WebSocketClient(kHost, daemon.http_port, "/v1/ingest"), std::runtime_error);
  {
    pdr::client::UdpClient udp(kHost, daemon.udp_port);
    const std::string junk = "hello, pdrd!";  // long enough for a header, wrong magic
    udp.send({reinterpret_cast<const std::byte*>(junk.data()), junk.size()});
    IngestBatch b = batches[0];
    b.user = "udp-evil";
    b.token = kPhoneToken;
    auto corrupted = pdr::protocol::serialize_datagram(b);
    corrupted[20] ^= std::byte{0x20};
    udp.send(corrupted);
    b.token = "wrong";
    udp.send(pdr::protocol::serialize_datagram(b));
  }
  const auto body = pdr::client::http_request(kHost, daemon.http_port, "PUT", "/v1/users/good/calibration",
                                              std::string(70000, '{'), kAdminToken);
  EXPECT_EQ(body.status, 413);
  send_good();
  while (sent < batches.size()) send_good();

  const json status = daemon.get_json("/v1/users/good");
  EXPECT_EQ(status.at("samples_in"), samples.size());
  EXPECT_EQ(status.at("lost"), 0);
  std::this_thread::sleep_for(50ms);  // UDP datagrams are processed asynchronously
  EXPECT_EQ(metric(daemon, "pdrd_drops_total{reason=\"malformed_json\"}"), 2u);
  EXPECT_EQ(metric(daemon, "pdrd_drops_total{reason=\"wrong_type\"}"), 1u);
  EXPECT_EQ(metric(daemon, "pdrd_drops_total{reason=\"bad_id\"}"), 1u);
  EXPECT_EQ(metric(daemon, "pdrd_drops_total{reason=\"too_large\"}"), 2u);  // WebSocket + HTTP body
  EXPECT_EQ(metric(daemon, "pdrd_drops_total{reason=\"bad_magic\"}"), 1u);
  EXPECT_EQ(metric(daemon, "pdrd_drops_total{reason=\"bad_checksum\"}"), 1u);
  EXPECT_EQ(metric(daemon, "pdrd_drops_total{reason=\"unauthorized\"}"), 3u);  // 2 upgrades + 1 datagram
  EXPECT_EQ(daemon.get("/v1/users/udp-evil").status, 404);
  EXPECT_EQ(daemon.get("/healthz").status, 200);

  // SIGTERM: a clean exit that saves the session, so the restarted daemon knows its seq.
  EXPECT_EQ(daemon.kill_now(SIGTERM), 0);
  daemon.start();
  Phone after(daemon);
  EXPECT_TRUE(after.send(batches.back()).duplicate);
  std::filesystem::remove_all(dir);
}

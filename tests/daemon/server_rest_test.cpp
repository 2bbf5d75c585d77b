// Unit tests for server/rest_api.cpp (and through it shared_state, user_session, store):
// handle_request called directly, no sockets.
#include "server/rest_api.hpp"

#include <gtest/gtest.h>

#include <sqlite3.h>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <thread>

#include "protocol/utc_time.hpp"
#include "server/clock.hpp"
#include "server/shared_state.hpp"

using namespace pdr::server;
using nlohmann::json;

namespace {

std::filesystem::path temp_dir() {
  const auto dir =
      std::filesystem::temp_directory_path() / ("pdrd-rest-test-" + std::to_string(std::random_device{}()));
  std::filesystem::create_directories(dir);
  return dir;
}

class ServerRestTest : public ::testing::Test {
 protected:
  explicit ServerRestTest(Config config = {}) : config_(std::move(config)), dir_(temp_dir()) {
    config_.data_dir = dir_.string();
    store_ = std::make_unique<Store>(dir_, std::chrono::milliseconds(1));
    state_ = std::make_unique<SharedState>(config_, *store_, io_);
  }
  ~ServerRestTest() override {
    bool parked = false;
    state_->park_all([&] { parked = true; });  // also cancels the sessions' idle timers
    settle();
    EXPECT_TRUE(parked);
    state_->drop_sessions();
    settle();
    state_.reset();
    store_.reset();
    std::filesystem::remove_all(dir_);
  }

  HttpResponse call(const std::string& method, const std::string& target, const std::string& body = "",
                    const std::string& token = "") {
    auto later = std::make_shared<std::optional<HttpResponse>>();
    auto r = handle_request(*state_, {method, target, body, token.empty() ? "" : "Bearer " + token,
                                      [later](HttpResponse answer) { *later = std::move(answer); }});
    settle();  // whatever the request posted to a session strand
    if (r.status != kAnsweredLater) return r;
    store_->flush();  // an answer that waits for the store's commit
    settle();
    if (!*later) ADD_FAILURE() << method << " " << target << ": no answer";
    return later->value_or(HttpResponse{});
  }

  // Runs every ready handler (not the idle timers, which wait minutes).
  void settle() {
    io_.control().restart();
    io_.control().poll();
  }

  // Sends one batch into alice's session and waits for its commit.
  void ingest(std::uint64_t seq) {
    std::atomic<bool> acked{false};
    pdr::protocol::IngestBatch b{"alice", "pixel", "walk",
                                 seq,     "",      {{pdr::SensorType::Accelerometer, 0.01 * seq, {0, 0, 9.8}}}};
    state_->session("alice", true)
        ->ingest({std::move(b), Transport::websocket, std::chrono::steady_clock::now(),
                  [&](const pdr::protocol::Reply& r) { acked = r.ack.has_value(); }});
    settle();
    store_->flush();
    ASSERT_TRUE(acked.load());
  }

  Config config_;
  std::filesystem::path dir_;
  IoContexts io_{1};
  std::unique_ptr<Store> store_;
  std::unique_ptr<SharedState> state_;
};

// The fixture with the settings `make` returns.
template <Config (*make)()>
class ServerRestWith : public ServerRestTest {
 protected:
  ServerRestWith() : ServerRestTest(make()) {}
};

}  // namespace

TEST_F(ServerRestTest, HealthAndMetrics) {
  const auto health = call("GET", "/healthz");
  EXPECT_EQ(health.status, 200);
  EXPECT_EQ(json::parse(health.body).at("status"), "ok");
  const auto metrics = call("GET", "/metrics");
  EXPECT_EQ(metrics.status, 200);
  EXPECT_EQ(metrics.content_type, "text/plain; version=0.0.4");
  EXPECT_NE(metrics.body.find("pdrd_drops_total{reason=\"bad_checksum\"} 0"), std::string::npos);
  EXPECT_NE(metrics.body.find("pdrd_ingest_latency_seconds_bucket{le=\"+Inf\"} 0"), std::string::npos);
  EXPECT_NE(metrics.body.find("pdrd_build_info{version=\"" PDR_VERSION "\"} 1"), std::string::npos);
}

TEST_F(ServerRestTest, CalibrationIsValidatedStoredAndRevised) {
  const auto bad_json = call("PUT", "/v1/users/alice/calibration", "{oops");
  EXPECT_EQ(bad_json.status, 400);
  EXPECT_EQ(json::parse(bad_json.body).at("error"), "malformed_json");
  const auto bad = call("PUT", "/v1/users/alice/calibration", "[1,2]");
  EXPECT_EQ(bad.status, 400);
  EXPECT_EQ(json::parse(bad.body).at("error"), "invalid_calibration");
  EXPECT_NE(json::parse(bad.body).at("detail").get<std::string>().find("calibration"), std::string::npos);
  EXPECT_EQ(call("GET", "/v1/users/alice/calibration").status, 404);

  const auto put = call("PUT", "/v1/users/alice/calibration", R"({"declination_deg":2.5})");
  ASSERT_EQ(put.status, 200) << put.body;
  EXPECT_EQ(json::parse(put.body).at("revision"), 1);
  const auto get = call("GET", "/v1/users/alice/calibration");
  ASSERT_EQ(get.status, 200);
  EXPECT_EQ(json::parse(get.body).at("calibration").at("declination_deg"), 2.5);
  EXPECT_EQ(json::parse(call("PUT", "/v1/users/alice/calibration", "{}").body).at("revision"), 2);
}

TEST_F(ServerRestTest, CalibrationReachesTheLiveSession) {
  ingest(0);
  EXPECT_EQ(json::parse(call("GET", "/v1/users/alice").body).at("calibration_revision"), 0);
  ASSERT_EQ(call("PUT", "/v1/users/alice/calibration", R"({"declination_deg":1})").status, 200);
  const auto user = json::parse(call("GET", "/v1/users/alice").body);
  EXPECT_EQ(user.at("calibration_revision"), 1);
  EXPECT_EQ(user.at("live"), true);
  EXPECT_EQ(user.at("samples_in"), 1);
  EXPECT_EQ(user.at("phone_session"), "walk");
}

// Each part of what the store holds is restored on its own: a snapshot from an incompatible
// pipeline starts the walk afresh but keeps the calibration and the phone cursor.
TEST_F(ServerRestTest, AnUnusableSnapshotLosesNeitherTheCalibrationNorTheCursor) {
  ASSERT_EQ(call("PUT", "/v1/users/alice/calibration", R"({"declination_deg":1})").status, 200);
  store_->submit({"alice",
                  {},
                  StoredSnapshot{R"({"pipeline":{"version":"from the future"}})", std::nullopt, 0},
                  PhoneCursor{"walk", "pixel", 5, 5, 0, 0, 0, 0},
                  nullptr,
                  std::nullopt});
  store_->flush();
  ingest(4);  // a re-send: known from the cursor
  ingest(5);
  const auto user = json::parse(call("GET", "/v1/users/alice").body);
  EXPECT_EQ(user.at("calibration_revision"), 1);
  EXPECT_EQ(user.at("next_seq"), 6);
  EXPECT_EQ(user.at("duplicates"), 1);
  EXPECT_EQ(user.at("samples_in"), 1);
}

// A calibration turn from a live phone: the raw field of a phone with 410 uT of hard iron on
// z, turned through every direction, streamed between :start and :finish.
TEST_F(ServerRestTest, ACalibrationTurnFitsTheHardIronAndKeepsTheOtherValues) {
  const std::string turn = "/v1/users/alice/calibration/magnetometer:";
  ASSERT_EQ(call("PUT", "/v1/users/alice/calibration", R"({"declination_deg":2})").status, 200);
  EXPECT_EQ(call("POST", turn + "finish").status, 409);  // no turn started
  ASSERT_EQ(call("POST", turn + "start").status, 200);
  const Eigen::Vector3d offset(30, -20, 410);
  std::vector<pdr::RawSample> samples;
  for (int i = 0; i < 2000; ++i) {
    const double polar = std::acos(1 - 2 * (i + 0.5) / 2000), azimuth = i * 2.399963;  // a spiral over the sphere
    const Eigen::Vector3d field =
        47 * Eigen::Vector3d(std::sin(polar) * std::cos(azimuth), std::sin(polar) * std::sin(azimuth), std::cos(polar));
    samples.push_back({pdr::SensorType::Magnetometer, 0.01 * i, field + offset});
  }
  std::atomic<int> acked{0};
  std::uint64_t seq = 0;
  for (const auto& chunk : pdr::protocol::split_by_time(samples, 1.0)) {
    state_->session("alice", true)
        ->ingest({{"alice", "pixel", "turn", seq++, "", {chunk.begin(), chunk.end()}},
                  Transport::websocket,
                  std::chrono::steady_clock::now(),
                  [&](const pdr::protocol::Reply& r) { acked += r.ack.has_value(); }});
  }
  settle();
  store_->flush();
  ASSERT_EQ(acked.load(), static_cast<int>(seq));
  const auto r = call("POST", turn + "finish");
  ASSERT_EQ(r.status, 200) << r.body;
  const auto body = json::parse(r.body);
  EXPECT_EQ(body.at("revision"), 2);
  const auto& c = body.at("calibration");
  EXPECT_EQ(c.at("declination_deg"), 2);
  EXPECT_EQ(c.at("fitted_from").at("name"), "calibration turn");
  EXPECT_EQ(c.at("fitted_from").at("readings"), 2000);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(c.at("magnetometer").at("offset_ut")[k].get<double>(), offset[k], 0.5) << k;
  EXPECT_EQ(json::parse(call("GET", "/v1/users/alice").body).at("calibration_revision"), 2);
  EXPECT_EQ(call("POST", turn + "finish").status, 409);  // the turn is over

  // A turn with too little of the sphere in it says so and stores nothing.
  ASSERT_EQ(call("POST", turn + "start").status, 200);
  const auto failed = call("POST", turn + "finish");
  EXPECT_EQ(failed.status, 422);
  EXPECT_EQ(json::parse(failed.body).at("error"), "calibration_failed");
  EXPECT_EQ(json::parse(call("GET", "/v1/users/alice/calibration").body).at("revision"), 2);
}

// A phone held flat and turned round and round (0.5 rad/s about its z axis) with `offset_ut`
// of hard iron: the gyroscope's estimate pins the two horizontal components.
std::vector<pdr::RawSample> turning_phone(double t0_s, double seconds, const Eigen::Vector3d& offset_ut) {
  std::vector<pdr::RawSample> samples;
  for (int i = 0; i < static_cast<int>(seconds * 100); ++i) {
    const double t = t0_s + i / 100.0, yaw = 0.5 * (t - t0_s);
    const Eigen::Vector3d world(0, 20, -40);
    const Eigen::Vector3d device = Eigen::AngleAxisd(-yaw, Eigen::Vector3d::UnitZ()) * world;
    samples.push_back({pdr::SensorType::Accelerometer, t, {0, 0, 9.81}});
    samples.push_back({pdr::SensorType::Gyroscope, t, {0, 0, 0.5}});
    samples.push_back({pdr::SensorType::Magnetometer, t, device + offset_ut});
  }
  return samples;
}

namespace {

Config quick_takeover() {
  Config c;
  c.phone_takeover_s = 0.05;
  return c;
}

// Phones that take a user over from each other within a test's time.
using ServerRestPhonesTest = ServerRestWith<quick_takeover>;

}  // namespace

// What a phone taught the gyroscope's hard-iron estimate is kept per device: another phone
// learns its own, and the first one, back, starts from what it taught.
TEST_F(ServerRestPhonesTest, TheHardIronLearntIsKeptPerPhone) {
  std::uint64_t seq = 0;
  auto stream = [&](const std::string& device, const std::string& session, double t0_s, const Eigen::Vector3d& offset) {
    std::atomic<int> acked{0};
    int sent = 0;
    const auto samples = turning_phone(t0_s, 60, offset);
    for (const auto& chunk : pdr::protocol::split_by_time(samples, 1.0)) {
      state_->session("alice", true)
          ->ingest({{"alice", device, session, seq++, "", {chunk.begin(), chunk.end()}},
                    Transport::websocket,
                    std::chrono::steady_clock::now(),
                    [&](const pdr::protocol::Reply& r) {
                      acked += r.ack.has_value();
                      if (!r.ack) ADD_FAILURE() << r.error_code << ": " << r.detail;
                    }});
      ++sent;
    }
    settle();
    store_->flush();
    ASSERT_EQ(acked.load(), sent);
  };
  const Eigen::Vector3d first(40, -30, 0), second(-60, 10, 0);
  stream("phone-a", "a1", 0, first);
  EXPECT_EQ(call("GET", "/v1/users/alice/calibration").status, 404);  // learnt, not yet stored
  std::this_thread::sleep_for(std::chrono::milliseconds(100));        // phone-a goes quiet
  stream("phone-b", "b1", 100, second);                               // phone-a's is stored when phone-b takes over
  auto learnt = json::parse(call("GET", "/v1/users/alice/calibration").body).at("learnt");
  ASSERT_EQ(learnt.size(), 1u);
  EXPECT_EQ(learnt[0].at("device"), "phone-a");
  EXPECT_EQ(learnt[0].at("source"), "gyroscope");
  for (int k = 0; k < 2; ++k) EXPECT_NEAR(learnt[0].at("offset_ut")[k].get<double>(), first[k], 3.0) << k;

  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const auto a_again = {pdr::RawSample{pdr::SensorType::Accelerometer, 200, {0, 0, 9.81}}};
  state_->session("alice", true)
      ->ingest({{"alice", "phone-a", "a2", seq++, "", a_again},
                Transport::websocket,
                std::chrono::steady_clock::now(),
                nullptr});
  settle();
  store_->flush();
  const auto magnetometer = json::parse(call("GET", "/v1/users/alice").body).at("magnetometer");
  const auto offset = magnetometer.at("gyro_hard_iron").at("offset_ut");
  for (int k = 0; k < 2; ++k) EXPECT_NEAR(offset[k].get<double>(), first[k], 3.0) << "phone-a starts from its own";
  learnt = json::parse(call("GET", "/v1/users/alice/calibration").body).at("learnt");
  ASSERT_EQ(learnt.size(), 2u);
  EXPECT_EQ(learnt[1].at("device"), "phone-b");
  for (int k = 0; k < 2; ++k) EXPECT_NEAR(learnt[1].at("offset_ut")[k].get<double>(), second[k], 3.0) << k;
}

TEST_F(ServerRestTest, SessionsListAndSequenceCounters) {
  ingest(0);
  ingest(1);
  ingest(1);  // duplicate: acked, not processed again
  const auto sessions = json::parse(call("GET", "/v1/sessions").body).at("sessions");
  ASSERT_EQ(sessions.size(), 1u);
  EXPECT_EQ(sessions[0].at("user"), "alice");
  EXPECT_EQ(sessions[0].at("batches"), 2);
  EXPECT_EQ(sessions[0].at("duplicates"), 1);
  EXPECT_EQ(sessions[0].at("samples_in"), 2);
  EXPECT_EQ(state_->metrics().dropped(DropReason::duplicate), 1u);
}

// GET /v1/devices: what each device's stream brought and what was refused, in words.
TEST_F(ServerRestTest, DevicesCountWhatEachPhoneBroughtAndWhyItWasRefused) {
  ingest(1);
  ingest(2);
  // A batch far beyond the window of the next expected one is refused, and says so.
  std::atomic<bool> refused{false};
  pdr::protocol::IngestBatch far{"alice", "pixel", "walk",
                                 1000000, "",      {{pdr::SensorType::Accelerometer, 9, {0, 0, 9.8}}}};
  state_->session("alice", true)
      ->ingest({std::move(far), Transport::websocket, std::chrono::steady_clock::now(),
                [&](const pdr::protocol::Reply& r) { refused = !r.ack.has_value(); }});
  settle();
  ASSERT_TRUE(refused.load());
  const auto devices = json::parse(call("GET", "/v1/devices").body).at("devices");
  ASSERT_EQ(devices.size(), 1u);
  EXPECT_EQ(devices[0].at("device"), "pixel");
  EXPECT_EQ(devices[0].at("user"), "alice");
  EXPECT_EQ(devices[0].at("transport"), "websocket");
  EXPECT_EQ(devices[0].at("accepted"), 2);
  EXPECT_EQ(devices[0].at("refused"), 1);
  EXPECT_EQ(devices[0].at("last_error").get<std::string>().rfind("seq_out_of_window: ", 0), 0u) << devices[0];
}

TEST_F(ServerRestTest, ResetValidatesItsBody) {
  ingest(1);
  const auto bad = call("POST", "/v1/users/alice/reset", R"({"east_m":"x"})");
  EXPECT_EQ(bad.status, 400);
  EXPECT_EQ(json::parse(bad.body).at("detail"), "east_m: must be a finite number");
  const auto ok = call("POST", "/v1/users/alice/reset", R"({"east_m":5,"north_m":-2,"heading_deg":90})");
  ASSERT_EQ(ok.status, 200) << ok.body;
  EXPECT_EQ(json::parse(ok.body).at("start").at("heading_known"), true);
  EXPECT_EQ(json::parse(ok.body).at("start").at("floor"), 0);
}

// A reset's floor is the walk's until a barometer says otherwise; the status says which.
TEST_F(ServerRestTest, AResetSetsTheFloorTheStatusReports) {
  ingest(1);
  for (const char* bad : {R"({"floor":1.5})", R"({"floor":"2"})", R"({"floor":201})"}) {
    const auto refused = call("POST", "/v1/users/alice/reset", bad);
    EXPECT_EQ(refused.status, 400) << bad;
    EXPECT_EQ(json::parse(refused.body).at("detail").get<std::string>().rfind("floor: ", 0), 0u) << refused.body;
  }
  const auto ok = call("POST", "/v1/users/alice/reset", R"({"floor":-2})");
  ASSERT_EQ(ok.status, 200) << ok.body;
  EXPECT_EQ(json::parse(ok.body).at("start").at("floor"), -2);
  settle();
  const json floor = json::parse(call("GET", "/v1/users/alice").body).at("floor");
  EXPECT_EQ(floor, (json{{"number", -2}, {"source", "start"}, {"changes", 0}})) << floor;
}

// A fix is weighed against the walk, stored as a position and answered with what it did.
TEST_F(ServerRestTest, AFixPlacesTheWalkAndIsStoredAsItsPosition) {
  ingest(1);
  for (const char* bad :
       {R"({"east_m":1,"north_m":2})", R"({"east_m":1,"sigma_m":1})",
        R"({"east_m":1,"north_m":2,"lat_deg":3,"lon_deg":4,"sigma_m":1})", R"({"east_m":1,"north_m":2,"sigma_m":0})",
        R"({"east_m":"1","north_m":2,"sigma_m":1})", R"({"east_m":1,"north_m":2,"sigma_m":1,"floor":0.5})", "[1]"}) {
    EXPECT_EQ(call("POST", "/v1/users/alice/fix", bad).status, 400) << bad;
  }
  const auto no_origin = call("POST", "/v1/users/alice/fix", R"({"lat_deg":48.8,"lon_deg":2.3,"sigma_m":1})");
  EXPECT_EQ(no_origin.status, 409);
  EXPECT_EQ(json::parse(no_origin.body).at("error"), "no_geo_origin");
  EXPECT_EQ(call("POST", "/v1/users/nobody/fix", R"({"east_m":1,"north_m":2,"sigma_m":1})").status, 404);

  const auto placed = call("POST", "/v1/users/alice/fix", R"({"east_m":12,"north_m":-3,"sigma_m":1.5,"floor":2})");
  ASSERT_EQ(placed.status, 200) << placed.body;
  const json answer = json::parse(placed.body);
  EXPECT_EQ(answer.at("taken"), true);
  EXPECT_EQ(answer.at("inconsistent"), false);
  EXPECT_EQ(answer.at("position"), (json{{"east_m", 12.0}, {"north_m", -3.0}, {"sigma_m", 1.5}}));
  const json track = json::parse(call("GET", "/v1/users/alice/track").body).at("points");
  ASSERT_FALSE(track.empty());
  EXPECT_EQ(track.back().at("east_m"), 12.0);
  EXPECT_EQ(track.back().at("north_m"), -3.0);
  EXPECT_EQ(track.back().at("floor"), 2);
  EXPECT_EQ(track.back().at("steps"), 0);
  // UTC from the phone's clock mapped through the stream: the fix came just now.
  EXPECT_NEAR(track.back().at("t_unix_s").get<double>(), pdr::server::unix_now_s(), 60);
  // Without geo-origin CSV has the frame's columns only, and GPX cannot be placed.
  const auto csv = call("GET", "/v1/users/alice/track?format=csv");
  ASSERT_EQ(csv.status, 200);
  EXPECT_EQ(csv.content_type, "text/csv; charset=utf-8");
  EXPECT_EQ(csv.body.substr(0, csv.body.find('\n')), "t_s,x_m,y_m,heading_deg,length_m,steps,state,pose");
  EXPECT_EQ(call("GET", "/v1/users/alice/track?format=gpx").status, 409);
  // The walk has not moved since: a second fix 100 m off is beyond both uncertainties.
  const auto far = call("POST", "/v1/users/alice/fix", R"({"east_m":112,"north_m":-3,"sigma_m":1})");
  ASSERT_EQ(far.status, 200) << far.body;
  EXPECT_EQ(json::parse(far.body).at("inconsistent"), true);
  EXPECT_EQ(json::parse(far.body).at("taken"), true);
}

// A UTC span keeps the points whose t_unix_s lies in it, from inclusive and to exclusive, in ISO
// 8601 (percent-encoded or not) or Unix seconds.
TEST_F(ServerRestTest, TrackQueriesTakeAUtcSpan) {
  // Two fixes, each stored as a position at the newest sample's time: 0.01 s and 0.05 s. The later
  // batches come a while after: the first one's latency stays the least, and the mapping holds.
  ingest(1);
  ASSERT_EQ(call("POST", "/v1/users/alice/fix", R"({"east_m":1,"north_m":2,"sigma_m":1})").status, 200);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  for (std::uint64_t seq = 2; seq <= 5; ++seq) ingest(seq);
  ASSERT_EQ(call("POST", "/v1/users/alice/fix", R"({"east_m":3,"north_m":2,"sigma_m":1})").status, 200);
  const json all = json::parse(call("GET", "/v1/users/alice/track").body).at("points");
  ASSERT_EQ(all.size(), 2u);
  const double first_s = all.front().at("t_unix_s").get<double>();
  const double last_s = all.back().at("t_unix_s").get<double>();
  ASSERT_NEAR(last_s - first_s, 0.04, 1e-6);
  auto points = [&](const std::string& query) {
    const auto answer = call("GET", "/v1/users/alice/track?" + query);
    EXPECT_EQ(answer.status, 200) << query << ": " << answer.body;
    return json::parse(answer.body).at("points").size();
  };
  char between[32];
  std::snprintf(between, sizeof between, "%.3f", (first_s + last_s) / 2);
  EXPECT_EQ(points(std::string("to=") + between), 1u);
  EXPECT_EQ(points(std::string("from=") + between), 1u);
  EXPECT_EQ(points(std::string("from=") + between + "&to=" + between), 0u);
  const std::string hour_later = *pdr::protocol::iso_utc(last_s + 3600);
  EXPECT_EQ(points("from=" + hour_later), 0u);
  EXPECT_EQ(points("to=" + hour_later), all.size());
  std::string encoded = *pdr::protocol::iso_utc(last_s - 3600);
  for (std::size_t at; (at = encoded.find(':')) != std::string::npos;) encoded.replace(at, 1, "%3A");
  EXPECT_EQ(points("from=" + encoded + "&to=" + hour_later), all.size());
  for (const char* bad : {"from=yesterday", "to=2026-12-25T13:00:00", "from=-5"}) {
    const auto refused = call("GET", std::string("/v1/users/alice/track?") + bad);
    EXPECT_EQ(refused.status, 400) << bad;
  }
}

TEST_F(ServerRestTest, UnknownAndMalformedTargets) {
  ingest(1);
  EXPECT_EQ(call("GET", "/v1/users/nobody").status, 404);
  EXPECT_EQ(call("GET", "/v1/users/a%20b").status, 400);
  EXPECT_EQ(call("GET", "/nothing").status, 404);
  EXPECT_EQ(call("GET", "/v1/users/alice/track?since=-3").status, 400);
  EXPECT_EQ(call("GET", "/v1/users/alice/track?format=kml").status, 400);
}

// A user pdrd never met is 404 on every path, and asking does not make one up: only an
// uploaded calibration may come before the first walk.
TEST_F(ServerRestTest, UnknownUsersAre404EverywhereAndStayUnknown) {
  for (const auto& [method, path] :
       std::vector<std::pair<std::string, std::string>>{{"GET", "/v1/users/ghost"},
                                                        {"GET", "/v1/users/ghost/track"},
                                                        {"GET", "/v1/users/ghost/calibration"},
                                                        {"POST", "/v1/users/ghost/reset"},
                                                        {"POST", "/v1/users/ghost/calibration/magnetometer:start"},
                                                        {"POST", "/v1/users/ghost/calibration/magnetometer:finish"}}) {
    const auto r = call(method, path);
    EXPECT_EQ(r.status, 404) << method << " " << path << ": " << r.body;
  }
  EXPECT_FALSE(state_->session("ghost", false));
  EXPECT_EQ(json::parse(call("GET", "/v1/sessions").body).at("sessions").size(), 0u);
  EXPECT_EQ(call("PUT", "/v1/users/ghost/calibration", R"({"declination_deg":1})").status, 200);
  EXPECT_EQ(call("GET", "/v1/users/ghost").status, 200);
}

// DELETE /v1/users/{id}: what pdrd holds of the user, in memory and in the store, is gone;
// the user is then as unknown as one never met, and a phone that streams again starts anew.
TEST_F(ServerRestTest, DeletingAUserLeavesNothingOfIt) {
  ingest(1);
  ASSERT_EQ(call("PUT", "/v1/users/alice/calibration", R"({"declination_deg":1})").status, 200);
  pdr::PositionEvent p;
  p.t_s = 1;
  store_->submit({"alice",
                  {{0, p.t_s, pdr::protocol::serialize_event("alice", p)}},
                  std::nullopt,
                  std::nullopt,
                  nullptr,
                  std::nullopt});
  store_->submit({"bob",
                  {{0, p.t_s, pdr::protocol::serialize_event("bob", p)}},
                  std::nullopt,
                  PhoneCursor{"b", "x", 1, 1, 0, 0, 0, 1},
                  nullptr,
                  std::nullopt});
  store_->flush();
  ASSERT_EQ(json::parse(call("GET", "/v1/users/alice/track").body).at("points").size(), 1u);

  const auto deleted = call("DELETE", "/v1/users/alice");
  ASSERT_EQ(deleted.status, 200) << deleted.body;
  EXPECT_EQ(json::parse(deleted.body).at("deleted"), true);
  EXPECT_FALSE(store_->cursor("alice"));
  EXPECT_FALSE(store_->calibration("alice"));
  EXPECT_FALSE(store_->snapshot("alice"));
  EXPECT_FALSE(store_->last_point("alice"));
  EXPECT_EQ(call("GET", "/v1/users/alice").status, 404);
  EXPECT_EQ(call("GET", "/v1/users/alice/track").status, 404);
  EXPECT_EQ(call("DELETE", "/v1/users/alice").status, 404);
  const auto sessions = json::parse(call("GET", "/v1/sessions").body).at("sessions");
  ASSERT_EQ(sessions.size(), 1u);  // bob's data is untouched
  EXPECT_EQ(json::parse(call("GET", "/v1/users").body).at("users"), sessions);
  EXPECT_EQ(sessions[0].at("user"), "bob");
  EXPECT_TRUE(store_->last_point("bob"));

  ingest(7);  // the phone goes on: a new walk of a user pdrd knows again
  const auto again = json::parse(call("GET", "/v1/users/alice").body);
  EXPECT_EQ(again.at("batches"), 1);
  EXPECT_EQ(again.at("calibration_revision"), 0);
}

// RFC 9110: 405 says what is allowed; HEAD is GET without the body (the HTTP session drops
// it); a WebSocket path asked over plain HTTP is 426 with the protocol to upgrade to.
TEST_F(ServerRestTest, MethodsFollowHttpConventions) {
  ingest(1);
  const auto put_track = call("PUT", "/v1/users/alice/track");
  EXPECT_EQ(put_track.status, 405);
  EXPECT_EQ(put_track.headers, (std::vector<std::pair<std::string, std::string>>{{"Allow", "GET, HEAD"}}));
  EXPECT_EQ(call("PUT", "/v1/users/alice").headers.at(0).second, "GET, HEAD, DELETE");
  const auto delete_calibration = call("DELETE", "/v1/users/alice/calibration");
  EXPECT_EQ(delete_calibration.status, 405);
  EXPECT_EQ(delete_calibration.headers.at(0).second, "GET, HEAD, PUT");
  EXPECT_EQ(call("GET", "/v1/users/alice/reset").headers.at(0).second, "POST");
  EXPECT_EQ(call("POST", "/healthz").headers.at(0).second, "GET, HEAD");

  const auto get = call("GET", "/v1/users/alice"), head = call("HEAD", "/v1/users/alice");
  EXPECT_EQ(head.status, 200);
  EXPECT_EQ(head.body, get.body);
  EXPECT_EQ(call("HEAD", "/v1/sessions").status, 200);

  for (const std::string path : {"/v1/subscribe", "/v1/ingest?token=x"}) {
    const auto r = call("GET", path);
    EXPECT_EQ(r.status, 426) << path;
    EXPECT_EQ(r.headers.at(0), (std::pair<std::string, std::string>{"Upgrade", "websocket"}));
  }
}

// One rule for trailing slashes: ignored on every path; an empty segment names nothing.
TEST_F(ServerRestTest, TrailingSlashesAreIgnoredEverywhere) {
  ingest(1);
  for (const std::string path : {"/healthz/", "/v1/sessions/", "/v1/users/alice/", "/v1/users/alice/track/"}) {
    EXPECT_EQ(call("GET", path).status, 200) << path;
  }
  EXPECT_EQ(call("GET", "/v1//sessions").status, 404);
  EXPECT_EQ(call("GET", "/v1/users//track").status, 404);
}

// retention-days: what was stored longer ago is deleted when the store opens (and hourly);
// a database from before points were dated keeps them, dated at the upgrade.
TEST(StoreRetentionTest, PointsOlderThanTheRetentionAreDeletedAndOldDatabasesAreDatedNow) {
  const auto dir = temp_dir();
  const auto sql = [&](const std::string& statement) {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open((dir / "pdrd.sqlite3").c_str(), &db), SQLITE_OK);
    EXPECT_EQ(sqlite3_exec(db, statement.c_str(), nullptr, nullptr, nullptr), SQLITE_OK) << sqlite3_errmsg(db);
    sqlite3_close(db);
  };
  // A database of the old layout, with one point.
  sql("CREATE TABLE tracks(id INTEGER PRIMARY KEY, user TEXT NOT NULL, t_s REAL NOT NULL, event TEXT NOT NULL);"
      "INSERT INTO tracks(user, t_s, event) VALUES('old', 1, '{}');");
  {
    Store store(dir, std::chrono::milliseconds(1), Durability::process_crash, 30);
    store.flush();
    EXPECT_TRUE(store.last_point("old"));  // dated at the upgrade, not 1970
    // It had no UTC: read whole, and in no span of time.
    EXPECT_EQ(store.track("old", 0, 10).size(), 1u);
    EXPECT_TRUE(store.track("old", 0, 10, TimeRange{0.0, std::nullopt}).empty());
    store.submit({"alice",
                  {{0, 1, "{}"}, {0, 2, "{}"}},
                  std::nullopt,
                  PhoneCursor{"s", "d", 3, 3, 0, 0, 0, 2},
                  nullptr,
                  std::nullopt});
    store.submit({"bob", {{0, 1, "{}"}}, std::nullopt, std::nullopt, nullptr, std::nullopt});
    store.flush();
  }
  // Forty days pass for alice's first point and her cursor.
  sql("UPDATE tracks SET stored_unix_s = stored_unix_s - 40 * 86400 WHERE user = 'alice' AND t_s = 1;"
      "UPDATE cursors SET updated_unix_s = updated_unix_s - 40 * 86400 WHERE user = 'alice';");
  {
    Store store(dir, std::chrono::milliseconds(1), Durability::process_crash, 30);
    store.flush();
    const auto alice = store.track("alice", 0, 10);
    ASSERT_EQ(alice.size(), 1u);
    EXPECT_EQ(alice[0].t_s, 2);
    EXPECT_FALSE(store.cursor("alice"));
    EXPECT_EQ(store.track("bob", 0, 10).size(), 1u);
    EXPECT_TRUE(store.last_point("old"));
    EXPECT_EQ(store.stats().purged, 2u);
  }
  {
    Store keep_all(dir, std::chrono::milliseconds(1));  // retention 0: nothing is purged
    keep_all.flush();
    EXPECT_EQ(keep_all.stats().purged, 0u);
  }
  std::filesystem::remove_all(dir);
}

// The phone cursor is written in the batch's own transaction: the last one of a user wins.
TEST_F(ServerRestTest, TheStoreKeepsTheLastPhoneCursorOfEachUser) {
  EXPECT_FALSE(store_->cursor("alice"));
  store_->submit({"alice", {}, std::nullopt, PhoneCursor{"s1", "pixel", 7, 7, 0, 0, 0, 3}, nullptr, std::nullopt});
  store_->submit({"alice", {}, std::nullopt, PhoneCursor{"s1", "pixel", 8, 8, 1, 2, 3, 4}, nullptr, std::nullopt});
  store_->submit({"bob", {}, std::nullopt, PhoneCursor{"b", "x", 1, 1, 0, 0, 0, 0}, nullptr, std::nullopt});
  store_->flush();
  const auto c = store_->cursor("alice");
  ASSERT_TRUE(c);
  EXPECT_EQ(c->phone_session, "s1");
  EXPECT_EQ(c->device, "pixel");
  EXPECT_EQ(c->next_seq, 8u);
  EXPECT_EQ(c->released, 8u);
  EXPECT_EQ(c->duplicates, 1u);
  EXPECT_EQ(c->lost, 2u);
  EXPECT_EQ(c->reordered, 3u);
  EXPECT_EQ(c->positions, 4u);
  EXPECT_EQ(store_->cursor("bob")->next_seq, 1u);
}

TEST_F(ServerRestTest, TrackPagesThroughStoredPoints) {
  std::atomic<int> committed{0};
  for (int i = 0; i < 5; ++i) {
    pdr::PositionEvent p;
    p.t_s = i;
    p.east_m = i * 0.5;
    p.north_m = 1.0;
    store_->submit({"alice",
                    {{0, p.t_s, pdr::protocol::serialize_event("alice", p)}},
                    std::nullopt,
                    std::nullopt,
                    [&](bool ok) { committed += ok; },
                    std::nullopt});
  }
  store_->flush();
  ASSERT_EQ(committed.load(), 5);
  const auto all = json::parse(call("GET", "/v1/users/alice/track").body);
  ASSERT_EQ(all.at("points").size(), 5u);
  EXPECT_EQ(all.at("points")[4].at("east_m"), 2.0);
  const auto since = all.at("points")[2].at("id").get<std::int64_t>();
  const auto rest = json::parse(call("GET", "/v1/users/alice/track?since=" + std::to_string(since)).body);
  ASSERT_EQ(rest.at("points").size(), 2u);
  EXPECT_EQ(rest.at("points")[0].at("t_s"), 3.0);
  // Without the site's position there is no WGS-84 to give.
  EXPECT_EQ(call("GET", "/v1/users/alice/track?format=geojson").status, 409);
}

namespace {

Config at_the_equator() {
  Config c;
  c.geo_origin = pdr::GeoPoint{0.0, 0.0};
  return c;
}

using ServerRestGeoTest = ServerRestWith<at_the_equator>;

}  // namespace

TEST_F(ServerRestGeoTest, GeoJsonTrackIsInWgs84AroundTheSiteOrigin) {
  std::atomic<int> committed{0};
  pdr::PositionEvent p;
  p.t_s = 1;
  p.east_m = 100;
  p.north_m = 50;
  store_->submit({"alice",
                  {{0, p.t_s, pdr::protocol::serialize_event("alice", p)}},
                  std::nullopt,
                  std::nullopt,
                  [&](bool ok) { committed += ok; },
                  std::nullopt});
  store_->flush();
  ASSERT_EQ(committed.load(), 1);
  const auto geo = call("GET", "/v1/users/alice/track?format=geojson");
  ASSERT_EQ(geo.status, 200);
  EXPECT_EQ(geo.content_type, "application/geo+json");
  const auto doc = json::parse(geo.body);
  EXPECT_EQ(doc.at("complete"), true);
  const auto line = doc.at("features")[0].at("geometry");
  EXPECT_EQ(line.at("type"), "LineString");
  // At the equator a metre east is 1/6378137 rad of longitude (equatorial radius) and a
  // metre north 1/6335439 rad of latitude (meridional radius): [lon, lat] in degrees.
  const auto point = line.at("coordinates")[0];
  EXPECT_NEAR(point[0].get<double>(), 100.0 / 6378137.0 * 180.0 / M_PI, 1e-8);
  EXPECT_NEAR(point[1].get<double>(), 50.0 / 6335439.0 * 180.0 / M_PI, 1e-8);
}

// A fix in WGS-84 is placed on the site frame through geo-origin.
TEST_F(ServerRestGeoTest, AFixInDegreesLandsOnTheSiteFrame) {
  ingest(1);
  const double lon = 100.0 / 6378137.0 * 180.0 / M_PI, lat = 50.0 / 6335439.0 * 180.0 / M_PI;
  const auto placed =
      call("POST", "/v1/users/alice/fix", json{{"lat_deg", lat}, {"lon_deg", lon}, {"sigma_m", 2.0}}.dump());
  ASSERT_EQ(placed.status, 200) << placed.body;
  const json position = json::parse(placed.body).at("position");
  EXPECT_NEAR(position.at("east_m").get<double>(), 100.0, 1e-3);
  EXPECT_NEAR(position.at("north_m").get<double>(), 50.0, 1e-3);
  // The track in GPX and placed CSV, their paging cursor in headers.
  const auto gpx = call("GET", "/v1/users/alice/track?format=gpx");
  ASSERT_EQ(gpx.status, 200);
  EXPECT_EQ(gpx.content_type, "application/gpx+xml");
  EXPECT_NE(gpx.body.find("<trkpt lat=\""), std::string::npos) << gpx.body;
  EXPECT_NE(gpx.body.find("<time>20"), std::string::npos) << gpx.body;
  EXPECT_NE(
      std::find(gpx.headers.begin(), gpx.headers.end(), std::pair<std::string, std::string>{"X-Complete", "true"}),
      gpx.headers.end());
  const auto csv = call("GET", "/v1/users/alice/track?format=csv");
  ASSERT_EQ(csv.status, 200);
  EXPECT_EQ(csv.body.substr(0, csv.body.find('\n')),
            "t_s,x_m,y_m,heading_deg,length_m,steps,state,pose,lat_deg,lon_deg,floor,t_unix_s");
}

namespace {

Config with_tokens() {
  Config c;
  c.phone_tokens = {"phone1"};
  c.dashboard_tokens = {"dash1"};
  c.admin_token = "admin1";
  return c;
}

using ServerRestAuthTest = ServerRestWith<with_tokens>;

}  // namespace

TEST_F(ServerRestAuthTest, ReadsNeedADashboardTokenAndWritesTheAdminToken) {
  EXPECT_EQ(call("GET", "/healthz").status, 200);  // probes need no token
  EXPECT_EQ(call("GET", "/metrics", "", "dash1").status, 200);
  EXPECT_EQ(call("GET", "/v1/sessions?token=dash1").status, 200);
  EXPECT_EQ(call("PUT", "/v1/users/alice/calibration", "{}", "admin1").status, 200);
  EXPECT_EQ(call("GET", "/v1/users/alice/calibration", "", "admin1").status, 200);
  EXPECT_TRUE(state_->authorized(Role::phone, "phone1"));
  EXPECT_FALSE(state_->authorized(Role::phone, "dash1"));
}

// RFC 9110 15.5.2 and 15.5.4: no credentials pdrd knows is 401 with the scheme to use; a
// token it knows without the right is 403, which another try with the same token will not mend.
TEST_F(ServerRestAuthTest, UnknownCredentialsAre401AndTooFewRights403) {
  const std::vector<std::pair<std::string, std::string>> challenge{{"WWW-Authenticate", "Bearer realm=\"pdrd\""}};
  for (const std::string token : {"", "wrong"}) {
    const auto r = call("GET", "/metrics", "", token);
    EXPECT_EQ(r.status, 401) << token;
    EXPECT_EQ(r.headers, challenge);
  }
  const auto phone_reads = call("GET", "/v1/sessions", "", "phone1");
  EXPECT_EQ(phone_reads.status, 403);
  EXPECT_TRUE(phone_reads.headers.empty());
  EXPECT_EQ(call("PUT", "/v1/users/alice/calibration", "{}", "dash1").status, 403);
  EXPECT_EQ(call("PUT", "/v1/users/alice/calibration", "{}", "phone1").status, 403);
  EXPECT_EQ(call("PUT", "/v1/users/alice/calibration", "{}").headers, challenge);
  ASSERT_EQ(call("PUT", "/v1/users/alice/calibration", "{}", "admin1").status, 200);
  EXPECT_EQ(call("DELETE", "/v1/users/alice", "", "dash1").status, 403);
  EXPECT_EQ(call("DELETE", "/v1/users/alice", "", "admin1").status, 200);
}

// RFC 7235: the scheme is case-insensitive. A request with two credentials is let in by
// either: a stale header must not lock out a right ?token=.
TEST_F(ServerRestAuthTest, AnyCaseOfBearerAndEitherCredentialWill) {
  auto get = [&](const std::string& target, const std::string& authorization) {
    return handle_request(*state_, {"GET", target, "", authorization}).status;
  };
  EXPECT_EQ(get("/v1/sessions", "bearer dash1"), 200);
  EXPECT_EQ(get("/v1/sessions", "BEARER dash1"), 200);
  EXPECT_EQ(get("/v1/sessions?token=dash1", "Bearer wrong"), 200);
  EXPECT_EQ(get("/v1/sessions?token=wrong", "Bearer dash1"), 200);
  EXPECT_EQ(get("/v1/sessions?token=wrong", "Bearer wrong"), 401);
  EXPECT_EQ(get("/v1/sessions?token=phone1", "Bearer wrong"), 403);
  EXPECT_EQ(get("/v1/sessions", "Basic dash1"), 401);
  EXPECT_EQ(request_tokens("", "/v1/sessions"), std::vector<std::string>{""});
}

namespace {

// A 100 m square floor at 48 N 11 E with one shop in its south-west corner; the site says where
// it is, so the floor's frame is the site's.
std::string square_site(int floor = 0) {
  const json plan = {
      {"type", "FeatureCollection"},
      {"features",
       {{{"type", "Feature"},
         {"geometry",
          {{"type", "Polygon"},
           {"coordinates", {{{11.0, 48.0}, {11.00134, 48.0}, {11.00134, 48.0009}, {11.0, 48.0009}}}}}}},
        {{"type", "Feature"},
         {"geometry",
          {{"type", "Polygon"},
           {"coordinates", {{{11.0001, 48.0001}, {11.0002, 48.0001}, {11.0002, 48.0002}, {11.0001, 48.0002}}}}}}}}}};
  return json{{"name", "Square"},
              {"origin", {{"lat_deg", 48.0}, {"lon_deg", 11.0}}},
              {"default_floor", floor},
              {"floors", {{{"number", floor}, {"name", "Ground"}, {"plan", plan}}, {{"number", floor + 1}}}}}
      .dump();
}

}  // namespace

TEST_F(ServerRestTest, SitesArePutListedServedAndDeleted) {
  EXPECT_EQ(call("GET", "/v1/sites").body, R"({"sites":[]})");
  const auto put = call("PUT", "/v1/sites/square", square_site());
  ASSERT_EQ(put.status, 200) << put.body;
  const json summary = json::parse(put.body);
  EXPECT_EQ(summary.at("id"), "square");
  EXPECT_EQ(summary.at("floors"), json::parse(R"([{"number":0,"name":"Ground","plan":true,"rooms":1},
                                                  {"number":1,"name":"","plan":false,"rooms":0}])"));
  EXPECT_EQ(json::parse(call("GET", "/v1/sites").body).at("sites"), json::array({summary}));
  const json doc = json::parse(call("GET", "/v1/sites/square").body);
  EXPECT_EQ(doc.at("origin"), (json{{"lat_deg", 48.0}, {"lon_deg", 11.0}}));
  EXPECT_EQ(doc.at("floors")[0].at("plan").at("type"), "FeatureCollection");
  // The floor as the dashboard draws it: metres east/north of the origin.
  const auto floor = call("GET", "/v1/sites/square/floors/0");
  ASSERT_EQ(floor.status, 200) << floor.body;
  const json drawn = json::parse(floor.body);
  EXPECT_EQ(drawn.at("outline")[0][0], (json{0.0, 0.0}));
  EXPECT_NEAR(drawn.at("outline")[0][1][0].get<double>(), 100.0, 0.5);
  EXPECT_EQ(drawn.at("rooms").size(), 1u);
  EXPECT_EQ(call("GET", "/v1/sites/square/floors/1").status, 200);  // a floor without a plan: nothing drawn
  for (const char* missing : {"/v1/sites/square/floors/7", "/v1/sites/square/floors/x", "/v1/sites/nowhere"}) {
    EXPECT_EQ(call("GET", missing).status, 404) << missing;
  }
  EXPECT_EQ(call("GET", "/v1/sites/a%20b").status, 400);
  const auto bad = call("PUT", "/v1/sites/square", R"({"origin":{"lat_deg":95,"lon_deg":0}})");
  EXPECT_EQ(bad.status, 400);
  EXPECT_EQ(json::parse(bad.body).at("error"), "bad_site");
  EXPECT_EQ(json::parse(call("GET", "/v1/sites/square").body).at("origin").at("lat_deg"), 48.0) << "kept";
  EXPECT_EQ(call("POST", "/v1/sites/square").status, 405);

  // Stored: a restarted pdrd has it.
  state_->drop_sessions();
  state_ = std::make_unique<SharedState>(config_, *store_, io_);
  EXPECT_EQ(call("GET", "/v1/sites/square").status, 200);
  EXPECT_EQ(call("DELETE", "/v1/sites/square").status, 200);
  EXPECT_EQ(call("DELETE", "/v1/sites/square").status, 404);
  state_ = std::make_unique<SharedState>(config_, *store_, io_);
  EXPECT_EQ(call("GET", "/v1/sites/square").status, 404);
}

// A fix at the site's door places the user in it: every position then carries the site and its
// latitude/longitude, and the exports place the track by them, without geo-origin.
TEST_F(ServerRestTest, AUserInASiteHasLatLonInEveryPositionAndExport) {
  ingest(1);
  ASSERT_EQ(call("PUT", "/v1/sites/square", square_site(2)).status, 200);
  EXPECT_EQ(call("POST", "/v1/users/alice/fix", R"({"east_m":1,"north_m":2,"sigma_m":1,"site":"nowhere"})").status,
            404);
  EXPECT_EQ(call("POST", "/v1/users/alice/reset", R"({"site":"a b"})").status, 400);
  const pdr::GeoPoint door = pdr::to_geographic({48.0, 11.0}, {60.0, 30.0});
  const auto fixed =
      call("POST", "/v1/users/alice/fix",
           json{{"lat_deg", door.lat_deg}, {"lon_deg", door.lon_deg}, {"sigma_m", 1}, {"site", "square"}}.dump());
  ASSERT_EQ(fixed.status, 200) << fixed.body;
  EXPECT_NEAR(json::parse(fixed.body).at("position").at("east_m").get<double>(), 60.0, 1e-6);
  const json user = json::parse(call("GET", "/v1/users/alice").body);
  EXPECT_EQ(user.at("site"), "square");
  EXPECT_EQ(user.at("floor").at("number"), 2) << "the site's default floor, as the fix named none";
  const json point = json::parse(call("GET", "/v1/users/alice/track").body).at("points").back();
  EXPECT_EQ(point.at("site"), "square");
  // Floor 2 has a plan: the position is the map matcher's, started on the fix, the pipeline's
  // own beside it; its degrees are its site-frame metres placed.
  EXPECT_NEAR(point.at("raw_east_m").get<double>(), 60.0, 1e-6);
  const pdr::GeoPoint placed =
      pdr::to_geographic({48.0, 11.0}, {point.at("east_m").get<double>(), point.at("north_m").get<double>()});
  EXPECT_EQ(point.at("lat_deg").get<double>(), placed.lat_deg);
  EXPECT_EQ(point.at("lon_deg").get<double>(), placed.lon_deg);
  EXPECT_LT(pdr::to_local(door, placed).norm(), 0.3);
  EXPECT_EQ(point.at("floor"), 2);
  // The exports place it exactly where the stored point says.
  const auto geo = call("GET", "/v1/users/alice/track?format=geojson");
  ASSERT_EQ(geo.status, 200) << geo.body;
  const json feature = json::parse(geo.body).at("features").back();
  EXPECT_EQ(feature.at("geometry").at("coordinates"), (json{point.at("lon_deg"), point.at("lat_deg")}));
  EXPECT_EQ(feature.at("properties").at("site"), "square");
  const auto csv = call("GET", "/v1/users/alice/track?format=csv");
  EXPECT_NE(csv.body.find("lat_deg,lon_deg,floor,t_unix_s"), std::string::npos) << csv.body;
  EXPECT_EQ(call("GET", "/v1/users/alice/track?format=gpx").status, 200);
  // A later fix in degrees without a site is in the user's site.
  const pdr::GeoPoint shop = pdr::to_geographic({48.0, 11.0}, {62.0, 30.0});
  const auto again = call("POST", "/v1/users/alice/fix",
                          json{{"lat_deg", shop.lat_deg}, {"lon_deg", shop.lon_deg}, {"sigma_m", 1}}.dump());
  ASSERT_EQ(again.status, 200) << again.body;
  EXPECT_FALSE(json::parse(again.body).at("inconsistent").get<bool>());
}

namespace {

// pdrd.conf's sites and default-site: every user walks in the site from the start.
Config with_site_file() {
  const auto dir = temp_dir();
  json site = json::parse(square_site());
  const json plan = site["floors"][0]["plan"];
  site["floors"][0].erase("plan");
  site["floors"][0]["plan_file"] = "plans/ground.geojson";
  std::filesystem::create_directories(dir / "plans");
  std::ofstream(dir / "plans" / "ground.geojson") << plan.dump();
  std::ofstream(dir / "square.json") << site.dump();
  Config config;
  config.sites = {"square=" + (dir / "square.json").string()};
  config.default_site = "square";
  return config;
}

using ServerRestSiteFileTest = ServerRestWith<with_site_file>;

}  // namespace

TEST_F(ServerRestSiteFileTest, TheDefaultSitePlacesEveryUserFromTheStart) {
  const json summary = json::parse(call("GET", "/v1/sites").body).at("sites");
  ASSERT_EQ(summary.size(), 1u);
  EXPECT_EQ(summary[0].at("floors")[0].at("rooms"), 1);
  ingest(1);
  EXPECT_EQ(json::parse(call("GET", "/v1/users/alice").body).at("site"), "square");
  ASSERT_EQ(call("POST", "/v1/users/alice/fix", R"({"east_m":10,"north_m":20,"sigma_m":1})").status, 200);
  const json point = json::parse(call("GET", "/v1/users/alice/track").body).at("points").back();
  const pdr::GeoPoint want = pdr::to_geographic({48.0, 11.0}, {10.0, 20.0});
  const pdr::GeoPoint got{point.at("lat_deg").get<double>(), point.at("lon_deg").get<double>()};
  EXPECT_LT(pdr::to_local(want, got).norm(), 0.3) << "matched on the ground floor's plan, around the fix";
  EXPECT_EQ(point.at("site"), "square");
}

TEST(ServerSiteConfigTest, ASiteFileThatIsNotASiteStopsPdrdNamingIt) {
  const auto dir = temp_dir();
  std::ofstream(dir / "bad.json") << R"({"floors":[{"number":0,"plan_file":"missing.geojson"}]})";
  Config config;
  config.sites = {"bad=" + (dir / "bad.json").string()};
  Store store(dir, std::chrono::milliseconds(1));
  IoContexts io(1);
  try {
    SharedState state(config, store, io);
    ADD_FAILURE() << "started with a site whose plan is missing";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("missing.geojson"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

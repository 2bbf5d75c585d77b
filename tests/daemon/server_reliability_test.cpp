// The real pdrd on loopback against what a crash, a confused phone or a hostile one does
// (protocol/WIRE_PROTOCOL.md, "What an ack means"): an ack means committed, across a kill -9;
// a re-sent batch still held is not acknowledged early; one absurd seq cannot void a
// session; one phone session streams for a user at a time; the user limit refuses clearly.
#include <gtest/gtest.h>
#include <sys/mount.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <numbers>
#include <set>

#include "tests/support/daemon_fixture.hpp"

using namespace std::chrono_literals;
using namespace pdr::test;
using nlohmann::json;
using pdr::protocol::IngestBatch;

namespace {

std::string drops(const std::string& reason) { return "pdrd_drops_total{reason=\"" + reason + "\"}"; }

// The session took `batches` batches, each once (no gap counted), and stored each position
// once; returns how many it stored.
std::size_t expect_each_batch_processed_once(const Daemon& daemon, const std::string& user, std::size_t batches) {
  const json status = daemon.get_json("/v1/users/" + user);
  EXPECT_EQ(status.at("batches"), batches) << "some batch was processed twice, or not at all";
  EXPECT_EQ(status.at("lost"), 0);
  const auto track = stored_track(daemon, user);
  EXPECT_EQ(status.at("positions"), track.size());
  std::set<double> times;
  for (const auto& p : track) EXPECT_TRUE(times.insert(p.at("t_s").get<double>()).second) << "stored twice: " << p;
  return track.size();
}

std::optional<pdr::protocol::Reply> udp_reply(pdr::client::UdpClient& udp, std::chrono::milliseconds timeout) {
  const auto datagram = udp.receive(timeout);
  if (!datagram) return std::nullopt;
  const auto payload = pdr::protocol::open_datagram(*datagram);
  if (!payload) throw std::runtime_error(payload.error.detail);
  const auto reply = pdr::protocol::parse_reply(*payload.value);
  if (!reply) throw std::runtime_error("bad reply: " + std::string(*payload.value));
  return *reply.value;
}

}  // namespace

// Snapshots are rare here (every 1000 s): only the phone cursor committed with each batch
// can tell the restarted daemon where the phone session stood.
TEST(ServerReliabilityTest, AcknowledgedBatchesSurviveKillNineAndComeBackAsDuplicates) {
  const auto dir = fresh_dir("pdrd-kill9");
  Daemon daemon(dir, {"--snapshot-interval-s=1000"});
  const auto batches = make_batches("dora", walk(20));  // 40 batches
  const std::size_t before_kill = 25;
  {
    Phone phone(daemon);
    for (std::size_t i = 0; i < before_kill; ++i) EXPECT_FALSE(phone.send(batches[i]).duplicate);
  }
  const auto track_before = stored_track(daemon, "dora");
  ASSERT_FALSE(track_before.empty());
  daemon.kill_now(SIGKILL);
  daemon.start();

  // Before the phone is back, the restarted daemon knows the user from the store.
  const json idle = daemon.get_json("/v1/users/dora");
  EXPECT_EQ(idle.at("live"), false);
  EXPECT_EQ(idle.at("next_seq"), before_kill);
  EXPECT_EQ(idle.at("positions"), track_before.size());
  json last = track_before.back();
  last.erase("id");
  EXPECT_EQ(idle.at("last_position"), last);
  EXPECT_EQ(idle.at("mode").at("state"), "Walking");
  const auto sessions = daemon.get_json("/v1/sessions").at("sessions");
  ASSERT_EQ(sessions.size(), 1u);
  EXPECT_EQ(sessions[0].at("user"), "dora");

  Phone phone(daemon);
  // The phone never saw some acks and re-sends the last few: every one is known.
  for (std::size_t i = before_kill - 5; i < before_kill; ++i) {
    EXPECT_TRUE(phone.send(batches[i]).duplicate) << "batch " << i << " processed twice";
  }
  EXPECT_EQ(stored_track(daemon, "dora"), track_before);
  for (std::size_t i = before_kill; i < batches.size(); ++i) EXPECT_FALSE(phone.send(batches[i]).duplicate);

  const json status = daemon.get_json("/v1/users/dora");
  EXPECT_EQ(status.at("next_seq"), batches.size());
  EXPECT_EQ(status.at("batches"), batches.size());  // the counters go on across the crash
  EXPECT_EQ(status.at("duplicates"), 5);
  EXPECT_EQ(status.at("lost"), 0);
  const auto track = stored_track(daemon, "dora");
  EXPECT_EQ(status.at("positions"), track.size());
  std::set<double> times;
  for (const auto& p : track) EXPECT_TRUE(times.insert(p.at("t_s").get<double>()).second) << "stored twice: " << p;
  EXPECT_GT(track.size(), track_before.size());
  std::filesystem::remove_all(dir);
}

// A snapshot goes with every batch that gives a position: after a kill -9 the walk goes on
// from the last position stored, not from the start.
TEST(ServerReliabilityTest, AfterKillNineTheWalkGoesOnFromTheLastStoredPosition) {
  const auto dir = fresh_dir("pdrd-kill9-walk");
  Daemon daemon(dir, {"--snapshot-interval-s=1000"});
  const auto batches = make_batches("eve", walk(20));
  {
    Phone phone(daemon);
    for (std::size_t i = 0; i < 25; ++i) phone.send(batches[i]);
  }
  const auto last = stored_track(daemon, "eve").back();
  daemon.kill_now(SIGKILL);
  daemon.start();
  Phone phone(daemon);
  for (std::size_t i = 25; i < batches.size(); ++i) phone.send(batches[i]);
  const auto track = stored_track(daemon, "eve");
  const auto next = std::find(track.begin(), track.end(), last) + 1;
  ASSERT_NE(next, track.end());
  const double step = std::hypot(next->at("east_m").get<double>() - last.at("east_m").get<double>(),
                                 next->at("north_m").get<double>() - last.at("north_m").get<double>());
  EXPECT_LT(step, 2.0) << "the walk jumped from " << last << " to " << *next;
  std::filesystem::remove_all(dir);
}

// A clean stop (SIGTERM) saves each walk's whole pipeline: after the restart the track is the
// one a daemon never stopped gives, position for position, and the state saved is gone once
// the walk has moved on from it.
TEST(ServerReliabilityTest, AfterACleanRestartMidWalkTheTrackIsTheUninterruptedOne) {
  const auto batches = make_batches("ida", walk(30));
  const std::size_t before_stop = batches.size() / 2 + 1;
  // Ids and UTC differ between two runs (UTC is mapped from when pdrd received each batch); every
  // point must still have its UTC.
  auto without_ids = [](std::vector<json> track) {
    for (auto& p : track) {
      p.erase("id");
      EXPECT_EQ(p.erase("t_unix_s"), 1u) << p;
    }
    return track;
  };
  const auto uninterrupted_dir = fresh_dir("pdrd-uninterrupted");
  std::vector<json> want;
  {
    Daemon daemon(uninterrupted_dir);
    Phone phone(daemon);
    for (const auto& b : batches) EXPECT_FALSE(phone.send(b).duplicate);
    want = without_ids(stored_track(daemon, "ida"));
  }
  std::filesystem::remove_all(uninterrupted_dir);
  ASSERT_GT(want.size(), 40u);

  const auto dir = fresh_dir("pdrd-clean-restart");
  Daemon daemon(dir);
  {
    Phone phone(daemon);
    for (std::size_t i = 0; i < before_stop; ++i) EXPECT_FALSE(phone.send(batches[i]).duplicate);
  }
  EXPECT_EQ(daemon.kill_now(SIGTERM), 0);
  daemon.start();
  {
    Phone phone(daemon);
    EXPECT_TRUE(phone.send(batches[before_stop - 1]).duplicate);
    for (std::size_t i = before_stop; i < batches.size(); ++i) EXPECT_FALSE(phone.send(batches[i]).duplicate);
  }
  const auto got = without_ids(stored_track(daemon, "ida"));
  EXPECT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < std::min(got.size(), want.size()); ++i) {
    ASSERT_EQ(got[i], want[i]) << "position " << i << " of the walk not stopped";
  }

  // Killed once the walk went on after the restart: what goes on is the last snapshot, as after
  // any crash, not the state of the clean stop, which would take the walk back to where it was.
  const auto more = make_batches("ida", walk(20, 40.0), "walk-2");
  {
    Phone phone(daemon);
    for (std::size_t i = 0; i < more.size() / 2; ++i) EXPECT_FALSE(phone.send(more[i]).duplicate);
  }
  const auto last = stored_track(daemon, "ida").back();
  daemon.kill_now(SIGKILL);
  daemon.start();
  {
    Phone phone(daemon);
    for (std::size_t i = more.size() / 2; i < more.size(); ++i) EXPECT_FALSE(phone.send(more[i]).duplicate);
  }
  const auto track = stored_track(daemon, "ida");
  const auto next = std::find(track.begin(), track.end(), last) + 1;
  ASSERT_LT(next, track.end());
  EXPECT_LT(std::hypot(next->at("east_m").get<double>() - last.at("east_m").get<double>(),
                       next->at("north_m").get<double>() - last.at("north_m").get<double>()),
            2.0)
      << "the walk jumped from " << last << " to " << *next;
  std::filesystem::remove_all(dir);
}

TEST(ServerReliabilityTest, AUdpCopyOfAHeldBatchIsNotAcknowledgedBeforeItIsCommitted) {
  const auto dir = fresh_dir("pdrd-udp-held");
  Daemon daemon(dir);
  auto batches = make_batches("fay", walk(3));
  for (auto& b : batches) b.token = kPhoneToken;
  pdr::client::UdpClient udp(kHost, daemon.udp_port);
  udp.send(pdr::protocol::serialize_datagram(batches[0]));
  auto reply = udp_reply(udp, 5s);
  ASSERT_TRUE(reply && reply->ack);
  EXPECT_EQ(reply->ack->seq, 0u);
  udp.send(pdr::protocol::serialize_datagram(batches[2]));  // after a gap: held
  udp.send(pdr::protocol::serialize_datagram(batches[2]));  // the phone re-sends it
  EXPECT_FALSE(udp_reply(udp, 300ms)) << "a batch not yet committed was answered";
  EXPECT_EQ(daemon.get_json("/v1/users/fay").at("next_seq"), 1);
  udp.send(pdr::protocol::serialize_datagram(batches[1]));  // the gap fills: 1 and 2 go
  std::set<std::uint64_t> acked;
  for (int i = 0; i < 2; ++i) {
    reply = udp_reply(udp, 5s);
    ASSERT_TRUE(reply && reply->ack);
    EXPECT_FALSE(reply->ack->duplicate);
    acked.insert(reply->ack->seq);
  }
  EXPECT_EQ(acked, (std::set<std::uint64_t>{1, 2}));
  EXPECT_FALSE(udp_reply(udp, 200ms));
  std::filesystem::remove_all(dir);
}

TEST(ServerReliabilityTest, AnAbsurdSeqIsRefusedAndTheSessionGoesOn) {
  const auto dir = fresh_dir("pdrd-absurd-seq");
  Daemon daemon(dir, {"--max-seq-jump=100"});
  auto batches = make_batches("gil", walk(4));
  Phone phone(daemon);
  phone.send(batches[0]);
  phone.send(batches[1]);
  IngestBatch absurd = batches[2];
  absurd.seq = std::uint64_t{1} << 63;
  EXPECT_EQ(phone.send(pdr::protocol::serialize_batch(absurd)).error_code, "out_of_range");  // beyond 2^53 - 1
  absurd.seq = 103;  // 101 past the next expected (2)
  const auto refused = phone.send(pdr::protocol::serialize_batch(absurd));
  EXPECT_EQ(refused.error_code, "seq_out_of_window");
  EXPECT_EQ(refused.seq, 103u);
  for (std::size_t i = 2; i < batches.size(); ++i) EXPECT_FALSE(phone.send(batches[i]).duplicate) << i;
  const json status = daemon.get_json("/v1/users/gil");
  EXPECT_EQ(status.at("lost"), 0);
  EXPECT_EQ(status.at("next_seq"), batches.size());
  EXPECT_EQ(metric(daemon, drops("lost")), 0u);
  EXPECT_EQ(metric(daemon, drops("seq_jump")), 1u);
  EXPECT_EQ(metric(daemon, drops("out_of_range")), 1u);
  std::filesystem::remove_all(dir);
}

TEST(ServerReliabilityTest, ASecondPhoneOnAUserIsRefusedUntilTheFirstHasBeenQuiet) {
  const auto dir = fresh_dir("pdrd-two-phones");
  Daemon daemon(dir, {"--phone-takeover-s=0.5"});
  const auto first = make_batches("hal", walk(4), "s1");
  auto second = make_batches("hal", walk(4, 5000), "s2");
  for (auto& b : second) b.device = "other-phone";
  Phone a(daemon);
  Phone b(daemon);
  a.send(first[0]);
  a.send(first[1]);
  const auto busy = b.send(pdr::protocol::serialize_batch(second[0]));
  EXPECT_EQ(busy.error_code, "user_busy");
  EXPECT_EQ(busy.seq, 0u);
  a.send(first[2]);
  std::this_thread::sleep_for(700ms);  // the first phone goes quiet: the second takes over
  EXPECT_FALSE(b.send(second[0]).duplicate);
  EXPECT_FALSE(b.send(second[1]).duplicate);
  EXPECT_TRUE(a.send(first[2]).duplicate);  // a re-send of the first session: known, not taken
  EXPECT_EQ(a.send(pdr::protocol::serialize_batch(first[3])).error_code, "user_busy");
  const json status = daemon.get_json("/v1/users/hal");
  EXPECT_EQ(status.at("phone_session"), "s2");
  EXPECT_EQ(status.at("device"), "other-phone");
  EXPECT_EQ(status.at("next_seq"), 2);
  EXPECT_EQ(metric(daemon, drops("phone_conflict")), 2u);

  // The same phone under a new session (its app restarted) takes over at once.
  auto restarted = make_batches("hal", walk(2, 5004), "s3");
  for (auto& r : restarted) r.device = "other-phone";
  EXPECT_FALSE(b.send(restarted[0]).duplicate);
  EXPECT_EQ(daemon.get_json("/v1/users/hal").at("phone_session"), "s3");
  std::filesystem::remove_all(dir);
}

TEST(ServerReliabilityTest, UnixEpochSecondsAreTakenAndTimesBeyondTheProtocolAreRefused) {
  const auto dir = fresh_dir("pdrd-epoch");
  Daemon daemon(dir);
  Phone phone(daemon);
  for (const auto& b : make_batches("ida", walk(10, 1.7e9))) EXPECT_FALSE(phone.send(b).duplicate);
  const json status = daemon.get_json("/v1/users/ida");
  EXPECT_EQ(status.at("samples_dropped"), 0);
  EXPECT_GT(status.at("positions").get<int>(), 5);

  auto far = make_batches("ida", walk(1, 2e10), "later");
  const auto refused = phone.send(pdr::protocol::serialize_batch(far[0]));
  EXPECT_EQ(refused.error_code, "out_of_range");
  EXPECT_NE(refused.detail.find("t_s"), std::string::npos) << refused.detail;
  std::filesystem::remove_all(dir);
}

// Beyond max-users live users, or max-users-per-token of one phone token (so that a leaked
// token cannot take every slot), a batch is refused with an error naming the limit, until
// users idle and their slots come back.
TEST(ServerReliabilityTest, MaxUsersAndMaxUsersPerTokenRefuseWithAnErrorUntilUsersIdle) {
  const auto dir = fresh_dir("pdrd-max-users");
  Daemon daemon(dir, {std::string("--phone-tokens=") + kPhoneToken + ",second-secret", "--max-users=3",
                      "--max-users-per-token=2", "--session-idle-timeout-s=0.5"});
  Phone phone(daemon);
  Phone other(daemon, "second-secret");
  phone.send(make_batches("u1", walk(1))[0]);
  phone.send(make_batches("u2", walk(1))[0]);
  const auto third = make_batches("u3", walk(1));
  const auto of_token = phone.send(pdr::protocol::serialize_batch(third[0]));
  EXPECT_EQ(of_token.error_code, "too_many_users");
  EXPECT_NE(of_token.detail.find("max-users-per-token"), std::string::npos) << of_token.detail;
  EXPECT_FALSE(other.send(third[0]).duplicate) << "another token still has slots";
  const auto fourth = make_batches("u4", walk(1));
  const auto in_all = other.send(pdr::protocol::serialize_batch(fourth[0]));
  EXPECT_EQ(in_all.error_code, "too_many_users");
  EXPECT_NE(in_all.detail.find("max-users users"), std::string::npos) << in_all.detail;
  EXPECT_EQ(metric(daemon, "pdrd_sessions_live"), 3u);
  std::this_thread::sleep_for(1500ms);  // all idle: saved and freed, their slots with them
  EXPECT_EQ(metric(daemon, "pdrd_sessions_live"), 0u);
  EXPECT_FALSE(phone.send(fourth[0]).duplicate);
  EXPECT_FALSE(phone.send(make_batches("u5", walk(1))[0]).duplicate);
  EXPECT_EQ(metric(daemon, drops("too_many_users")), 2u);
  std::filesystem::remove_all(dir);
}

// A calibration nested 70,000 deep killed pdrd while being serialized; values beyond
// physics and unknown members at any level were stored.
TEST(ServerReliabilityTest, HostileCalibrationsAreRefusedAndCounted) {
  const auto dir = fresh_dir("pdrd-hostile-calibration");
  Daemon daemon(dir, {"--http-body-limit-bytes=1048576"});
  auto put = [&](const std::string& body) {
    return pdr::client::http_request(kHost, daemon.http_port, "PUT", "/v1/users/jo/calibration", body, kAdminToken);
  };
  std::string deep = R"({"fitted_from":{"x":)" + std::string(70000, '[') + std::string(70000, ']') + "}}";
  EXPECT_EQ(put(deep).status, 400);
  const std::string magnetometer = R"({"model":"sphere","offset_ut":[1,2,3],"soft_iron":[[1,0,0],[0,1,0],[0,0,1]])";
  EXPECT_EQ(put(R"({"magnetometer":)" + magnetometer + "}}").status, 200);
  EXPECT_EQ(put(R"({"magnetometer":)" + magnetometer + R"(,"extra":1}})").status, 400);
  EXPECT_EQ(put(R"({"magnetometer":{"model":"sphere","offset_ut":[1,2,3],"soft_iron":[[1e300,0,0],[0,1,0],[0,0,1]]}})")
                .status,
            400);
  EXPECT_EQ(put(R"({"stride":{"Holding":{"a":1e308,"b":1e308,"c":1e308}}})").status, 400);
  EXPECT_EQ(put(R"({"stride":{"Holding":{"a":0.3,"b":0,"c":0.2,"d":1}}})").status, 400);
  EXPECT_EQ(put(R"({"stride":{"Holding":{"a":0.3,"b":0,"c":0.2}}})").status, 200);
  EXPECT_EQ(metric(daemon, drops("bad_request")), 5u);
  EXPECT_EQ(daemon.get_json("/v1/users/jo/calibration").at("revision"), 2);
  EXPECT_EQ(daemon.get("/healthz").status, 200);
  std::filesystem::remove_all(dir);
}

TEST(ServerReliabilityTest, APhoneTokenBoundToUsersStreamsOnlyForThem) {
  const auto dir = fresh_dir("pdrd-token-users");
  Daemon daemon(dir, {std::string("--phone-token-users=") + kPhoneToken + "=kim"});
  Phone phone(daemon);
  EXPECT_FALSE(phone.send(make_batches("kim", walk(1))[0]).duplicate);
  const auto refused = phone.send(pdr::protocol::serialize_batch(make_batches("lee", walk(1))[0]));
  EXPECT_EQ(refused.error_code, "unauthorized");
  EXPECT_EQ(daemon.get("/v1/users/lee").status, 404);
  auto datagram = make_batches("lee", walk(1))[0];
  datagram.token = kPhoneToken;
  pdr::client::UdpClient udp(kHost, daemon.udp_port);
  udp.send(pdr::protocol::serialize_datagram(datagram));
  EXPECT_FALSE(udp_reply(udp, 300ms));
  EXPECT_EQ(metric(daemon, drops("unauthorized")), 2u);
  std::filesystem::remove_all(dir);
}

// The fault the issue names: kill -9 at random moments while a phone streams with several
// batches in flight, restart, reconnect and re-send whatever has no ack. Every batch must be
// processed exactly once: the session's count of batches is the phone's, no gap is counted,
// and no position is stored twice.
TEST(ServerReliabilityTest, TwentyKillNinesLoseNothingAcknowledgedAndProcessNothingTwice) {
  const auto dir = fresh_dir("pdrd-kill9-loop");
  Daemon daemon(dir);
  const auto batches = make_batches("max", walk(150));
  constexpr int kKills = 20;
  constexpr std::size_t kInFlight = 4;
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> delay_ms(2, 30);  // the walk streams in about a second
  std::set<std::uint64_t> acked;
  int kills = 0;
  std::size_t errors = 0;
  while (acked.size() < batches.size()) {
    // Re-send from the first batch without an ack.
    std::uint64_t next = 0;
    while (acked.count(next)) ++next;
    const auto kill_at = std::chrono::steady_clock::now() + std::chrono::milliseconds(delay_ms(rng));
    try {
      pdr::client::WebSocketClient ws(kHost, daemon.http_port, std::string("/v1/ingest?token=") + kPhoneToken);
      std::size_t in_flight = 0;
      for (;;) {
        if (kills < kKills && std::chrono::steady_clock::now() >= kill_at) break;
        while (in_flight < kInFlight && next < batches.size()) {
          if (!acked.count(next)) {
            ws.send(pdr::protocol::serialize_batch(batches[next]));
            ++in_flight;
          }
          ++next;
        }
        if (in_flight == 0) break;
        const auto text = ws.receive(20ms);
        if (!text) continue;
        const auto reply = pdr::protocol::parse_reply(*text);
        ASSERT_TRUE(reply) << *text;
        --in_flight;
        if (!reply.value->ack) {
          ++errors;
          continue;
        }
        acked.insert(reply.value->ack->seq);
      }
    } catch (const std::runtime_error&) {
      // The connection broke: only while the daemon is being killed.
    }
    if (kills < kKills && acked.size() < batches.size()) {
      daemon.kill_now(SIGKILL);
      daemon.start();
      ++kills;
    }
  }
  EXPECT_EQ(kills, kKills);
  EXPECT_EQ(errors, 0u);
  EXPECT_GT(expect_each_batch_processed_once(daemon, "max", batches.size()),
            200u);  // 150 s at two steps a second, less what each restart costs
  std::filesystem::remove_all(dir);
}

// A full disk: the data directory on a small tmpfs (mounting one needs root: skipped
// otherwise) that a filler file then fills. The batch whose commit fails is not answered
// until the disk has room again; the ones after it are refused before they are processed;
// once space returns everything re-sent is processed exactly once and acknowledged.
TEST(ServerReliabilityTest, AFullDiskRefusesBatchesAcknowledgesNothingUnstoredAndRecovers) {
  const auto dir = fresh_dir("pdrd-full-disk");
  const auto db = dir / "db";
  std::filesystem::create_directories(db);
  if (::mount("tmpfs", db.c_str(), "tmpfs", 0, "size=8m") != 0) {
    std::filesystem::remove_all(dir);
    GTEST_SKIP() << "cannot mount a tmpfs here (needs root): " << std::strerror(errno);
  }
  const auto batches = make_batches("ned", walk(120));
  std::set<std::uint64_t> acked;
  std::size_t refused = 0, errors = 0, duplicates = 0;
  {
    Daemon daemon(dir);
    pdr::client::WebSocketClient ws(kHost, daemon.http_port, std::string("/v1/ingest?token=") + kPhoneToken);
    auto drain = [&](std::chrono::milliseconds wait) {
      while (const auto text = ws.receive(wait)) {
        const auto reply = pdr::protocol::parse_reply(*text);
        ASSERT_TRUE(reply) << *text;
        if (reply.value->ack) {
          EXPECT_TRUE(acked.insert(reply.value->ack->seq).second || reply.value->ack->duplicate);
          duplicates += reply.value->ack->duplicate;
        } else if (reply.value->error_code == "store_failed") {
          ++refused;
        } else {
          ++errors;
        }
      }
    };
    std::size_t next = 0;
    for (; next < 20; ++next) ws.send(pdr::protocol::serialize_batch(batches[next]));
    drain(300ms);
    ASSERT_EQ(acked.size(), 20u);
    {
      std::ofstream filler(db / "filler", std::ios::binary);
      const std::string block(1 << 16, 'x');
      while (filler.write(block.data(), static_cast<std::streamsize>(block.size()))) {
      }
    }
    for (; next < batches.size() && refused < 5; ++next) {
      ws.send(pdr::protocol::serialize_batch(batches[next]));
      drain(50ms);
    }
    ASSERT_GE(refused, 5u) << "the disk never filled";
    EXPECT_TRUE(daemon.get_json("/healthz").at("store").at("failing").get<bool>());
    const std::size_t acked_while_full = acked.size();
    drain(300ms);
    EXPECT_EQ(acked.size(), acked_while_full) << "a batch was acknowledged while nothing could be stored";

    std::filesystem::remove(db / "filler");
    drain(2000ms);  // the failed transaction commits: its batches are answered now
    EXPECT_FALSE(daemon.get_json("/healthz").at("store").at("failing").get<bool>());
    // The phone re-sends everything without an ack, then the rest.
    for (std::uint64_t seq = 0; seq < batches.size(); ++seq) {
      if (acked.count(seq)) continue;
      ws.send(pdr::protocol::serialize_batch(batches[seq]));
      drain(20ms);
    }
    drain(500ms);
    EXPECT_EQ(acked.size(), batches.size());
    EXPECT_EQ(errors, 0u);
    expect_each_batch_processed_once(daemon, "ned", batches.size());
    EXPECT_GT(metric(daemon, drops("store_failed")), 0u);
    daemon.kill_now(SIGKILL);
  }
  ::umount2(db.c_str(), MNT_DETACH);
  std::filesystem::remove_all(dir);
}

// `pdr replay` and `pdr load` as binaries against the real pdrd: what the daemon stores
// must be what the pipeline gives offline, acks must match batches, and the load generator
// must account for every batch and position. No timing assertions.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <set>

#include "clients/io/datasets.hpp"
#include "clients/io/files.hpp"
#include "clients/io/load_recording.hpp"
#include "clients/pdr/phone_stream.hpp"
#include "core/recording_replay.hpp"
#include "protocol/recording_formats.hpp"
#include "server/sequencer.hpp"
#include "tests/support/daemon_fixture.hpp"
#include "tests/support/run_binary.hpp"

using namespace pdr::test;
using nlohmann::json;

namespace {

BinaryRun run_pdr(const std::string& args) { return run_binary(PDR_BINARY, args); }

json run_pdr_json(const std::string& args) {
  const BinaryRun run = run_pdr(args);
  const json out = json::parse(run.out, nullptr, false);
  if (!out.is_object()) throw std::runtime_error("pdr " + args + " printed no JSON object: " + run.out);
  return out;
}

std::string daemon_flags(const Daemon& d) {
  return " --port " + std::to_string(d.http_port) + " --udp-port " + std::to_string(d.udp_port) + " --token " +
         kPhoneToken + " --dashboard-token " + kDashboardToken;
}

// 20 s of a phone held flat by someone walking at 2 steps/s, 100 Hz, as a pdr-recording file.
std::filesystem::path synthetic_walk(const std::filesystem::path& dir) {
  pdr::Recording r;
  r.name = "synthetic-walk";
  r.format = "pdr-recording";
  for (int k = 0; k < 2000; ++k) {
    const double t = 10 + k * 0.01;
    const double bounce = 2.5 * std::sin(2 * std::numbers::pi * 2 * t);
    r.accelerometer.push_back({t, {0.3 * bounce, 0.2, 9.81 + bounce}});
    r.gyroscope.push_back({t + 0.002, {0.01, 0.0, 0.02 * std::sin(0.5 * t)}});
    r.magnetometer.push_back({t + 0.004, {20.0, 5.0, -40.0}});
  }
  const auto path = dir / "walk.pdrrec";
  pdr::io::write_file(path, pdr::protocol::serialize_pdr_recording(r));
  return path;
}

std::vector<pdr::PositionEvent> offline_positions(const std::filesystem::path& recording) {
  pdr::Pipeline pipeline;  // what `pdr run --model none` and a pdrd without --mode-model run
  std::vector<pdr::PositionEvent> out;
  for (const auto& e : pdr::run_recording(pipeline, pdr::io::load_recording(recording))) {
    if (const auto* p = std::get_if<pdr::PositionEvent>(&e)) out.push_back(*p);
  }
  return out;
}

// The daemon's stored track equals the offline positions; the offline run also flushes the
// filters at the end of the recording (Pipeline::finish), a live daemon never does, so it
// may hold a last step more.
void expect_stored_track_matches(const Daemon& d, const std::string& user,
                                 const std::vector<pdr::PositionEvent>& want) {
  const auto points = d.get_json("/v1/users/" + user + "/track").at("points");
  ASSERT_GT(points.size(), 5u);
  ASSERT_LE(points.size(), want.size());
  EXPECT_GE(points.size() + 1, want.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    EXPECT_EQ(points[i].at("t_s").get<double>(), want[i].t_s) << i;
    EXPECT_EQ(points[i].at("east_m").get<double>(), want[i].east_m) << i;
    EXPECT_EQ(points[i].at("north_m").get<double>(), want[i].north_m) << i;
    EXPECT_EQ(points[i].at("floor").get<int>(), want[i].floor) << i;
  }
}

TEST(ReplayDaemonTest, WebSocketReplayIsFullyAckedAndStoresWhatThePipelineGives) {
  const auto dir = fresh_dir("pdr-replay-ws");
  Daemon d(dir);
  const auto recording = synthetic_walk(dir);
  const json r = run_pdr_json("replay " + recording.string() + daemon_flags(d) +
                              " --user walker --session s1 --speed 0 --batch-s 0.25 --json");
  EXPECT_EQ(r.at("batches"), 80);
  EXPECT_EQ(r.at("sent"), 80);
  EXPECT_EQ(r.at("acked"), 80);
  EXPECT_EQ(r.at("duplicates"), 0);
  EXPECT_EQ(r.at("missing_acks"), 0);
  EXPECT_EQ(r.at("errors").size(), 0u);
  EXPECT_EQ(r.at("samples_sent"), 6000);
  EXPECT_EQ(r.at("daemon").at("batches"), 80);
  expect_stored_track_matches(d, "walker", offline_positions(recording));

  // The same session again: every batch is a duplicate, nothing is processed twice.
  const json again = run_pdr_json("replay " + recording.string() + daemon_flags(d) +
                                  " --user walker --session s1 --speed 0 --batch-s 0.25 --json");
  EXPECT_EQ(again.at("acked"), 80);
  EXPECT_EQ(again.at("duplicates"), 80);
  expect_stored_track_matches(d, "walker", offline_positions(recording));
}

// The README's demo, which needs nothing downloaded: `pdr demo-walk` makes up two laps of an
// 8 m square, `pdr replay` streams them into a pdrd with the shipped mode model, and the track
// the daemon stores goes round a square of about that size and comes back to its start.
TEST(ReplayDaemonTest, TheDemoWalkGoesRoundItsSquare) {
  const auto dir = fresh_dir("pdr-demo-walk");
  const auto model = pdr::io::source_dir() / "deploy" / "models" / "modes-default.json";
  Daemon d(dir, {"--mode-model=" + model.string()});
  const auto walk = dir / "demo.pdrrec";
  const BinaryRun made = run_pdr("demo-walk " + walk.string());
  ASSERT_EQ(made.exit_code, 0) << made.out;
  const json r = run_pdr_json("replay " + walk.string() + daemon_flags(d) + " --user demo --speed 0 --json");
  EXPECT_EQ(r.at("missing_acks"), 0);
  const auto points = d.get_json("/v1/users/demo/track").at("points");
  ASSERT_GT(points.size(), 50u);
  double min_e = 0, max_e = 0, min_n = 0, max_n = 0, distance = 0;
  for (const auto& p : points) {
    const double e = p.at("east_m"), n = p.at("north_m");
    min_e = std::min(min_e, e), max_e = std::max(max_e, e), min_n = std::min(min_n, n), max_n = std::max(max_n, n);
    distance += p.at("length_m").get<double>();
  }
  // Two laps of 4 x 8 m; the stride lengths of a made-up walk are the model's guess.
  EXPECT_NEAR(distance, 64, 16);
  EXPECT_NEAR(max_e - min_e, 8, 2.5);
  EXPECT_NEAR(max_n - min_n, 8, 2.5);
  const auto& last = points.back();
  EXPECT_LT(std::hypot(last.at("east_m").get<double>(), last.at("north_m").get<double>()), 2.0) << last;
}

TEST(ReplayDaemonTest, UdpReplayWithLossLosesExactlyTheScheduledBatches) {
  const auto dir = fresh_dir("pdr-replay-udp");
  Daemon d(dir);
  const auto recording = synthetic_walk(dir);
  const json r = run_pdr_json("replay " + recording.string() + daemon_flags(d) +
                              " --transport udp --user lossy --speed 40 --loss 0.1 --seed 3 --json");
  // The same plan, computed here: which batches --loss 0.1 --seed 3 drops.
  const auto samples = pdr::interleave_samples(pdr::io::load_recording(recording));
  const auto batches = pdr::cli::make_batches(samples, 0.1, "lossy", "d", "s");
  std::vector<double> ready(batches.size(), 0.0);
  std::size_t lost = 0;
  // The daemon's sequencer on what arrives: the batches after the last gap stay held while
  // fewer than reorder-window (16) of them have come.
  pdr::server::Sequencer<std::uint64_t> sequencer(16, 10000);
  std::vector<std::uint64_t> released;
  for (const auto& slot : pdr::cli::schedule_sends(ready, 0, 0.1, 0, 3)) {
    if (slot.lost) {
      ++lost;
    } else {
      sequencer.offer(slot.batch, slot.batch, false, released);
    }
  }
  ASSERT_GT(lost, 0u);
  EXPECT_EQ(r.at("batches"), batches.size());
  EXPECT_EQ(r.at("lost_by_loss"), lost);
  EXPECT_EQ(r.at("sent"), batches.size() - lost);
  EXPECT_FALSE(r.contains("acked"));  // UDP has no acks
  EXPECT_EQ(r.at("daemon").at("batches"), sequencer.counters().released);
  EXPECT_EQ(r.at("daemon").at("lost"), sequencer.counters().lost);
}

TEST(ReplayDaemonTest, ReplayToNoDaemonFailsClearly) {
  const auto dir = fresh_dir("pdr-replay-none");
  const BinaryRun run = run_pdr("replay " + synthetic_walk(dir).string() + " --port 1 --speed 0");
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.out.find("error"), std::string::npos) << run.out;
}

TEST(LoadDaemonTest, TinyLoadAccountsForEveryBatchAndPosition) {
  const auto dir = fresh_dir("pdr-load");
  Daemon d(dir);
  const auto recording = synthetic_walk(dir);
  const json r = run_pdr_json("load --phones 5 --duration 4 --model none --grace-s 5 " + recording.string() +
                              daemon_flags(d) + " --json");
  EXPECT_EQ(r.at("connected"), 5);
  EXPECT_GT(r.at("batches_sent").get<int>(), 50);
  EXPECT_EQ(r.at("acked"), r.at("batches_sent"));
  EXPECT_EQ(r.at("missing_acks"), 0);
  EXPECT_EQ(r.at("ack_errors"), 0);
  EXPECT_EQ(r.at("daemon_batches_in"), r.at("batches_sent"));
  EXPECT_GT(r.at("positions_expected").get<int>(), 5);
  EXPECT_EQ(r.at("positions_received"), r.at("positions_expected"));
  EXPECT_EQ(r.at("positions_unexpected"), 0);  // the offline pipeline predicted every one
  EXPECT_EQ(r.at("dropped"), 0);
  EXPECT_TRUE(r.at("latency_ms_p99").is_number());
  // 4 s of 5 ms naps: hundreds of wake-ups, none of them early (sleep_for never returns early).
  EXPECT_GE(r.at("idle_wake_ms_p99").get<double>(), 0);
  EXPECT_GE(r.at("idle_wake_ms_p999").get<double>(), r.at("idle_wake_ms_p99").get<double>());
}

TEST(ReplayDatasetTest, TyrexRecordingOverWebSocketMatchesTheOfflinePipeline) {
  const auto datasets = pdr::io::datasets_dir();
  if (!datasets) GTEST_SKIP() << "no ../shared/datasets (or $PDR_DATASETS): skipping";
  const auto recording = *datasets / "tyrex-attitude" / "Guillaume_Nexus5_NoDist_Texting";
  Daemon d(fresh_dir("pdr-replay-tyrex"));
  const json r = run_pdr_json("replay " + recording.string() + daemon_flags(d) + " --user tyrex --speed 0 --json");
  EXPECT_EQ(r.at("acked"), r.at("batches"));
  EXPECT_EQ(r.at("missing_acks"), 0);
  expect_stored_track_matches(d, "tyrex", offline_positions(recording));
}

// The museum walk that goes down two floors by stairs and back, twice: pdrd gives each stored
// position the floor the pipeline gives offline, and its status counts the same changes.
TEST(ReplayDatasetTest, TheBarometersFloorsReachTheStoreAsOffline) {
  const auto datasets = pdr::io::datasets_dir();
  if (!datasets) GTEST_SKIP() << "no ../shared/datasets (or $PDR_DATASETS): skipping";
  const auto recording = *datasets / "ipin2023-track3" / "IPIN2023_T3_TrainingTrial52_repetition01.txt";
  Daemon d(fresh_dir("pdr-replay-floors"));
  const json r = run_pdr_json("replay " + recording.string() + daemon_flags(d) + " --user dave --speed 0 --json");
  EXPECT_EQ(r.at("acked"), r.at("batches"));
  const auto want = offline_positions(recording);
  expect_stored_track_matches(d, "dave", want);
  std::set<int> floors;
  for (const auto& p : want) floors.insert(p.floor);
  EXPECT_EQ(floors, (std::set<int>{-2, -1, 0}));
  const json floor = d.get_json("/v1/users/dave").at("floor");
  EXPECT_EQ(floor.at("source"), "barometer");
  EXPECT_EQ(floor.at("changes"), 8) << "down two and up two, twice";
  EXPECT_EQ(floor.at("number"), 0);
}

}  // namespace

#include "core/pipeline.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <variant>
#include <vector>

#include "clients/pdr/mode_dataset.hpp"
#include "core/angle.hpp"
#include "protocol/pipeline_snapshot_json.hpp"
#include "protocol/user_calibration_json.hpp"
#include "tests/support/pipeline_runs.hpp"

using namespace pdr;
using namespace pdr::test;  // tests/support/pipeline_runs.hpp

namespace {

// A phone held flat in front (screen up, top pointing where the walker goes) by someone walking
// north at `step_hz` steps per second and turning clockwise at `turn_rad_s` from t = 0: vertical
// acceleration bounces once per step, the field points north and down (dip 60 degrees).
// `yaw_sway_rad`: the phone also turns left and right with the trunk, once per stride.
std::vector<RawSample> synthetic_walk(double duration_s, double step_hz, double t0_s = 0, double turn_rad_s = 0,
                                      double yaw_sway_rad = 0) {
  std::vector<RawSample> samples;
  const double horizontal = 47.0 * std::cos(M_PI / 3), down = 47.0 * std::sin(M_PI / 3);
  for (int i = 0; i < static_cast<int>(duration_s * 200); ++i) {
    const double t = t0_s + i / 200.0;
    const double heading = turn_rad_s * (t - t0_s) + yaw_sway_rad * std::sin(M_PI * step_hz * t);
    const double heading_rate = turn_rad_s + yaw_sway_rad * M_PI * step_hz * std::cos(M_PI * step_hz * t);
    const double bounce = 2.5 * std::sin(2 * M_PI * step_hz * t);
    const double sway = 0.8 * std::sin(M_PI * step_hz * t);  // lateral, once per stride
    samples.push_back({SensorType::Accelerometer, t, {sway, 0.3 * bounce, 9.81 + bounce}});
    samples.push_back({SensorType::Gyroscope, t, {0, 0, -heading_rate}});  // clockwise: about -up
    const Eigen::Vector3d field(-horizontal * std::sin(heading), horizontal * std::cos(heading), -down);
    if (i % 4 == 0) samples.push_back({SensorType::Magnetometer, t, field});
  }
  return samples;
}

bool has_notice(const std::vector<PipelineEvent>& events, const std::string& code) {
  for (const auto& e : events) {
    if (const auto* n = std::get_if<NoticeEvent>(&e); n && n->code == code) return true;
  }
  return false;
}

}  // namespace

TEST(PipelineTest, CountsTheStepsOfASyntheticWalkAndMovesAlongOneDirection) {
  Pipeline p(holding());
  const auto track = positions(run(p, synthetic_walk(20, 2.0)));
  int steps = 0;
  for (const auto& e : track) steps += e.steps;
  EXPECT_NEAR(steps, 40, 3);
  ASSERT_FALSE(track.empty());
  const auto& last = track.back();
  const double distance = std::hypot(last.east_m, last.north_m);
  EXPECT_NEAR(distance, p.diagnostics().distance_m, 0.05 * distance) << "a straight walk";
  EXPECT_GT(distance, 0.4 * steps);
  EXPECT_LT(distance, 1.0 * steps);
  for (const auto& e : track) {
    EXPECT_TRUE(std::isfinite(e.east_m) && std::isfinite(e.north_m) && std::isfinite(e.heading_deg));
    EXPECT_EQ(e.mode, (MotionMode{MovementState::Walking, Pose::Holding}));
  }
}

TEST(PipelineTest, FreesTheHeadingOfEachStepOfTheTrunksSway) {
  // Walking north while the phone turns 10 degrees left and right with the trunk: one step's
  // heading leans one way, the next the other (core/step_sway_filter). Without a lever arm: the
  // lead it adds for the sway's turn rate would cancel most of the lean here.
  const auto samples = synthetic_walk(30, 2.0, 0, 0, deg_to_rad(10));
  PipelineSettings with = holding();
  with.lever_arm.forward_m = {0, 0, 0, 0};
  PipelineSettings without = with;
  without.step_sway.max_gap_s = 0;
  Pipeline p_with(with), p_without(without);
  const auto filtered = positions(run(p_with, samples)), swaying = positions(run(p_without, samples));
  ASSERT_EQ(filtered.size(), swaying.size());
  ASSERT_GT(filtered.size(), 40u);
  const auto spread_deg = [](const std::vector<PositionEvent>& track) {
    double lo = 180, hi = -180;
    for (std::size_t i = track.size() / 2; i < track.size(); ++i) {  // the heading settled
      const double h = std::remainder(track[i].heading_deg, 360.0);
      lo = std::min(lo, h);
      hi = std::max(hi, h);
    }
    return hi - lo;
  };
  EXPECT_GT(spread_deg(swaying), 4.0);
  EXPECT_LT(spread_deg(filtered), 0.25 * spread_deg(swaying));
}

TEST(PipelineTest, HeadsWhereAPhoneHeldInFrontMovesInATurn) {
  // Turning clockwise at 0.5 rad/s: a phone 0.3 m ahead of the turning axis moves at
  // atan(0.3 * 0.5 / v) clockwise of where it points; at the ear it moves where it points.
  const double turn_rad_s = 0.5;
  const auto samples = synthetic_walk(30, 2.0, 0, turn_rad_s);
  for (const Pose pose : {Pose::Holding, Pose::Calling}) {
    PipelineSettings with = holding(), without = holding();
    with.forced_mode = without.forced_mode = MotionMode{MovementState::Walking, pose};
    without.lever_arm.forward_m = {0, 0, 0, 0};
    Pipeline p_with(with), p_without(without);
    const auto led = positions(run(p_with, samples)), pointed = positions(run(p_without, samples));
    ASSERT_EQ(led.size(), pointed.size());
    ASSERT_GT(led.size(), 40u);
    for (std::size_t i = led.size() / 2; i < led.size(); ++i) {  // the turn under way
      ASSERT_GT(led[i].length_m, 0);
      const double speed_m_s = led[i].length_m / (led[i].t_s - led[i - 1].t_s);
      const double expected_deg = pose == Pose::Holding ? rad_to_deg(std::atan(0.3 * turn_rad_s / speed_m_s)) : 0.0;
      EXPECT_NEAR(rad_to_deg(wrap_angle(deg_to_rad(led[i].heading_deg - pointed[i].heading_deg))), expected_deg, 0.5)
          << to_string(pose) << " at " << led[i].t_s << " s";
    }
  }
}

TEST(PipelineTest, DropsAndCountsNonFiniteSamplesWithoutChangingTheTrack) {
  auto samples = synthetic_walk(10, 2.0);
  Pipeline clean(holding());
  const auto reference = positions(run(clean, samples));
  for (std::size_t i = 100; i < samples.size(); i += 97) {
    samples.insert(samples.begin() + static_cast<std::ptrdiff_t>(i),
                   RawSample{SensorType::Accelerometer, NAN, {0, 0, 0}});
  }
  samples.push_back({SensorType::Gyroscope, 1.0, {NAN, 0, 0}});
  Pipeline dirty(holding());
  const auto track = positions(run(dirty, samples));
  EXPECT_GE(dirty.diagnostics().samples_dropped, samples.size() / 97);
  ASSERT_EQ(track.size(), reference.size());
  for (std::size_t i = 0; i < track.size(); ++i) EXPECT_NEAR(track[i].north_m, reference[i].north_m, 1e-9);
}

TEST(PipelineTest, RejectsABadCalibrationNamingTheFieldAndKeepsTheOldOne) {
  Pipeline p;
  const auto apply = [&](const nlohmann::json& j) { p.apply_calibration(protocol::parse_user_calibration(j)); };
  apply({{"declination_deg", 3.0}, {"stride", {{"Pocket", {{"a", 0.2}, {"b", 0.01}, {"c", 0.3}}}}}});
  EXPECT_DOUBLE_EQ(p.calibration().declination_deg, 3.0);
  try {
    apply({{"declination_deg", "north"}});
    FAIL() << "accepted a text declination";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("declination_deg"), std::string::npos);
  }
  EXPECT_THROW(apply({{"stride", {{"Hopping", {{"a", 1}, {"b", 0}, {"c", 0}}}}}}), std::invalid_argument);
  EXPECT_THROW(apply({{"colour", 1}}), std::invalid_argument);
  EXPECT_DOUBLE_EQ(p.calibration().declination_deg, 3.0);
  EXPECT_DOUBLE_EQ(p.calibration().stride.params(Pose::Pocket).c, 0.3);
}

// A phone that stamps samples with Unix-epoch seconds walks the same track as one that
// stamps them with its uptime: a double keeps well under a microsecond at 1.7e9 s.
TEST(PipelineTest, UnixEpochTimestampsGiveTheSameTrack) {
  const auto samples = synthetic_walk(30, 2.0, 0, deg_to_rad(6));
  auto shifted = samples;
  constexpr double kEpoch_s = 1.7e9;
  for (auto& s : shifted) s.t_s += kEpoch_s;
  Pipeline uptime(holding()), epoch(holding());
  const auto want = positions(run(uptime, samples));
  const auto got = positions(run(epoch, shifted));
  ASSERT_GT(want.size(), 20u);
  ASSERT_EQ(got.size(), want.size());
  EXPECT_EQ(epoch.diagnostics().samples_dropped, 0u);
  for (std::size_t i = 0; i < want.size(); ++i) {
    EXPECT_NEAR(got[i].t_s - kEpoch_s, want[i].t_s, 1e-5) << i;
    EXPECT_NEAR(got[i].east_m, want[i].east_m, 1e-3) << i;
    EXPECT_NEAR(got[i].north_m, want[i].north_m, 1e-3) << i;
  }
}

TEST(PipelineTest, SnapshotAndRestoreContinueTheWalkWhereItWas) {
  Pipeline first(holding());
  first.apply_calibration(protocol::parse_user_calibration({{"declination_deg", 1.5}}));
  const auto before = positions(run(first, synthetic_walk(10, 2.0)));
  ASSERT_FALSE(before.empty());
  const nlohmann::json snap = protocol::to_json(first.snapshot());

  Pipeline second(holding());
  second.restore(protocol::parse_pipeline_snapshot(nlohmann::json::parse(snap.dump())));
  EXPECT_DOUBLE_EQ(second.calibration().declination_deg, 1.5);
  EXPECT_EQ(second.diagnostics().steps, first.diagnostics().steps);
  const auto after = positions(run(second, synthetic_walk(10, 2.0, 100.0)));
  ASSERT_FALSE(after.empty());
  // The first step after the restore starts from the last position before it.
  const double jump =
      std::hypot(after.front().east_m - before.back().east_m, after.front().north_m - before.back().north_m);
  EXPECT_LT(jump, 1.5);
  EXPECT_THROW(protocol::parse_pipeline_snapshot({{"version", 99}}), std::invalid_argument);
  EXPECT_THROW(protocol::parse_pipeline_snapshot({{"version", 1}}), std::invalid_argument);
}

// A turning walk, with a hard iron the pipeline learns on the way.
TEST(PipelineTest, AStateResumesTheVeryWalkThatWasNotCut) {
  auto samples = synthetic_walk(40, 1.8, 5.0, 0.25, 0.1);
  for (auto& s : samples) {
    if (s.sensor == SensorType::Magnetometer) s.value += Eigen::Vector3d(30, -20, 45);
  }
  expect_a_cut_walk_is_the_same(holding(), {{"declination_deg", 1.5}}, samples);
}

// A state that does not fit the pipeline is refused whole, and the pipeline goes on as it was.
TEST(PipelineTest, AStateThatDoesNotFitIsRefusedAndChangesNothing) {
  PipelineSettings with_model;
  with_model.mode_model = std::make_shared<const ModeModel>(cli::load_mode_model(cli::default_mode_model_path()));
  Pipeline recognising(with_model);
  run(recognising, synthetic_walk(10, 2.0));
  const std::string state = recognising.state();

  Pipeline p(holding());
  run(p, synthetic_walk(10, 2.0, 50.0));
  const std::string before = p.state();
  EXPECT_THROW(p.resume(state), std::invalid_argument) << "a state with a recogniser, into a pipeline without";
  EXPECT_EQ(p.state(), before);

  PipelineSettings other_rate = holding();
  other_rate.conditioning.output_rate_hz = 50;
  Pipeline slower(other_rate);
  EXPECT_THROW(slower.resume(before), std::invalid_argument) << "buffers sized for another rate";
  EXPECT_THROW(p.resume(std::string_view(before).substr(0, before.size() - 1)), std::invalid_argument);
  EXPECT_THROW(p.resume(before + '\0'), std::invalid_argument);
  EXPECT_EQ(p.state(), before);
  p.resume(before);
  EXPECT_EQ(p.state(), before);
}

TEST(PipelineTest, ResetStartsFromTheGivenPointAndHeading) {
  Pipeline p(holding());
  p.reset({100.0, -50.0, 90.0, true});
  const auto track = positions(run(p, synthetic_walk(10, 2.0)));
  ASSERT_GT(track.size(), 5u);
  EXPECT_NEAR(track.front().heading_deg, 90.0, 1e-6) << "the known start heading is taken as given";
  EXPECT_GT(track.back().east_m, 100.0 + 0.3 * static_cast<double>(track.size()) * 0.5);
  EXPECT_NEAR(track.back().north_m, -50.0, 0.25 * (track.back().east_m - 100.0));
}

TEST(PipelineTest, SurvivesAClockJumpAndSaysSo) {
  auto samples = synthetic_walk(10, 2.0, 500.0);
  const auto later = synthetic_walk(10, 2.0, 3.0);  // the phone rebooted: its clock restarts
  samples.insert(samples.end(), later.begin(), later.end());
  Pipeline p(holding());
  const auto events = run(p, samples);
  EXPECT_TRUE(has_notice(events, "clock_jump"));
  EXPECT_EQ(p.diagnostics().clock_jumps, 1u);
  const auto track = positions(events);
  int steps = 0;
  for (const auto& e : track) steps += e.steps;
  EXPECT_NEAR(steps, 40, 5) << "both halves counted";
}

TEST(PipelineTest, SaysWhenTheGyroscopeIsMissing) {
  auto samples = synthetic_walk(10, 2.0);
  std::erase_if(samples, [](const RawSample& s) { return s.sensor == SensorType::Gyroscope; });
  Pipeline p(holding());
  const auto events = run(p, samples);
  EXPECT_TRUE(has_notice(events, "no_gyroscope"));
  EXPECT_FALSE(has_notice(events, "no_magnetometer"));
  EXPECT_FALSE(positions(events).empty()) << "steps still come from the accelerometer";
}

namespace {

// A barometer at 10 Hz over [t0_s, t0_s + duration_s), the phone `height(t)` metres above the
// start (1000 hPa there).
std::vector<RawSample> barometer(double t0_s, double duration_s, double (*height)(double)) {
  std::vector<RawSample> out;
  for (int i = 0; i < static_cast<int>(duration_s * 10); ++i) {
    const double t = t0_s + i * 0.1;
    out.push_back({SensorType::Pressure, t, {1000.0 * std::pow(1.0 - height(t) / 44330.0, 5.255), 0, 0}});
  }
  return out;
}

std::vector<RawSample> merged(std::vector<RawSample> a, const std::vector<RawSample>& b) {
  a.insert(a.end(), b.begin(), b.end());
  std::stable_sort(a.begin(), a.end(), [](const RawSample& x, const RawSample& y) { return x.t_s < y.t_s; });
  return a;
}

double one_storey_down_from_10_s(double t) { return -std::clamp((t - 10) * 0.25, 0.0, 3.0); }

std::vector<std::string> floor_notices(const std::vector<PipelineEvent>& events) {
  std::vector<std::string> out;
  for (const auto& e : events) {
    if (const auto* n = std::get_if<NoticeEvent>(&e); n && n->code == "floor_change") out.push_back(n->text);
  }
  return out;
}

}  // namespace

TEST(PipelineTest, TheBarometerCarriesTheFloorIntoEveryPositionAndSaysHowItChanged) {
  Pipeline p(holding());
  StartState start;
  start.floor = 1;
  p.reset(start);
  EXPECT_EQ(p.diagnostics().floor_source, "start");
  const auto events = run(p, merged(synthetic_walk(40, 2.0), barometer(0, 40, one_storey_down_from_10_s)));
  EXPECT_EQ(floor_notices(events), std::vector<std::string>{"floor 1 to 0 by stairs"});
  const auto track = positions(events);
  ASSERT_GT(track.size(), 40u);
  for (const auto& e : track) {
    if (e.t_s < 15) {
      EXPECT_EQ(e.floor, 1) << e.t_s;
    } else if (e.t_s > 20) {
      EXPECT_EQ(e.floor, 0) << e.t_s;
    }
    if (e.t_s > 25) {
      EXPECT_NEAR(e.height_m, -3.0, 0.2) << e.t_s;
    }
  }
  const auto d = p.diagnostics();
  EXPECT_EQ(d.floor, 0);
  EXPECT_EQ(d.floor_source, "barometer");
  EXPECT_EQ(d.floor_changes, 1u);
}

TEST(PipelineTest, AFloorChangeWithoutStepsIsALift) {
  Pipeline p(holding());
  const auto events = run(p, barometer(0, 30, one_storey_down_from_10_s));
  EXPECT_EQ(floor_notices(events), std::vector<std::string>{"floor 0 to -1 by lift"});
}

TEST(PipelineTest, ASnapshotKeepsTheFloorAndOneFromBeforeFloorsStartsOnTheGround) {
  Pipeline first(holding());
  run(first, merged(synthetic_walk(30, 2.0), barometer(0, 30, one_storey_down_from_10_s)));
  ASSERT_EQ(first.diagnostics().floor, -1);
  nlohmann::json snap = protocol::to_json(first.snapshot());
  Pipeline second(holding());
  second.restore(protocol::parse_pipeline_snapshot(nlohmann::json::parse(snap.dump())));
  EXPECT_EQ(second.diagnostics().floor, -1);
  EXPECT_EQ(second.snapshot().start.floor, 0);

  snap.erase("floor");
  snap["start"].erase("floor");
  EXPECT_EQ(protocol::parse_pipeline_snapshot(snap).floor, 0);
  for (const nlohmann::json& bad : {nlohmann::json(1.5), nlohmann::json("2"), nlohmann::json(kMaxFloorNumber + 1)}) {
    snap["floor"] = bad;
    EXPECT_THROW(protocol::parse_pipeline_snapshot(snap), std::invalid_argument) << bad;
  }
}

TEST(PipelineTest, TheFirstFixPlacesAWalkAndLaterOnesAreWeighedAgainstIt) {
  Pipeline p(holding());
  run(p, synthetic_walk(10, 2.0));
  PositionFix fix;
  fix.east_north_m = {100, 50};
  fix.sigma_m = 1.0;
  fix.floor = 3;
  const FixOutcome placed = p.apply_fix(fix);
  EXPECT_TRUE(placed.taken);
  EXPECT_FALSE(placed.inconsistent);
  std::vector<PipelineEvent> events;
  p.poll(events);
  const auto moved = positions(events);
  ASSERT_EQ(moved.size(), 1u);
  EXPECT_EQ(moved[0].east_m, 100);
  EXPECT_EQ(moved[0].north_m, 50);
  EXPECT_EQ(moved[0].steps, 0);
  EXPECT_EQ(moved[0].floor, 3);
  EXPECT_DOUBLE_EQ(moved[0].position_sigma_m, 1.0);
  EXPECT_TRUE(has_notice(events, "fix"));

  // Walk on: the next strides go on from the fix, on its floor.
  const auto after = positions(run(p, synthetic_walk(10, 2.0, 10.0)));
  ASSERT_FALSE(after.empty());
  EXPECT_LT(std::hypot(after.front().east_m - 100, after.front().north_m - 50), 1.5);
  EXPECT_EQ(after.back().floor, 3);
  // A fix 1 m sure, 2 m from where the walk is now, more uncertain than that: the walk ends within 1 m of it.
  fix.east_north_m = {after.back().east_m + 2, after.back().north_m};
  fix.floor.reset();
  const double before_sigma = after.back().position_sigma_m;
  ASSERT_GT(before_sigma, 1.0);
  const FixOutcome weighed = p.apply_fix(fix);
  EXPECT_FALSE(weighed.inconsistent);
  EXPECT_LT((weighed.east_north_m - fix.east_north_m).norm(), 1.0);
  EXPECT_GT((weighed.east_north_m - fix.east_north_m).norm(), 0.0);
  // One 50 m away is beyond both: reported, and taken by default.
  fix.east_north_m.x() += 50;
  events.clear();
  p.poll(events);
  EXPECT_TRUE(p.apply_fix(fix).inconsistent);
  events.clear();
  p.poll(events);
  EXPECT_TRUE(has_notice(events, "fix_inconsistent"));
  EXPECT_EQ(positions(events).back().east_m, fix.east_north_m.x());
  EXPECT_THROW(p.apply_fix(PositionFix{{0, 0}, 0.0, std::nullopt}), std::invalid_argument);
}

TEST(PipelineTest, AKnownStartIsWeighedAgainstItsFirstFix) {
  Pipeline p(holding());
  StartState start;
  start.east_m = 5;
  start.position_known = true;
  p.reset(start);
  PositionFix fix;
  fix.east_north_m = {6, 0};
  fix.sigma_m = 1.0;
  // A start given exactly and not walked from: the fix is weighed against it, and 1 m is within
  // the fix's own uncertainty.
  const FixOutcome out = p.apply_fix(fix);
  EXPECT_FALSE(out.inconsistent);
  EXPECT_EQ(out.east_north_m, Eigen::Vector2d(5, 0));
  const auto snap = protocol::parse_pipeline_snapshot(protocol::to_json(p.snapshot()));
  EXPECT_TRUE(snap.placed);
  EXPECT_TRUE(snap.start.position_known);
}

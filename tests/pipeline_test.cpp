#include "core/pipeline.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numeric>
#include <variant>

#include "clients/io/datasets.hpp"
#include "clients/io/load_recording.hpp"
#include "clients/pdr/mode_dataset.hpp"
#include "core/angle.hpp"
#include "core/magnetometer_calibration_json.hpp"
#include "core/recording_replay.hpp"
#include "core/track_alignment.hpp"

using namespace pdr;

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

std::vector<PipelineEvent> run(Pipeline& p, const std::vector<RawSample>& samples) {
  std::vector<PipelineEvent> events;
  for (const auto& s : samples) {
    p.push(s);
    p.poll(events);
  }
  p.finish();
  p.poll(events);
  return events;
}

std::vector<PositionEvent> positions(const std::vector<PipelineEvent>& events) {
  std::vector<PositionEvent> out;
  for (const auto& e : events) {
    if (const auto* p = std::get_if<PositionEvent>(&e)) out.push_back(*p);
  }
  return out;
}

// A recording's positions as a track from the origin at its first sample, where the track
// comparisons start it on the truth.
std::vector<TimedPoint> track_of(const Recording& walk, const std::vector<PipelineEvent>& events) {
  std::vector<TimedPoint> track{{walk.accelerometer.front().t_s, {0, 0}}};
  for (const auto& p : positions(events)) track.push_back({p.t_s, {p.east_m, p.north_m}});
  return track;
}

// Mean error after one fitted rotation, in percent of the distance the truth covers.
double fitted_mean_error_percent(const TrackComparison& c) {
  const auto errors = aligned_errors_m(c, fit_rotation(c.estimated, c.truth));
  return 100 * std::accumulate(errors.begin(), errors.end(), 0.0) / static_cast<double>(errors.size()) / c.distance_m;
}

bool has_notice(const std::vector<PipelineEvent>& events, const std::string& code) {
  for (const auto& e : events) {
    if (const auto* n = std::get_if<NoticeEvent>(&e); n && n->code == code) return true;
  }
  return false;
}

PipelineSettings holding() {
  PipelineSettings s;
  s.forced_mode = MotionMode{MovementState::Walking, Pose::Holding};
  return s;
}

// The tyrex phone's calibration from its session d4 (the phone turned in all directions).
MagCalibration tyrex_session_d4(const std::filesystem::path& datasets) {
  std::vector<Eigen::Vector3d> session;
  for (const auto& m : io::load_recording(datasets / "tyrex-attitude/calib_mag_Nexus5_d4").magnetometer) {
    session.push_back(m.value);
  }
  return fit_mag_calibration(session);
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
    samples.insert(samples.begin() + static_cast<std::ptrdiff_t>(i), RawSample{SensorType::Accelerometer, NAN, {0, 0, 0}});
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
  p.apply_calibration({{"declination_deg", 3.0}, {"stride", {{"Pocket", {{"a", 0.2}, {"b", 0.01}, {"c", 0.3}}}}}});
  EXPECT_DOUBLE_EQ(p.calibration().declination_deg, 3.0);
  try {
    p.apply_calibration({{"declination_deg", "north"}});
    FAIL() << "accepted a text declination";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("declination_deg"), std::string::npos);
  }
  EXPECT_THROW(p.apply_calibration({{"stride", {{"Hopping", {{"a", 1}, {"b", 0}, {"c", 0}}}}}}), std::invalid_argument);
  EXPECT_THROW(p.apply_calibration({{"colour", 1}}), std::invalid_argument);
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
  first.apply_calibration({{"declination_deg", 1.5}});
  const auto before = positions(run(first, synthetic_walk(10, 2.0)));
  ASSERT_FALSE(before.empty());
  const nlohmann::json snap = first.snapshot();

  Pipeline second(holding());
  second.restore(nlohmann::json::parse(snap.dump()));
  EXPECT_DOUBLE_EQ(second.calibration().declination_deg, 1.5);
  EXPECT_EQ(second.diagnostics().steps, first.diagnostics().steps);
  const auto after = positions(run(second, synthetic_walk(10, 2.0, 100.0)));
  ASSERT_FALSE(after.empty());
  // The first step after the restore starts from the last position before it.
  const double jump = std::hypot(after.front().east_m - before.back().east_m, after.front().north_m - before.back().north_m);
  EXPECT_LT(jump, 1.5);
  EXPECT_THROW(second.restore({{"version", 99}}), std::invalid_argument);
  EXPECT_THROW(second.restore({{"version", 1}}), std::invalid_argument);
}

// What a restart of pdrd does with a clean stop: the walk so far in one pipeline, its state
// into a new one, the rest of the walk there. Every event must be the one of the walk never
// cut, bit for bit, wherever the cut falls.
namespace {
void expect_a_cut_walk_is_the_same(const PipelineSettings& settings, const nlohmann::json& calibration,
                                   const std::vector<RawSample>& samples) {
  Pipeline whole(settings);
  whole.apply_calibration(calibration);
  const auto want = run(whole, samples);
  ASSERT_GT(positions(want).size(), 20u);

  for (const std::size_t cut : {samples.size() / 3, samples.size() * 2 / 3 + 7}) {
    Pipeline first(settings);
    first.apply_calibration(calibration);
    std::vector<PipelineEvent> got;
    for (std::size_t i = 0; i < cut; ++i) {
      first.push(samples[i]);
      first.poll(got);
    }
    const std::string state = first.state();
    std::printf("pipeline state at sample %zu of %zu: %zu bytes\n", cut, samples.size(), state.size());
    EXPECT_LT(state.size(), 1u << 20) << "bounded, whatever the length of the walk";
    Pipeline second(settings);
    second.apply_calibration(calibration);
    second.resume(state);
    EXPECT_EQ(second.state(), state);
    for (std::size_t i = cut; i < samples.size(); ++i) {
      second.push(samples[i]);
      second.poll(got);
    }
    second.finish();
    second.poll(got);

    ASSERT_EQ(got.size(), want.size()) << "cut at sample " << cut;
    const auto a = positions(got), b = positions(want);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(a[i].t_s, b[i].t_s) << i;
      EXPECT_EQ(a[i].east_m, b[i].east_m) << i;
      EXPECT_EQ(a[i].north_m, b[i].north_m) << i;
      EXPECT_EQ(a[i].heading_deg, b[i].heading_deg) << i;
      EXPECT_EQ(a[i].length_m, b[i].length_m) << i;
      EXPECT_EQ(a[i].mode, b[i].mode) << i;
      EXPECT_EQ(a[i].heading_sigma_deg, b[i].heading_sigma_deg) << i;
    }
    EXPECT_EQ(second.diagnostics().gyro_iron.offset_ut, whole.diagnostics().gyro_iron.offset_ut);
    EXPECT_EQ(second.diagnostics().samples_in, whole.diagnostics().samples_in);
  }
}
}  // namespace

// A turning walk, with a hard iron the pipeline learns on the way.
TEST(PipelineTest, AStateResumesTheVeryWalkThatWasNotCut) {
  auto samples = synthetic_walk(40, 1.8, 5.0, 0.25, 0.1);
  for (auto& s : samples) {
    if (s.sensor == SensorType::Magnetometer) s.value += Eigen::Vector3d(30, -20, 45);
  }
  expect_a_cut_walk_is_the_same(holding(), {{"declination_deg", 1.5}}, samples);
}

// A real swinging walk as pdrd runs it: the shipped model recognising the mode, the compass
// learnt from the stream.
TEST(PipelineDatasetTest, AStateResumesTheVeryRecordedWalkThatWasNotCut) {
  const auto datasets = io::datasets_dir();
  if (!datasets) GTEST_SKIP() << "no ../shared/datasets (or $PDR_DATASETS): skipping";
  PipelineSettings settings;
  settings.mode_model = std::make_shared<const ModeModel>(cli::load_mode_model(cli::default_mode_model_path()));
  const Recording walk = io::load_recording(*datasets / "tyrex-attitude/Guillaume_Nexus5_NoDist_Swinging");
  expect_a_cut_walk_is_the_same(settings, nlohmann::json::object(), interleave_samples(walk));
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

// Jakob circles the tyrex capture room (6 x 5 m) texting, with the calibration of session d4,
// whose hard iron is 19 microtesla off the one of his recording day: a magnetic heading that
// only swings back and forth, and without refinement the track runs off in a straight line.
// With it the track stays near the room; and so it does without it, as long as the compass is
// checked against the gyroscope (core/compass_check): a north that swings while the phone turns
// is not believed, and the gyroscope carries the loops.
TEST(PipelineDatasetTest, HardIronRefinementKeepsACirclingWalkInTheRoom) {
  const auto datasets = io::datasets_dir();
  if (!datasets) GTEST_SKIP() << "no ../shared/datasets (or $PDR_DATASETS): skipping";
  const MagCalibration calibration = tyrex_session_d4(*datasets);
  ASSERT_NE(calibration.model, MagModel::None);
  const Recording walk = io::load_recording(*datasets / "tyrex-attitude/Jakob_Nexus5_NoDist_Texting");
  const auto farthest_m = [&](bool refine, bool check_compass) {
    PipelineSettings settings;
    settings.forced_mode = MotionMode{MovementState::Walking, Pose::Holding};
    settings.refine_hard_iron = refine;
    settings.heading.check_compass = check_compass;
    Pipeline p(settings);
    p.apply_calibration(nlohmann::json{{"magnetometer", calibration}});
    double farthest = 0;
    std::size_t positions = 0;
    for (const auto& e : run_recording(p, walk)) {
      if (const auto* position = std::get_if<PositionEvent>(&e)) {
        farthest = std::max(farthest, std::hypot(position->east_m, position->north_m));
        ++positions;
      }
    }
    EXPECT_GT(positions, 150u);
    if (refine) {
      EXPECT_GT(p.diagnostics().mag_refinement_ut, 12);
    }
    return farthest;
  };
  EXPECT_LT(farthest_m(true, true), 12);
  EXPECT_LT(farthest_m(false, true), 12);
  EXPECT_GT(farthest_m(false, false), 25);
}

// An IPIN walk (museum, phone held in front), the magnetometer learnt online: the refiner
// follows what the online fit leaves over. Mean landmark error with one fitted rotation, in
// percent of the distance between landmarks.
TEST(PipelineDatasetTest, HardIronRefinementAfterTheOnlineFitKeepsAnIpinWalkOnItsLandmarks) {
  const auto datasets = io::datasets_dir();
  if (!datasets) GTEST_SKIP() << "no ../shared/datasets (or $PDR_DATASETS): skipping";
  const Recording walk =
      io::load_recording(*datasets / "ipin2023-track3/IPIN2023_T3_TrainingTrial05_repetition02.txt");
  const auto& marks = walk.landmarks;
  ASSERT_GT(marks.size(), 5u);
  const auto mean_error_percent = [&](bool refine) {
    PipelineSettings settings;
    settings.forced_mode = MotionMode{MovementState::Walking, Pose::Holding};
    settings.refine_hard_iron = refine;
    Pipeline p(settings);
    const auto track = track_of(walk, run_recording(p, walk));
    return fitted_mean_error_percent(compare_at_landmarks(track, marks, walk.common_minus_sensor_s));
  };
  const double refined = mean_error_percent(true);
  const double as_fitted = mean_error_percent(false);
  std::printf("IPIN Trial05 rep 2, mean landmark error: %.1f %% refined, %.1f %% as fitted online\n", refined, as_fitted);
  EXPECT_LT(refined, 6);  // measured 3.6 %, against 10.3 % without the refiner
  EXPECT_LT(refined, as_fitted - 3);
}

// A tyrex walk past magnets, phone held in front: the pipeline learns the undisturbed field from
// the walk, flags the strides near the magnets and lets the gyroscope carry the heading past
// them. Mean error against the motion capture (start on the truth, one fitted rotation), in
// percent of the distance walked.
TEST(PipelineDatasetTest, TheGyroscopeCarriesAWalkPastMagnets) {
  const auto datasets = io::datasets_dir();
  if (!datasets) GTEST_SKIP() << "no ../shared/datasets (or $PDR_DATASETS): skipping";
  const MagCalibration calibration = tyrex_session_d4(*datasets);
  ASSERT_NE(calibration.model, MagModel::None);
  const Recording walk = io::load_recording(*datasets / "tyrex-attitude/Jakob_Nexus5_Dist_Texting");
  ASSERT_GT(walk.mocap.size(), 100u);
  Pipeline p(holding());
  p.apply_calibration(nlohmann::json{{"magnetometer", calibration}});
  std::vector<TimedPoint> truth;
  for (const auto& m : walk.mocap) truth.push_back({m.t_s, m.position_m.head<2>()});
  const auto events = run_recording(p, walk);
  const auto disturbed_notices =
      static_cast<std::size_t>(std::count_if(events.begin(), events.end(), [](const PipelineEvent& e) {
        const auto* n = std::get_if<NoticeEvent>(&e);
        return n && n->code == "mag_disturbed";
      }));
  const TrackComparison c = compare_with_capture(track_of(walk, events), truth);
  ASSERT_GT(c.estimated.size(), 50u);
  const double percent = fitted_mean_error_percent(c);
  std::printf("Jakob Dist Texting: mean error %.1f %% of %.0f m, %zu disturbed stretches\n", percent, c.distance_m,
              disturbed_notices);
  EXPECT_GT(disturbed_notices, 0u);
  // Measured 11.6 %, as pdr eval track (20.1 % before the pipeline learnt the field, when it
  // flagged nothing, and before its attitude filter saw the frames between strides).
  EXPECT_LT(percent, 14);
}

// The tyrex phone's raw field, 410 microtesla off on z, and no calibration: the pipeline learns
// the hard iron from the gyroscope, within a few microtesla of Android's own estimate, and a
// snapshot keeps it, so that the phone's next session starts from it; another phone does not.
TEST(PipelineDatasetTest, LearnsTheHardIronFromTheGyroscopeAndKeepsItInTheSnapshot) {
  const auto datasets = io::datasets_dir();
  if (!datasets) GTEST_SKIP() << "no ../shared/datasets (or $PDR_DATASETS): skipping";
  const Recording walk = io::load_recording(*datasets / "tyrex-attitude/Guillaume_Nexus5_NoDist_Texting");
  ASSERT_FALSE(walk.magnetometer_bias.empty());
  const Eigen::Vector3d android = walk.magnetometer_bias.back().value;
  Pipeline first(holding());
  const auto events = run_recording(first, walk);
  EXPECT_TRUE(std::any_of(events.begin(), events.end(), [](const PipelineEvent& e) {
    const auto* n = std::get_if<NoticeEvent>(&e);
    return n && n->code == "mag_calibrated" && n->text.find("gyroscope") != std::string::npos;
  }));
  const auto d = first.diagnostics();
  EXPECT_EQ(d.mag_source, "gyroscope");
  EXPECT_TRUE(d.gyro_iron.converged);
  EXPECT_LT((d.gyro_iron.offset_ut - android).norm(), 5.0) << d.gyro_iron.offset_ut.transpose();

  const nlohmann::json snap = nlohmann::json::parse(first.snapshot().dump());
  Pipeline second(holding());
  second.restore(snap);
  EXPECT_LT((second.diagnostics().gyro_iron.offset_ut - d.gyro_iron.offset_ut).norm(), 1e-6);
  ASSERT_TRUE(second.learnt_hard_iron());
  EXPECT_EQ(*second.learnt_hard_iron(), second.diagnostics().gyro_iron.offset_ut);
  second.switch_phone(std::nullopt);  // a phone never seen: learns its own from zero
  EXPECT_EQ(second.diagnostics().gyro_iron.offset_ut, Eigen::Vector3d::Zero());
  EXPECT_FALSE(second.learnt_hard_iron());
  second.switch_phone(d.gyro_iron.offset_ut);  // back to the first phone: starts from its own
  EXPECT_LT((second.diagnostics().gyro_iron.offset_ut - d.gyro_iron.offset_ut).norm(), 1e-6);
  EXPECT_THROW(second.switch_phone(Eigen::Vector3d(1e6, 0, 0)), std::invalid_argument);

  nlohmann::json bad = snap;
  bad["learnt_hard_iron_ut"] = {1e6, 0, 0};
  EXPECT_THROW(second.restore(bad), std::invalid_argument);
  bad["learnt_hard_iron_ut"] = {1, 2};
  EXPECT_THROW(second.restore(bad), std::invalid_argument);
}

// IPIN Trial01 rep 1 starts from standing at its first landmark: the recognizer's window says
// Walking about three seconds into the walk. The steps before that are not lost: the pipeline,
// with the shipped model, covers the 4.9 m to the second landmark (measured 4.2 m; 2.7 m when
// the detector dropped what it saw while the mode was Still).
TEST(PipelineDatasetTest, AWalkFromStandingKeepsTheStepsTheRecognizerSawLate) {
  const auto datasets = io::datasets_dir();
  if (!datasets) GTEST_SKIP() << "no ../shared/datasets (or $PDR_DATASETS): skipping";
  const Recording walk =
      io::load_recording(*datasets / "ipin2023-track3/IPIN2023_T3_TrainingTrial01_repetition01.txt");
  ASSERT_GT(walk.landmarks.size(), 2u);
  PipelineSettings settings;
  settings.mode_model = std::make_shared<const ModeModel>(cli::load_mode_model(cli::default_mode_model_path()));
  Pipeline p(settings);
  const TrackComparison c = compare_at_landmarks(track_of(walk, run_recording(p, walk)),
                                                 std::span(walk.landmarks).first(2), walk.common_minus_sensor_s);
  ASSERT_EQ(c.estimated.size(), 1u);
  const double covered_m = c.estimated.front().norm(), true_m = c.truth.front().norm();
  std::printf("IPIN Trial01 rep 1, landmark 1 to 2: %.1f m of %.1f m\n", covered_m, true_m);
  EXPECT_GT(covered_m, 0.75 * true_m);
  EXPECT_LT(covered_m, 1.25 * true_m);
}

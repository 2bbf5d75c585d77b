#include "core/pipeline.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numeric>
#include <span>
#include <variant>
#include <vector>

#include "clients/io/datasets.hpp"
#include "clients/io/load_recording.hpp"
#include "clients/pdr/mode_dataset.hpp"
#include "core/offline/track_alignment.hpp"
#include "core/recording_replay.hpp"
#include "protocol/magnetometer_calibration_json.hpp"
#include "protocol/pipeline_snapshot_json.hpp"
#include "protocol/user_calibration_json.hpp"
#include "tests/support/pipeline_runs.hpp"

using namespace pdr;
using namespace pdr::test;  // tests/support/pipeline_runs.hpp

namespace {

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

// The tyrex phone's calibration from its session d4 (the phone turned in all directions).
MagCalibration tyrex_session_d4(const std::filesystem::path& datasets) {
  std::vector<Eigen::Vector3d> session;
  for (const auto& m : io::load_recording(datasets / "tyrex-attitude/calib_mag_Nexus5_d4").magnetometer) {
    session.push_back(m.value);
  }
  return fit_mag_calibration(session);
}

}  // namespace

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
    p.apply_calibration(protocol::parse_user_calibration({{"magnetometer", calibration}}));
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
  const Recording walk = io::load_recording(*datasets / "ipin2023-track3/IPIN2023_T3_TrainingTrial05_repetition02.txt");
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
  std::printf("IPIN Trial05 rep 2, mean landmark error: %.1f %% refined, %.1f %% as fitted online\n", refined,
              as_fitted);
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
  p.apply_calibration(protocol::parse_user_calibration({{"magnetometer", calibration}}));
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

  const nlohmann::json snap = nlohmann::json::parse(protocol::to_json(first.snapshot()).dump());
  Pipeline second(holding());
  second.restore(protocol::parse_pipeline_snapshot(snap));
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
  EXPECT_THROW(second.restore(protocol::parse_pipeline_snapshot(bad)), std::invalid_argument);
  bad["learnt_hard_iron_ut"] = {1, 2};
  EXPECT_THROW(protocol::parse_pipeline_snapshot(bad), std::invalid_argument);
}

// IPIN Trial01 rep 1 starts from standing at its first landmark: the recognizer's window says
// Walking about three seconds into the walk. The steps before that are not lost: the pipeline,
// with the shipped model, covers the 4.9 m to the second landmark (measured 4.2 m; 2.7 m when
// the detector dropped what it saw while the mode was Still).
TEST(PipelineDatasetTest, AWalkFromStandingKeepsTheStepsTheRecognizerSawLate) {
  const auto datasets = io::datasets_dir();
  if (!datasets) GTEST_SKIP() << "no ../shared/datasets (or $PDR_DATASETS): skipping";
  const Recording walk = io::load_recording(*datasets / "ipin2023-track3/IPIN2023_T3_TrainingTrial01_repetition01.txt");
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

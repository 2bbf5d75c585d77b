// Unit tests for core/step_detector.cpp: synthetic gait signals with known step times.
#include "core/step_detector.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <vector>

using namespace pdr;

namespace {

constexpr double kGravity = 9.81;
constexpr double kRate = 100;

double pulse(double t, double centre, double width) {
  const double x = (t - centre) / width;
  return std::exp(-0.5 * x * x);
}

// One heel strike as a phone held in front sees it: a sharp peak, a smaller push-off bump
// 0.1 s later (inside the adjacent-peak window) and a dip between steps.
double step_shape(double t, double step_t, double amplitude) {
  return amplitude *
         (pulse(t, step_t, 0.04) + 0.5 * pulse(t, step_t + 0.1, 0.03) - 0.6 * pulse(t, step_t + 0.27, 0.07));
}

struct Walk {
  std::vector<double> step_times_s;
  double amplitude_mps2 = 3;
  double stride_amplitude_mps2 = 0;  // extra on every second step (the pocket leg's swing)
};

Walk regular_walk(double start_s, double end_s, double period_s, double amplitude) {
  Walk walk;
  walk.amplitude_mps2 = amplitude;
  for (double t = start_s; t < end_s; t += period_s) walk.step_times_s.push_back(t);
  return walk;
}

double walk_signal(const Walk& walk, double t) {
  double a = 0;
  for (std::size_t i = 0; i < walk.step_times_s.size(); ++i) {
    const double s = walk.step_times_s[i];
    if (std::abs(t - s) > 1) continue;
    a += step_shape(t, s, walk.amplitude_mps2);
    if (i % 2 == 0 && walk.stride_amplitude_mps2 > 0) a += walk.stride_amplitude_mps2 * pulse(t, s + 0.02, 0.08);
  }
  return a;
}

// Frames with |acc| = g + signal(t) (+ white noise), along a tilted axis.
std::vector<ImuFrame> frames(double duration_s, const std::function<double(double)>& signal, double noise = 0,
                             unsigned seed = 1) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> gauss(0, noise > 0 ? noise : 1);
  const Eigen::Vector3d axis = Eigen::Vector3d(0.2, 0.5, 0.84).normalized();
  std::vector<ImuFrame> out;
  for (int i = 0; i < static_cast<int>(duration_s * kRate); ++i) {
    ImuFrame f;
    f.t_s = 1000 + i / kRate;  // sensor clocks do not start at zero
    double magnitude = kGravity + signal(f.t_s - 1000);
    if (noise > 0) magnitude += gauss(rng);
    f.acc = axis * magnitude;
    out.push_back(f);
  }
  return out;
}

std::vector<StepEvent> run(StepDetector& detector, const std::vector<ImuFrame>& input) {
  std::vector<StepEvent> events;
  for (const auto& f : input) {
    if (auto e = detector.update(f)) events.push_back(*e);
  }
  for (const auto& e : detector.finish()) events.push_back(e);
  for (auto& e : events) e.t_s -= 1000;
  return events;
}

int total_steps(const std::vector<StepEvent>& events) {
  int n = 0;
  for (const auto& e : events) n += e.steps;
  return n;
}

// Every true step time has a detected event within `tolerance_s`, and nothing else was detected.
void expect_matches(const std::vector<StepEvent>& events, const std::vector<double>& truth, double tolerance_s) {
  ASSERT_EQ(events.size(), truth.size());
  for (std::size_t i = 0; i < truth.size(); ++i) EXPECT_NEAR(events[i].t_s, truth[i], tolerance_s) << "step " << i;
}

}  // namespace

TEST(StepDetectorTest, CountsEveryStepOfACleanWalkAtItsTime) {
  const Walk walk = regular_walk(0.6, 20, 0.55, 3);
  StepDetector detector;
  const auto events = run(detector, frames(21, [&](double t) { return walk_signal(walk, t); }));
  expect_matches(events, walk.step_times_s, 0.05);
  for (std::size_t i = 1; i < events.size(); ++i) {
    EXPECT_EQ(events[i].steps, 1);
    EXPECT_NEAR(events[i].period_s, 0.55, 0.02);
    EXPECT_GT(events[i].acc_variance, 0.3);
  }
}

TEST(StepDetectorTest, FindsTheFirstStepWhenTheWalkStartsWithTheRecording) {
  const Walk walk = regular_walk(0.25, 10, 0.5, 3);
  StepDetector detector;
  const auto events = run(detector, frames(10.5, [&](double t) { return walk_signal(walk, t); }));
  expect_matches(events, walk.step_times_s, 0.05);
  EXPECT_NEAR(events.front().period_s, kDefaultStepDetectorSettings.nominal_step_period_s, 1e-9);
}

TEST(StepDetectorTest, NoisyWalkWithVaryingCadenceIsCountedExactly) {
  Walk walk;
  walk.amplitude_mps2 = 2.5;
  for (double t = 1; t < 40;) {
    walk.step_times_s.push_back(t);
    t += 0.5 + 0.12 * std::sin(t / 4);  // 1.6 to 2.6 Hz
  }
  for (unsigned seed = 1; seed <= 5; ++seed) {
    StepDetector detector;
    const auto events = run(detector, frames(
                                          41, [&](double t) { return walk_signal(walk, t); }, 0.35, seed));
    expect_matches(events, walk.step_times_s, 0.07);
  }
}

TEST(StepDetectorTest, APhoneLyingStillMakesNoSteps) {
  StepDetector detector;
  EXPECT_TRUE(run(detector, frames(
                                60, [](double) { return 0.0; }, 0.1))
                  .empty());
}

TEST(StepDetectorTest, APausedWalkResumesWithoutInventedOrMissedSteps) {
  Walk walk = regular_walk(1, 12, 0.52, 3);
  const Walk second = regular_walk(20, 30, 0.52, 3);
  walk.step_times_s.insert(walk.step_times_s.end(), second.step_times_s.begin(), second.step_times_s.end());
  StepDetector detector;
  const auto events = run(detector, frames(
                                        31, [&](double t) { return walk_signal(walk, t); }, 0.1));
  expect_matches(events, walk.step_times_s, 0.05);
  // The first step after the pause covers one step of the previous cadence, not the pause.
  const std::size_t resumed = walk.step_times_s.size() - second.step_times_s.size();
  EXPECT_NEAR(events[resumed].period_s, 0.52, 0.02);
}

TEST(StepDetectorTest, NoStepsWhileStill) {
  const Walk walk = regular_walk(1, 10, 0.5, 3);
  StepDetector detector;
  detector.set_mode({MovementState::Still, Pose::Holding});
  EXPECT_TRUE(run(detector, frames(10, [&](double t) { return walk_signal(walk, t); })).empty());
}

TEST(StepDetectorTest, TheFirstStepsOfAWalkARecognizerSeesLateAreNotLost) {
  // A recognizer's window ends seconds into the walk: it says Walking only at 4 s.
  const Walk walk = regular_walk(1, 11, 0.5, 3);
  StepDetector detector;
  detector.set_mode({MovementState::Still, Pose::Holding});
  std::vector<StepEvent> events;
  for (const auto& f : frames(
           12, [&](double t) { return walk_signal(walk, t); }, 0.1)) {
    if (f.t_s - 1000 >= 4 && detector.mode().state == MovementState::Still) {
      detector.set_mode({MovementState::Walking, Pose::Holding});
    }
    if (auto e = detector.update(f)) events.push_back(*e);
    if (!events.empty()) {
      EXPECT_GE(f.t_s - 1000, 4) << "a step given out while Still";
    }
  }
  for (const auto& e : detector.finish()) events.push_back(e);
  for (auto& e : events) e.t_s -= 1000;
  expect_matches(events, walk.step_times_s, 0.05);
}

// A phone in a trouser pocket, as oxford-steps shows it: a peak every step, the phone's own
// leg stronger, and left and right intervals unequal (0.45 s and 0.65 s).
Walk pocket_walk(double start_s, double end_s) {
  Walk walk;
  walk.amplitude_mps2 = 3;
  for (double t = start_s; t < end_s;) {
    walk.step_times_s.push_back(t);
    t += walk.step_times_s.size() % 2 ? 0.45 : 0.65;
  }
  return walk;
}

double pocket_signal(const Walk& walk, double t) {
  double a = 0;
  for (std::size_t i = 0; i < walk.step_times_s.size(); ++i) {
    const double s = walk.step_times_s[i];
    if (std::abs(t - s) < 1) a += step_shape(t, s, i % 2 ? walk.amplitude_mps2 / 2 : walk.amplitude_mps2);
  }
  return a;
}

TEST(StepDetectorTest, InPocketTwoStepPeaksMakeOneStride) {
  const Walk walk = pocket_walk(1, 30);
  StepDetector detector;
  detector.set_mode({MovementState::Walking, Pose::Pocket});
  const auto events = run(detector, frames(
                                        31, [&](double t) { return pocket_signal(walk, t); }, 0.2));
  std::vector<double> strides;  // each stride ends at its second step
  for (std::size_t i = 1; i < walk.step_times_s.size(); i += 2) strides.push_back(walk.step_times_s[i]);
  if (walk.step_times_s.size() % 2) strides.push_back(walk.step_times_s.back());  // the odd last step
  expect_matches(events, strides, 0.07);
  for (std::size_t i = 0; i + 1 < events.size(); ++i) EXPECT_EQ(events[i].steps, 2);
  EXPECT_EQ(total_steps(events), static_cast<int>(walk.step_times_s.size()));
  EXPECT_NEAR(events[5].period_s, 1.1, 0.03);
}

TEST(StepDetectorTest, ThePapersRuleTakesOnePeakAsAStride) {
  // One dominant peak per stride (the leg's swing), the other step barely visible.
  Walk walk = regular_walk(1, 30, 0.55, 0.3);
  walk.stride_amplitude_mps2 = 6;
  StepDetectorSettings settings;
  settings.stride_rule = StrideRule::PeakIsStride;
  StepDetector detector(settings);
  detector.set_mode({MovementState::Walking, Pose::Pocket});
  const auto events = run(detector, frames(
                                        31, [&](double t) { return walk_signal(walk, t); }, 0.2));
  std::vector<double> strides;
  for (std::size_t i = 0; i < walk.step_times_s.size(); i += 2) strides.push_back(walk.step_times_s[i] + 0.02);
  expect_matches(events, strides, 0.05);
  for (const auto& e : events) EXPECT_EQ(e.steps, 2);
  EXPECT_NEAR(events[5].period_s, 1.1, 0.02);
}

// A slow walk swinging the phone, as tyrex-attitude's Jakob Dist Swinging shows it: |acc| has
// one broad hump per 1.5 s stride, and the hand turns forth and back about the device's z axis
// once per stride.
std::vector<ImuFrame> with_swinging_gyro(std::vector<ImuFrame> input, double stride_s) {
  for (auto& f : input) {
    f.gyro = {0, 0, 2 * std::sin(2 * 3.14159265358979323846 * (f.t_s - 1000) / stride_s)};
    f.has_gyro = true;
  }
  return input;
}

TEST(StepDetectorTest, InSwingingTheGyroscopesStrideMakesOneAccelerationPeakTwoSteps) {
  const Walk walk = regular_walk(1, 30, 1.5, 3);  // one peak per stride
  const auto input = frames(
      31, [&](double t) { return walk_signal(walk, t); }, 0.2);
  StepDetector detector;
  detector.set_mode({MovementState::Walking, Pose::Swinging});
  const auto events = run(detector, with_swinging_gyro(input, 1.5));
  // The gyroscope measures a stride once it has 4.4 s (its window and longest lag): before, the
  // peaks at 1 and 2.5 s follow what is still a pause.
  expect_matches(events, {walk.step_times_s.begin() + 2, walk.step_times_s.end()}, 0.05);
  // The walk's first peak follows no stride: one step.
  EXPECT_EQ(events.front().steps, 1);
  for (std::size_t i = 1; i < events.size(); ++i) EXPECT_EQ(events[i].steps, 2) << "stride " << i;
  EXPECT_NEAR(events[5].period_s, 1.5, 0.02);
  // Without a gyroscope, 1.5 s between peaks is a pause after each: no walk is found.
  StepDetector without_gyro;
  without_gyro.set_mode({MovementState::Walking, Pose::Swinging});
  EXPECT_TRUE(run(without_gyro, input).empty());
}

TEST(StepDetectorTest, TwoPeaksCloserThanThreeQuartersOfTheGyroscopesStrideAreOneStep) {
  // One peak per 1.5 s stride, but in one stride a step's peak and the swing's second peak
  // (0.35 s and 0.75 s after the stride's peak): four steps from 10 s to 13 s, not five.
  Walk walk = regular_walk(1, 30, 1.5, 3);
  walk.step_times_s.push_back(10.35);
  walk.step_times_s.push_back(10.75);
  std::sort(walk.step_times_s.begin(), walk.step_times_s.end());
  const auto input = frames(
      31, [&](double t) { return walk_signal(walk, t); }, 0.2);
  StepDetector detector;
  detector.set_mode({MovementState::Walking, Pose::Swinging});
  const auto events = run(detector, with_swinging_gyro(input, 1.5));
  // 18 stride peaks from 4 s on (as above): 1 + 17 * 2 steps, the extra peaks included.
  EXPECT_EQ(total_steps(events), 35);
  int steps_10_to_13 = 0;
  for (const auto& e : events) {
    if (e.t_s > 10.1 && e.t_s < 13.1) steps_10_to_13 += e.steps;
  }
  EXPECT_EQ(steps_10_to_13, 4);
}

TEST(StepDetectorTest, APhonePickedUpMidWalkKeepsCounting) {
  // In a pocket until 15 s, a 1.5 s pick-up (a slow large swing of the arm), then held in
  // front with steps a little weaker. The mode follows the pose half-way through the pick-up.
  const Walk pocket = pocket_walk(1, 15);
  const Walk hand = regular_walk(15.3, 35, 0.55, 2.0);
  auto signal = [&](double t) {
    const double pickup = (t > 15 && t < 16.5) ? 4 * std::sin(M_PI * (t - 15) / 1.5) : 0;
    return (t < 15 ? pocket_signal(pocket, t) : walk_signal(hand, t)) + pickup;
  };
  StepDetector detector;
  detector.set_mode({MovementState::Walking, Pose::Pocket});
  std::vector<StepEvent> events;
  for (const auto& f : frames(36, signal, 0.2)) {
    if (f.t_s - 1000 >= 15.75 && detector.mode().pose == Pose::Pocket)
      detector.set_mode({MovementState::Walking, Pose::Holding});
    if (auto e = detector.update(f)) events.push_back(*e);
  }
  for (const auto& e : detector.finish()) events.push_back(e);
  for (auto& e : events) e.t_s -= 1000;
  const int truth = static_cast<int>(pocket.step_times_s.size() + hand.step_times_s.size());
  // The steps during the pick-up and the first after it may be lost (the running mean still
  // holds the swing), none invented.
  EXPECT_LE(total_steps(events), truth);
  EXPECT_GE(total_steps(events), truth - 5);
  // Up to the pick-up and from 1.5 s after it, every step is found.
  std::vector<StepEvent> kept;
  for (const auto& e : events)
    if (e.t_s < 15 || e.t_s > 18) kept.push_back(e);
  std::vector<double> kept_truth;
  for (std::size_t i = 1; i < pocket.step_times_s.size(); i += 2) kept_truth.push_back(pocket.step_times_s[i]);
  for (double t : hand.step_times_s)
    if (t > 18) kept_truth.push_back(t);
  expect_matches(kept, kept_truth, 0.07);
}

TEST(StepDetectorTest, HandlingRightBeforeAWalkGivesNoStepsAndKeepsTheWalksFirstSteps) {
  // The phone taken out of a bag and pocketed: bursts of unequal shape and size at intervals
  // as short as steps (0.4-0.9 s, no pause longer than a step period), running straight into a
  // walk at 4.8 s. Only the walk is steps, from its first step on.
  const double burst_t[] = {0.6, 1.0, 1.9, 2.4, 2.9, 3.75, 4.25};
  const double burst_amplitude[] = {4, 1.5, 3, 1.2, 3.5, 2, 1.4};
  const double burst_width_s[] = {0.15, 0.05, 0.1, 0.2, 0.06, 0.12, 0.08};
  const Walk walk = regular_walk(4.8, 20, 0.55, 3);
  auto signal = [&](double t) {
    double a = walk_signal(walk, t);
    for (int i = 0; i < 7; ++i) a += burst_amplitude[i] * pulse(t, burst_t[i], burst_width_s[i]);
    return a;
  };
  for (unsigned seed = 1; seed <= 3; ++seed) {
    StepDetector detector;
    expect_matches(run(detector, frames(21, signal, 0.2, seed)), walk.step_times_s, 0.05);
  }
}

TEST(StepDetectorTest, StepsAreNeverCloserThanTheMinimumInterval) {
  // An 8 Hz vibration (a car, a machine) is not a 8 Hz walk.
  StepDetector detector;
  const auto events = run(detector, frames(10, [](double t) { return 2 * std::sin(2 * M_PI * 8 * t); }));
  ASSERT_FALSE(events.empty());
  for (std::size_t i = 1; i < events.size(); ++i) EXPECT_GE(events[i].t_s - events[i - 1].t_s, 0.2 - 1e-9);
}

TEST(StepDetectorTest, VarianceIsOfTheAccelerationOverTheStep) {
  // |acc| = g + A sin(2 pi f t): variance over whole periods is A^2 / 2.
  StepDetector detector;
  const auto events = run(detector, frames(20, [](double t) { return 2 * std::sin(2 * M_PI * 1.8 * t); }));
  ASSERT_GT(events.size(), 30u);
  for (std::size_t i = 2; i < events.size(); ++i) {
    EXPECT_NEAR(events[i].period_s, 1 / 1.8, 0.011);
    EXPECT_NEAR(events[i].acc_variance, 2.0, 0.15);
  }
}

TEST(StepDetectorTest, SkipsNonFiniteFramesAndRestartsAfterAGap) {
  const Walk walk = regular_walk(1, 20, 0.5, 3);
  auto input = frames(20, [&](double t) { return walk_signal(walk, t); });
  for (std::size_t i = 300; i < 310; ++i) input[i].acc.x() = std::numeric_limits<double>::quiet_NaN();
  input[500].t_s = std::numeric_limits<double>::infinity();
  // A 2 s hole: nothing recorded between 10 s and 12 s.
  input.erase(input.begin() + 1000, input.begin() + 1200);
  StepDetector detector;
  const auto events = run(detector, input);
  EXPECT_EQ(detector.internal_state().rejected_frames, 11u);
  std::vector<double> expected;
  for (double t : walk.step_times_s) {
    if (t < 9.9 || t > 12.3) expected.push_back(t);  // a restart needs a few samples first
  }
  expect_matches(events, expected, 0.05);
}

TEST(StepDetectorTest, RejectsSettingsThatCannotWork) {
  StepDetectorSettings s;
  s.min_step_interval_s = 0;
  EXPECT_THROW(StepDetector{s}, std::invalid_argument);
  s = {};
  s.sample_rate_hz = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(StepDetector{s}, std::invalid_argument);
  s = {};
  s.max_step_period_s = 10;  // a stride's variance would not fit in the history
  EXPECT_THROW(StepDetector{s}, std::invalid_argument);
  s = {};
  s.threshold_deviations = -1;
  EXPECT_THROW(StepDetector{s}, std::invalid_argument);
}

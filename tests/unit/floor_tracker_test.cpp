#include "core/floor_tracker.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <vector>

using namespace pdr;

namespace {

// Sea-level pressure at `height_m` above the start (international standard atmosphere), hPa.
double pressure_at(double height_m, double start_hpa = 1000.0) {
  return start_hpa * std::pow(1.0 - height_m / 44330.0, 5.255);
}

// A barometer read at 10 Hz for `duration_s` from `t0_s`, the walker at `height(t)`, the weather
// moving the pressure by `weather_hpa_per_h`, with the sensor noise of a phone's (0.02 hPa).
struct Readings {
  std::vector<FloorChange> changes;
  std::vector<int> floors;  // after each reading
};
Readings run(FloorTracker& tracker, double t0_s, double duration_s, const std::function<double(double)>& height,
             double weather_hpa_per_h = 0, unsigned seed = 1) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, 0.02);
  Readings out;
  for (int i = 0; i < static_cast<int>(duration_s * 10); ++i) {
    const double t = t0_s + i * 0.1;
    const double hpa = pressure_at(height(t)) + weather_hpa_per_h * t / 3600 + noise(rng);
    if (const auto change = tracker.push(t, hpa)) out.changes.push_back(*change);
    out.floors.push_back(tracker.floor());
  }
  return out;
}

// Stairs: `floors` storeys of `storey_m` climbed (negative: down) at 0.25 m/s from t = 20 s.
std::function<double(double)> stairs(int floors, double storey_m = 3.0) {
  const double total = floors * storey_m;
  return [=](double t) {
    const double climbed = std::clamp((t - 20) * 0.25, 0.0, std::abs(total));
    return total < 0 ? -climbed : climbed;
  };
}

}  // namespace

TEST(FloorTrackerTest, StairsDownTwoFloorsChangeTheFloorOnceAStoreyEach) {
  FloorTracker tracker;
  const Readings r = run(tracker, 0, 80, stairs(-2));
  ASSERT_EQ(r.changes.size(), 2u);
  EXPECT_EQ(r.changes[0].from, 0);
  EXPECT_EQ(r.changes[0].to, -1);
  EXPECT_EQ(r.changes[1].to, -2);
  // Down 0.6 storeys (1.8 m) at 0.25 m/s is 27.2 s, plus the low-pass's second.
  EXPECT_NEAR(r.changes[0].t_s, 28.2, 1.0);
  EXPECT_NEAR(r.changes[1].t_s, 40.2, 1.0);
  EXPECT_EQ(tracker.floor(), -2);
  EXPECT_NEAR(tracker.height_m(), -6.0, 0.3);
}

TEST(FloorTrackerTest, TheWeatherOverTwoHoursOnOneFloorChangesNothing) {
  // 1 hPa an hour is 8 m over the two hours: without following it the floor would change twice.
  FloorTracker tracker;
  const Readings r = run(
      tracker, 0, 7200, [](double) { return 0.0; }, 1.0);
  EXPECT_TRUE(r.changes.empty());
  EXPECT_EQ(tracker.floor(), 0);
  EXPECT_LT(tracker.height_m(), -15.0) << "the pressure really rose";
}

TEST(FloorTrackerTest, ATallerStoreyThanTheSettingDoesNotAddUpOverFloors) {
  // Three storeys of 4 m, a pause of 30 s on each: 12 m is four storeys of the 3 m setting, but
  // each arrival takes that floor's level as measured.
  FloorTracker tracker;
  const auto height = [](double t) {
    const double climb_s = 4.0 / 0.25, leg_s = climb_s + 30;
    const double leg = std::floor(t / leg_s), in_leg = t - leg * leg_s;
    return leg >= 3 ? 12.0 : 4.0 * leg + 4.0 * std::min(in_leg / climb_s, 1.0);
  };
  const Readings r = run(tracker, 0, 160, height);
  EXPECT_EQ(tracker.floor(), 3);
  EXPECT_EQ(r.changes.size(), 3u);
}

TEST(FloorTrackerTest, ALiftSkipsNoFloorAndEndsWhereItStops) {
  FloorTracker tracker(kDefaultFloorTrackerSettings, 2);
  const Readings r = run(tracker, 0, 60, [](double t) { return std::clamp((t - 20) * 2.0, 0.0, 15.0); });
  EXPECT_EQ(tracker.floor(), 7);
  ASSERT_FALSE(r.changes.empty());
  EXPECT_EQ(r.changes.front().from, 2);
  for (std::size_t i = 1; i < r.changes.size(); ++i) EXPECT_EQ(r.changes[i].from, r.changes[i - 1].to);
  EXPECT_EQ(r.changes.back().to, 7);
}

TEST(FloorTrackerTest, ShakingAPhoneAMetreUpAndDownIsNoFloor) {
  FloorTracker tracker;
  const Readings r = run(tracker, 0, 120, [](double t) { return std::sin(t * 2) * 1.0; });
  EXPECT_TRUE(r.changes.empty());
}

TEST(FloorTrackerTest, ImplausibleReadingsAreIgnoredAndABackwardClockChangesNoFloor) {
  FloorTracker tracker;
  for (double hpa :
       {std::numeric_limits<double>::quiet_NaN(), 0.0, 200.0, 2000.0, std::numeric_limits<double>::infinity()}) {
    EXPECT_FALSE(tracker.push(1.0, hpa));
    EXPECT_FALSE(tracker.has_pressure());
  }
  EXPECT_FALSE(tracker.push(std::numeric_limits<double>::quiet_NaN(), 1000.0));
  run(tracker, 0, 30, [](double) { return 0.0; });
  // The clock goes back 25 s, the walker still on the floor.
  const Readings back = run(
      tracker, 5, 30, [](double) { return 0.0; }, 0, 2);
  EXPECT_TRUE(back.changes.empty());
  EXPECT_EQ(tracker.floor(), 0);
}

TEST(FloorTrackerTest, AnAbsurdPressureJumpIsHeldWithinTheFloorNumbers) {
  FloorTracker tracker;
  tracker.push(0, 1090);
  tracker.push(0.1, 310);
  EXPECT_EQ(tracker.floor(), kMaxFloorNumber);
  EXPECT_TRUE(std::isfinite(tracker.height_m()));
}

TEST(FloorTrackerTest, ResetStartsOnTheGivenFloorFromTheNextReading) {
  FloorTracker tracker;
  run(tracker, 0, 80, stairs(-2));
  tracker.reset(4);
  EXPECT_EQ(tracker.floor(), 4);
  EXPECT_FALSE(tracker.has_pressure());
  EXPECT_EQ(tracker.height_m(), 0.0);
  const Readings r = run(tracker, 100, 20, [](double) { return -6.0; });  // a pressure of its own
  EXPECT_TRUE(r.changes.empty());
  EXPECT_EQ(tracker.floor(), 4);
}

TEST(FloorTrackerTest, TheVerticalRateIsTheClimbOverTheLastSeconds) {
  FloorTracker tracker;
  run(tracker, 0, 30, stairs(3));
  EXPECT_NEAR(tracker.vertical_rate_m_s(), 0.25, 0.05);
  FloorTracker level;
  run(level, 0, 30, [](double) { return 0.0; });
  EXPECT_NEAR(level.vertical_rate_m_s(), 0.0, 0.05);
}

TEST(FloorTrackerTest, RefusesSettingsOutOfRange) {
  for (auto bad : {&FloorTrackerSettings::floor_height_m, &FloorTrackerSettings::smoothing_s,
                   &FloorTrackerSettings::still_s, &FloorTrackerSettings::drift_s}) {
    FloorTrackerSettings s;
    s.*bad = 0;
    EXPECT_THROW(FloorTracker{s}, std::invalid_argument);
    s.*bad = std::numeric_limits<double>::quiet_NaN();
    EXPECT_THROW(FloorTracker{s}, std::invalid_argument);
  }
  FloorTrackerSettings s;
  s.change_margin = 0.5;
  EXPECT_THROW(FloorTracker{s}, std::invalid_argument);
}

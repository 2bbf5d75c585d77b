// Unit tests for core/conditioning: the streaming Conditioner and condition_recording.
#include "core/conditioning.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

using namespace pdr;

namespace {

constexpr double kPi = std::numbers::pi;

using Signal = std::function<Eigen::Vector3d(double)>;

Eigen::Vector3d gravity_and_sway(double t) { return {0.3 * std::sin(2 * kPi * 1.0 * t), 0.1, 9.81}; }
Eigen::Vector3d turning(double t) { return {0.0, 0.0, 0.5 * std::sin(2 * kPi * 0.5 * t)}; }
Eigen::Vector3d field(double t) { return {20 + 5 * std::sin(2 * kPi * 0.2 * t), -10, 40}; }

// A phone's streams: accelerometer and gyroscope near 200 Hz, magnetometer near 50 Hz,
// each with its own jittered clock; pushed merged in time order, as condition_recording does.
Recording synthetic(double duration_s, bool gyro = true, bool mag = true, unsigned seed = 1) {
  Recording r;
  std::mt19937 rng(seed);
  const auto fill = [&](std::vector<Vec3Sample>& out, double rate_hz, const Signal& signal) {
    std::uniform_real_distribution<double> jitter(-0.2 / rate_hz, 0.2 / rate_hz);
    for (double t = 0.013; t < duration_s; t += 1 / rate_hz) {
      const double ts = t + jitter(rng);
      out.push_back({ts, signal(ts)});
    }
  };
  fill(r.accelerometer, 200, gravity_and_sway);
  if (gyro) fill(r.gyroscope, 200, turning);
  if (mag) fill(r.magnetometer, 50, field);
  return r;
}

std::vector<ImuFrame> drain(Conditioner& c) {
  std::vector<ImuFrame> out;
  ImuFrame f;
  while (c.pop(f)) out.push_back(f);
  return out;
}

bool on_grid(double t_s, double rate_hz) {
  const double k = t_s * rate_hz;
  return std::abs(k - std::round(k)) < 1e-9;
}

}  // namespace

TEST(ConditioningTest, FramesLieOnOneGridWithEveryStreamJoined) {
  const auto frames = condition_recording(synthetic(5));
  ASSERT_GT(frames.size(), 480u);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    EXPECT_TRUE(on_grid(frames[i].t_s, 100)) << frames[i].t_s;
    if (i > 0) {
      EXPECT_NEAR(frames[i].t_s - frames[i - 1].t_s, 0.01, 1e-9);
    }
  }
  // Once every stream has started (its warm-up spent), every frame has all three.
  for (const auto& f : frames) {
    if (f.t_s < 0.2) continue;
    EXPECT_TRUE(f.has_gyro) << f.t_s;
    EXPECT_TRUE(f.has_mag) << f.t_s;
    // The magnetometer is only resampled: linear interpolation of a 0.2 Hz sine is exact
    // to a few nanotesla.
    EXPECT_NEAR((f.mag - field(f.t_s)).norm(), 0, 0.01) << f.t_s;
  }
}

TEST(ConditioningTest, SlowSignalsLagByTheDocumentedDelay) {
  const ConditioningSettings s = kDefaultConditioningSettings;
  const double delay_s = conditioning_delay_s(s, 200);
  EXPECT_NEAR(delay_s, 0.0472, 0.0001);  // the header's figure: 27.2 ms + 20 ms
  const auto frames = condition_recording(synthetic(6));
  double worst = 0, worst_uncompensated = 0;
  for (const auto& f : frames) {
    if (f.t_s < 1) continue;
    // The 1 Hz sway keeps 99.9% of its amplitude; what is left is the delay.
    worst = std::max(worst, std::abs(f.acc.x() - gravity_and_sway(f.t_s - delay_s).x()));
    worst_uncompensated = std::max(worst_uncompensated, std::abs(f.acc.x() - gravity_and_sway(f.t_s).x()));
    EXPECT_NEAR(f.acc.z(), 9.81, 1e-9);
    EXPECT_NEAR(f.gyro.z(), turning(f.t_s - delay_s).z(), 0.003);
  }
  EXPECT_LT(worst, 0.003);               // 1% of the 0.3 m/s^2 amplitude
  EXPECT_GT(worst_uncompensated, 0.08);  // 2 pi 0.3 m/s^2 x 47 ms: the delay is real
}

TEST(ConditioningTest, Removes30HzAndKeepsTheStepBand) {
  Recording r;
  for (int i = 0; i < 1200; ++i) {  // 6 s at 200 Hz: 2 Hz "steps" plus 30 Hz vibration
    const double t = i / 200.0;
    r.accelerometer.push_back({t, {std::sin(2 * kPi * 2 * t) + std::sin(2 * kPi * 30 * t), 0, 9.81}});
  }
  const double delay_s = conditioning_delay_s(kDefaultConditioningSettings, 200);
  double worst = 0;
  for (const auto& f : condition_recording(r)) {
    if (f.t_s > 1) worst = std::max(worst, std::abs(f.acc.x() - std::sin(2 * kPi * 2 * (f.t_s - delay_s))));
    EXPECT_FALSE(f.has_gyro);
    EXPECT_FALSE(f.has_mag);
  }
  // 30 Hz: 0.049 (Butterworth at 200 Hz) x 0.25 (5-sample average at 100 Hz) = 1.2%; 2 Hz
  // loses 1.6% to the average.
  EXPECT_LT(worst, 0.035);
}

TEST(ConditioningTest, MissingGyroscopeAndMagnetometerNeverBlock) {
  Conditioner c;
  const Recording r = synthetic(3, false, false);
  std::size_t popped_while_streaming = 0;
  for (const auto& s : r.accelerometer) {
    c.push_accelerometer(s.t_s, s.value);
    popped_while_streaming += drain(c).size();
  }
  // Everything but the last stream_wait_s has come out without finish().
  EXPECT_GT(popped_while_streaming, 230u);
  c.finish();
  const std::size_t total = popped_while_streaming + drain(c).size();
  EXPECT_GT(total, 280u);
  const auto d = c.diagnostics();
  EXPECT_EQ(d.frames, total);
  EXPECT_EQ(d.frames_without_gyro, total);
  EXPECT_EQ(d.frames_without_mag, total);
}

TEST(ConditioningTest, LateGyroscopeBatchesStillJoin) {
  // The phone sends 0.3 s of accelerometer, then the same 0.3 s of gyroscope.
  const Recording r = synthetic(4, true, false);
  Conditioner c;
  std::size_t a = 0, g = 0;
  std::vector<ImuFrame> frames;
  for (double end = 0.3; a < r.accelerometer.size(); end += 0.3) {
    for (; a < r.accelerometer.size() && r.accelerometer[a].t_s < end; ++a) {
      c.push_accelerometer(r.accelerometer[a].t_s, r.accelerometer[a].value);
    }
    for (; g < r.gyroscope.size() && r.gyroscope[g].t_s < end; ++g)
      c.push_gyroscope(r.gyroscope[g].t_s, r.gyroscope[g].value);
    for (const auto& f : drain(c)) frames.push_back(f);
  }
  c.finish();
  for (const auto& f : drain(c)) frames.push_back(f);
  std::size_t with_gyro = 0;
  for (const auto& f : frames) with_gyro += f.has_gyro;
  EXPECT_GT(frames.size(), 380u);
  EXPECT_GE(with_gyro + 6, frames.size());  // all but the warm-up at the very start
}

TEST(ConditioningTest, AccelerometerGapIsReportedAndNotBridged) {
  Recording r = synthetic(4, true, true);
  std::erase_if(r.accelerometer, [](const Vec3Sample& s) { return s.t_s > 1.5 && s.t_s < 2.2; });
  Conditioner c;
  for (const auto& s : r.accelerometer) c.push_accelerometer(s.t_s, s.value);
  c.finish();
  Gap gap;
  ASSERT_TRUE(c.pop_gap(gap));
  EXPECT_EQ(gap.stream, ImuStream::Accelerometer);
  EXPECT_NEAR(gap.start_s, 1.5, 0.01);
  EXPECT_NEAR(gap.end_s, 2.2, 0.01);
  EXPECT_FALSE(c.pop_gap(gap));
  const auto frames = drain(c);
  std::size_t jumps = 0;
  for (std::size_t i = 1; i < frames.size(); ++i) {
    EXPECT_FALSE(frames[i].t_s > 1.5 && frames[i].t_s < 2.19) << frames[i].t_s;
    if (frames[i].t_s - frames[i - 1].t_s > 0.015) ++jumps;
  }
  EXPECT_EQ(jumps, 1u);
  EXPECT_EQ(c.diagnostics().accelerometer.gaps, 1u);
}

TEST(ConditioningTest, GyroscopeGapLeavesFramesWithoutGyro) {
  Recording r = synthetic(4, true, true);
  std::erase_if(r.gyroscope, [](const Vec3Sample& s) { return s.t_s > 1.0 && s.t_s < 2.0; });
  const auto frames = condition_recording(r);
  for (const auto& f : frames) {
    if (f.t_s > 1.01 && f.t_s < 1.99) {
      EXPECT_FALSE(f.has_gyro) << f.t_s;
    } else if (f.t_s > 0.2 && (f.t_s < 0.99 || f.t_s > 2.01)) {
      EXPECT_TRUE(f.has_gyro) << f.t_s;
    }
    EXPECT_TRUE(f.has_mag || f.t_s < 0.05) << f.t_s;
  }
  Conditioner c;
  for (const auto& s : r.gyroscope) c.push_gyroscope(s.t_s, s.value);
  Gap gap;
  ASSERT_TRUE(c.pop_gap(gap));
  EXPECT_EQ(gap.stream, ImuStream::Gyroscope);
}

TEST(ConditioningTest, HostileSamplesAreDroppedCountedAndChangeNothing) {
  const Recording clean = synthetic(3);
  const auto reference = condition_recording(clean);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  Conditioner c;
  std::vector<ImuFrame> frames;
  std::size_t i = 0;
  for (const auto& s : clean.accelerometer) {
    c.push_accelerometer(s.t_s, s.value);
    if (++i % 10 == 0) {
      c.push_accelerometer(s.t_s, {1, 2, 3});        // duplicate time
      c.push_accelerometer(s.t_s - 0.5, {1, 2, 3});  // backwards
      c.push_accelerometer(nan, {1, 2, 3});
      c.push_accelerometer(s.t_s + 0.001, {nan, 0, 0});
      c.push_accelerometer(s.t_s + 0.001, {0, inf, 0});
      c.push_accelerometer(s.t_s + 0.001, {1e300, 0, 0});  // absurd
    }
  }
  for (const auto& s : clean.gyroscope) c.push_gyroscope(s.t_s, s.value);
  for (const auto& s : clean.magnetometer) c.push_magnetometer(s.t_s, s.value);
  c.finish();
  frames = drain(c);
  const auto d = c.diagnostics();
  const std::size_t bursts = clean.accelerometer.size() / 10;
  EXPECT_EQ(d.accelerometer.out_of_order_dropped, 2 * bursts);
  EXPECT_EQ(d.accelerometer.invalid_dropped, 4 * bursts);
  EXPECT_EQ(d.accelerometer.accepted, clean.accelerometer.size());
  ASSERT_EQ(frames.size(), reference.size());
  for (std::size_t k = 0; k < frames.size(); ++k) {
    EXPECT_EQ(frames[k].t_s, reference[k].t_s);
    EXPECT_EQ(frames[k].acc, reference[k].acc);
  }
}

TEST(ConditioningTest, RateChangeRedesignsTheLowpassWithoutAGap) {
  Recording r;
  double t = 0;
  for (; t < 2; t += 1 / 200.0) r.accelerometer.push_back({t, gravity_and_sway(t)});
  for (; t < 8; t += 1 / 100.0) r.accelerometer.push_back({t, gravity_and_sway(t)});
  Conditioner c;
  for (const auto& s : r.accelerometer) c.push_accelerometer(s.t_s, s.value);
  c.finish();
  const auto d = c.diagnostics();
  EXPECT_EQ(d.accelerometer.rate_changes, 1u);
  EXPECT_NEAR(d.accelerometer.rate_hz, 100, 0.5);
  EXPECT_EQ(d.accelerometer.gaps, 0u);
  const auto frames = drain(c);
  for (std::size_t i = 1; i < frames.size(); ++i) EXPECT_NEAR(frames[i].t_s - frames[i - 1].t_s, 0.01, 1e-9);
  // Re-designed for 100 Hz once 256 intervals at the new rate are measured (by 5.2 s): the
  // documented delay at 100 Hz holds from then on.
  const double delay_s = conditioning_delay_s(kDefaultConditioningSettings, 100);
  for (const auto& f : frames) {
    if (f.t_s > 5.5) {
      EXPECT_NEAR(f.acc.x(), gravity_and_sway(f.t_s - delay_s).x(), 0.004) << f.t_s;
    }
  }
}

TEST(ConditioningTest, MemoryIsBoundedWhenNobodyPops) {
  Conditioner c;
  const Recording r = synthetic(30);
  // The gyroscope runs 30 s ahead of the accelerometer: only its newest values are kept.
  for (const auto& s : r.gyroscope) c.push_gyroscope(s.t_s, s.value);
  for (const auto& s : r.accelerometer) c.push_accelerometer(s.t_s, s.value);
  c.finish();
  const auto d = c.diagnostics();
  EXPECT_GT(d.stream_values_dropped, 2500u);
  EXPECT_GT(d.frames_dropped, 1500u);
  const auto frames = drain(c);
  EXPECT_EQ(frames.size(), 1000u);  // 10 s of frames kept: the newest
  EXPECT_NEAR(frames.back().t_s, 30, 0.02);
}

TEST(ConditioningTest, StreamingEqualsConditionRecording) {
  const Recording r = synthetic(3);
  Conditioner c;
  std::size_t a = 0, g = 0, m = 0;
  std::vector<ImuFrame> frames;
  // Any interleaving in time order gives the same frames.
  while (a < r.accelerometer.size() || g < r.gyroscope.size() || m < r.magnetometer.size()) {
    const double ta = a < r.accelerometer.size() ? r.accelerometer[a].t_s : 1e9;
    const double tg = g < r.gyroscope.size() ? r.gyroscope[g].t_s : 1e9;
    const double tm = m < r.magnetometer.size() ? r.magnetometer[m].t_s : 1e9;
    if (tm <= ta && tm <= tg) {
      c.push_magnetometer(tm, r.magnetometer[m++].value);
    } else if (tg <= ta) {
      c.push_gyroscope(tg, r.gyroscope[g++].value);
    } else {
      c.push_accelerometer(ta, r.accelerometer[a++].value);
    }
  }
  c.finish();
  frames = drain(c);
  const auto offline = condition_recording(r);
  ASSERT_EQ(frames.size(), offline.size());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    EXPECT_EQ(frames[i].t_s, offline[i].t_s);
    EXPECT_EQ(frames[i].gyro, offline[i].gyro);
    EXPECT_EQ(frames[i].has_mag, offline[i].has_mag);
  }
}

TEST(ConditioningTest, RejectsImpossibleSettings) {
  ConditioningSettings s;
  s.output_rate_hz = 0;
  EXPECT_THROW(Conditioner{s}, std::invalid_argument);
  s = ConditioningSettings{};
  s.lowpass_cutoff_hz = 60;  // above the grid's Nyquist frequency
  EXPECT_THROW(Conditioner{s}, std::invalid_argument);
  s = ConditioningSettings{};
  s.moving_average_samples = 0;
  EXPECT_THROW(Conditioner{s}, std::invalid_argument);
  s = ConditioningSettings{};
  s.max_gap_s = std::nan("");
  EXPECT_THROW(Conditioner{s}, std::invalid_argument);
}

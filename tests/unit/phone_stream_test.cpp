#include "clients/pdr/phone_stream.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "core/error_stats.hpp"

namespace pdr::cli {
namespace {

std::vector<double> every_tenth(std::size_t n) {
  std::vector<double> ready;
  for (std::size_t k = 0; k < n; ++k) ready.push_back(0.1 * static_cast<double>(k + 1));
  return ready;
}

TEST(ScheduleSendsTest, RealTimeWithoutLossOrJitterSendsEachBatchWhenReady) {
  const auto ready = every_tenth(5);
  const auto slots = schedule_sends(ready, 1, 0, 0, 1);
  ASSERT_EQ(slots.size(), 5u);
  for (std::size_t k = 0; k < 5; ++k) {
    EXPECT_EQ(slots[k].batch, k);
    EXPECT_DOUBLE_EQ(slots[k].send_at_s, ready[k]);
    EXPECT_FALSE(slots[k].lost);
  }
  EXPECT_DOUBLE_EQ(schedule_sends(ready, 4, 0, 0, 1)[3].send_at_s, 0.1);  // 4x faster
}

TEST(ScheduleSendsTest, SpeedZeroSendsEverythingAtOnceInOrderIgnoringJitter) {
  const auto slots = schedule_sends(every_tenth(50), 0, 0, 500, 9);
  for (std::size_t k = 0; k < slots.size(); ++k) {
    EXPECT_EQ(slots[k].batch, k);
    EXPECT_EQ(slots[k].send_at_s, 0);
  }
}

TEST(ScheduleSendsTest, LossIsSeededAndNearItsProbability) {
  const auto ready = every_tenth(20000);
  const auto a = schedule_sends(ready, 1, 0.1, 0, 42);
  const auto b = schedule_sends(ready, 1, 0.1, 0, 42);
  const auto c = schedule_sends(ready, 1, 0.1, 0, 43);
  const auto lost = [](const std::vector<SendSlot>& s) {
    return static_cast<std::size_t>(std::count_if(s.begin(), s.end(), [](const SendSlot& x) { return x.lost; }));
  };
  EXPECT_GT(lost(a), 1800u);
  EXPECT_LT(lost(a), 2200u);
  bool same = true, differs = false;
  for (std::size_t k = 0; k < a.size(); ++k) {
    same = same && a[k].lost == b[k].lost && a[k].send_at_s == b[k].send_at_s;
    differs = differs || a[k].lost != c[k].lost;
  }
  EXPECT_TRUE(same);
  EXPECT_TRUE(differs);
  // The loss pattern is the same at any speed: both draws happen for every batch.
  const auto fast = schedule_sends(ready, 0, 0.1, 0, 42);
  for (std::size_t k = 0; k < a.size(); ++k) ASSERT_EQ(fast[k].lost, a[k].lost) << k;
  EXPECT_EQ(lost(schedule_sends(ready, 1, 1, 0, 1)), ready.size());
  EXPECT_EQ(lost(schedule_sends(ready, 1, 0, 0, 1)), 0u);
}

TEST(ScheduleSendsTest, JitterDelaysWithinItsBoundAndCanReorder) {
  const auto ready = every_tenth(2000);
  const auto slots = schedule_sends(ready, 1, 0, 250, 5);
  bool reordered = false;
  for (std::size_t k = 0; k < slots.size(); ++k) {
    const double delay = slots[k].send_at_s - ready[slots[k].batch];
    EXPECT_GE(delay, 0);
    EXPECT_LE(delay, 0.25);
    if (k > 0) {
      EXPECT_GE(slots[k].send_at_s, slots[k - 1].send_at_s);
      reordered = reordered || slots[k].batch < slots[k - 1].batch;
    }
  }
  EXPECT_TRUE(reordered);
  // On a stream (WebSocket) a delayed batch holds back the next ones instead.
  const auto in_order = schedule_sends(ready, 1, 0, 250, 5, true);
  for (std::size_t k = 0; k < in_order.size(); ++k) {
    EXPECT_EQ(in_order[k].batch, k);
    EXPECT_GE(in_order[k].send_at_s, k > 0 ? in_order[k - 1].send_at_s : 0.0);
    EXPECT_LE(in_order[k].send_at_s - ready[k], 0.25);
  }
}

TEST(ScheduleSendsTest, RejectsNonsense) {
  const auto ready = every_tenth(3);
  EXPECT_THROW(schedule_sends(ready, -1, 0, 0, 1), std::invalid_argument);
  EXPECT_THROW(schedule_sends(ready, 1, 1.5, 0, 1), std::invalid_argument);
  EXPECT_THROW(schedule_sends(ready, 1, -0.1, 0, 1), std::invalid_argument);
  EXPECT_THROW(schedule_sends(ready, 1, std::nan(""), 0, 1), std::invalid_argument);
  EXPECT_THROW(schedule_sends(ready, 1, 0, -5, 1), std::invalid_argument);
  EXPECT_THROW(schedule_sends(ready, std::numeric_limits<double>::infinity(), 0, 0, 1), std::invalid_argument);
}

TEST(PhoneStreamTest, ResamplesEveryImuStreamOntoOneGrid) {
  Recording r;
  for (int k = 0; k <= 200; ++k) r.accelerometer.push_back({k * 0.005, {k * 0.005, 0, 9.8}});  // 200 Hz
  for (int k = 0; k <= 200; ++k) r.gyroscope.push_back({k * 0.005, {0, 1, 0}});
  for (int k = 0; k <= 50; ++k) r.magnetometer.push_back({k * 0.02, {k * 0.02, 0, 0}});  // 50 Hz
  r.pressure.push_back({0.5, 1000});
  const auto samples = resample_imu(r, 100);
  ASSERT_EQ(samples.size(), 3u * 101);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const auto& s = samples[i];
    EXPECT_EQ(s.sensor, static_cast<SensorType>(i % 3));  // acc, gyr, mag at every grid time
    EXPECT_NEAR(s.t_s, static_cast<double>(i / 3) * 0.01, 1e-12);
    if (s.sensor != SensorType::Gyroscope) {
      EXPECT_NEAR(s.value.x(), s.t_s, 1e-9);  // a linear signal is interpolated exactly
    }
  }
}

TEST(PhoneStreamTest, BatchesAreNumberedAndCoverTheStreamInOrder) {
  std::vector<RawSample> samples;
  for (int k = 0; k < 95; ++k) samples.push_back({SensorType::Accelerometer, k * 0.01, {0, 0, 9.8}});
  const auto batches = make_batches(samples, 0.25, "u", "d", "s");
  ASSERT_EQ(batches.size(), 4u);
  std::size_t total = 0;
  for (std::size_t k = 0; k < batches.size(); ++k) {
    EXPECT_EQ(batches[k].seq, k);
    EXPECT_EQ(batches[k].user, "u");
    total += batches[k].samples.size();
  }
  EXPECT_EQ(total, samples.size());
  EXPECT_EQ(batches[3].samples.size(), 20u);
}

TEST(PhoneStreamTest, PositionsPerBatchAreThePipelinesPositionsInOrder) {
  std::vector<RawSample> samples;
  for (int k = 0; k < 2000; ++k) {
    const double t = k * 0.01, bounce = 2.5 * std::sin(2 * 3.14159265358979 * 2 * t);
    samples.push_back({SensorType::Accelerometer, t, {0.3 * bounce, 0.2, 9.81 + bounce}});
  }
  const auto batches = make_batches(samples, 0.1, "u", "d", "s");
  const auto per_batch = positions_per_batch({}, batches);
  ASSERT_EQ(per_batch.size(), batches.size());
  Pipeline pipeline;
  std::vector<PipelineEvent> events;
  for (const auto& s : samples) pipeline.push(s);
  pipeline.poll(events);
  std::vector<double> want, got;
  for (const auto& e : events) {
    if (const auto* p = std::get_if<PositionEvent>(&e)) want.push_back(p->t_s);
  }
  for (std::size_t k = 0; k < per_batch.size(); ++k) {
    for (const auto& p : per_batch[k]) {
      got.push_back(p.t_s);
      EXPECT_LE(p.t_s, batches[k].samples.back().t_s);  // emitted after its samples arrived
    }
  }
  EXPECT_GT(want.size(), 10u);
  EXPECT_EQ(got, want);
}

}  // namespace
}  // namespace pdr::cli

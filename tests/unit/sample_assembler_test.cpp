// The phone-app adapters' shared part: app clocks to pipeline seconds, per-stream readings
// to time-sliced batches in interleave_samples' order.
#include "protocol/sample_assembler.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>

using pdr::RawSample;
using pdr::SensorType;
using namespace pdr::protocol;

namespace {

std::vector<RawSample> all_samples(const std::vector<IngestBatch>& batches) {
  std::vector<RawSample> out;
  for (const auto& b : batches) out.insert(out.end(), b.samples.begin(), b.samples.end());
  return out;
}

// interleave_samples' order: by time, ties in SensorType order, each stream kept in order.
std::vector<RawSample> interleaved(std::vector<RawSample> samples) {
  std::stable_sort(samples.begin(), samples.end(), [](const RawSample& a, const RawSample& b) {
    return a.t_s < b.t_s || (a.t_s == b.t_s && a.sensor < b.sensor);
  });
  return samples;
}

bool same(const std::vector<RawSample>& a, const std::vector<RawSample>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].sensor != b[i].sensor || a[i].t_s != b[i].t_s || a[i].value != b[i].value) return false;
  }
  return true;
}

}  // namespace

TEST(DeviceClockTest, KeepsExactSpacingFromTheFirstReading) {
  DeviceClock clock;
  const std::int64_t utc = 1'765'000'000'123'456'789;  // 2025, in ns
  EXPECT_EQ(clock.to_seconds(utc), 0.0);
  EXPECT_EQ(clock.to_seconds(utc + 10'000'000), 0.01);
  EXPECT_EQ(clock.to_seconds(utc + 3'600'000'000'001), 3600.000000001);
}

TEST(DeviceClockTest, ANewSessionContinuesAClockThatGoesOnAndRebasesOneThatRestarted) {
  DeviceClock utc;
  utc.to_seconds(1'000'000'000'000);
  utc.to_seconds(1'005'000'000'000);  // 5 s
  utc.new_session();
  EXPECT_EQ(utc.to_seconds(1'065'000'000'000), 65.0);  // a minute later: the real gap is kept

  DeviceClock boot;  // ns since boot, and the phone rebooted in between
  boot.to_seconds(500'000'000'000);
  EXPECT_EQ(boot.to_seconds(520'000'000'000), 20.0);
  boot.new_session();
  EXPECT_DOUBLE_EQ(boot.to_seconds(3'000'000'000), 20.0 + DeviceClock::kResumeGapS);
  EXPECT_DOUBLE_EQ(boot.to_seconds(3'010'000'000), 20.02);
}

TEST(SampleAssemblerTest, StreamsArrivingSeparatelyComeOutInTheRecordingsOrderInTimeSlices) {
  // 2 s of a 100 Hz accelerometer, a 50 Hz gyroscope with some equal times, 1 Hz pressure;
  // each stream delivered in chunks covering different stretches (the gyroscope falls up to
  // a second behind), like pushes whose streams the phone buffered differently.
  std::vector<RawSample> acc, gyr, pre;
  for (int i = 0; i < 200; ++i) acc.push_back({SensorType::Accelerometer, i * 0.01, {i * 1.0, 0, 9.8}});
  for (int i = 0; i < 100; ++i) gyr.push_back({SensorType::Gyroscope, i * 0.02, {0, i * 1.0, 0}});
  for (int i = 0; i < 2; ++i) pre.push_back({SensorType::Pressure, i * 1.0, {1000.0 + i, 0, 0}});
  SampleAssembler assembler("alice", "phone", "s1");
  std::vector<IngestBatch> batches;
  std::size_t a = 0, g = 0, p = 0;
  while (a < acc.size() || g < gyr.size() || p < pre.size()) {
    for (int k = 0; k < 30 && a < acc.size(); ++k) assembler.add(acc[a++]);
    for (int k = 0; k < 7 && g < gyr.size(); ++k) assembler.add(gyr[g++]);
    if (a > 100 * p && p < pre.size()) assembler.add(pre[p++]);
    assembler.take_ready(batches);
  }
  const std::size_t before_end = batches.size();
  EXPECT_GE(before_end, 2u);  // released along the way, not only at the end
  assembler.take_all(batches);
  EXPECT_EQ(assembler.held(), 0u);

  std::vector<RawSample> input = acc;
  input.insert(input.end(), gyr.begin(), gyr.end());
  input.insert(input.end(), pre.begin(), pre.end());
  EXPECT_TRUE(same(all_samples(batches), interleaved(input)));
  for (std::size_t i = 0; i < batches.size(); ++i) {
    EXPECT_EQ(batches[i].seq, i);
    EXPECT_EQ(batches[i].user, "alice");
    EXPECT_EQ(batches[i].session, "s1");
    if (i > 0) {
      EXPECT_LE(batches[i - 1].samples.back().t_s, batches[i].samples.front().t_s) << i;
    }
  }
}

TEST(SampleAssemblerTest, AStreamThatStopsHoldsTheOthersBackForMaxHoldOnly) {
  SampleAssembler assembler("u", "d", "s");
  assembler.add({SensorType::Gyroscope, 0.0, {0, 0, 0}});  // then the gyroscope goes silent
  std::vector<IngestBatch> batches;
  for (int i = 0; i <= 150; ++i) {
    assembler.add({SensorType::Accelerometer, i * 0.01, {0, 0, 9.8}});
    assembler.take_ready(batches);
  }
  EXPECT_TRUE(batches.empty());  // waiting for the gyroscope: 1.5 s < max_hold_s
  for (int i = 151; i <= 300; ++i) {
    assembler.add({SensorType::Accelerometer, i * 0.01, {0, 0, 9.8}});
    assembler.take_ready(batches);
  }
  EXPECT_GT(all_samples(batches).size(), 250u);  // beyond 2 s the gyroscope is not waited for
}

TEST(SampleAssemblerTest, DropsNonFiniteReadingsAndBoundsWhatItHolds) {
  SampleAssembler assembler("u", "d", "s");
  assembler.add({SensorType::Accelerometer, std::numeric_limits<double>::quiet_NaN(), {0, 0, 0}});
  assembler.add({SensorType::Accelerometer, 1.0, {std::numeric_limits<double>::infinity(), 0, 0}});
  EXPECT_EQ(assembler.dropped(), 2u);
  EXPECT_EQ(assembler.held(), 0u);
  // A hostile stream: a gyroscope stuck ahead, an accelerometer stuck behind, forever.
  std::vector<IngestBatch> batches;
  for (int i = 0; i < 100000; ++i) {
    assembler.add({SensorType::Gyroscope, 1.0, {0, 0, 0}});
    assembler.add({SensorType::Accelerometer, 0.0, {0, 0, 0}});
    assembler.take_ready(batches);
    ASSERT_LE(assembler.held(), 4 * kMaxSamplesPerBatch);
  }
  for (const auto& b : batches) EXPECT_LE(b.samples.size(), kMaxSamplesPerBatch);
}

TEST(SampleAssemblerTest, SanitizesAppNamesIntoIds) {
  EXPECT_EQ(sanitize_id("ad7e4997-ac64-4072-94f4-ebfbf84118ca"), "ad7e4997-ac64-4072-94f4-ebfbf84118ca");
  EXPECT_EQ(sanitize_id("Pixel 7 (Bob)"), "Pixel_7__Bob_");
  EXPECT_EQ(sanitize_id(""), "unnamed");
  EXPECT_EQ(sanitize_id(std::string(100, 'x')).size(), kMaxIdBytes);
  EXPECT_TRUE(valid_id(sanitize_id("../../etc/passwd\n")));
}

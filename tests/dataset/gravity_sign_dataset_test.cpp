// core/gravity_sign on real walks: tyrex-attitude's Nexus 5 recordings (Android's frame, and
// Android's own magnetometer calibration, the device-calibrated field an app would send),
// every pose, with and without magnets near the path. A stretch of AppIngest's
// kFramesEvidenceS from each second of each walk is taken as the start of a session would
// be (a phone may start streaming anywhere): the verdict on it must be right, as read and
// with every acceleration turned round (iOS's frame), or missing; never wrong.
#include "core/gravity_sign.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "clients/io/dataset_names.hpp"
#include "clients/io/datasets.hpp"
#include "clients/io/load_recording.hpp"

using namespace pdr;

namespace {

struct Verdicts {
  int right = 0, wrong = 0, none = 0;
};

// The evidence of `length_s` from `begin_s`: each field reading against the mean acceleration
// of the half second before it (a stand-in for the app's gravity, which its fusion gives).
GravitySign stretch_of(const Recording& r, double begin_s, double length_s, bool raw_field, double turn) {
  GravitySign vote;
  std::size_t a0 = 0, a1 = 0;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < r.magnetometer.size(); ++k) {
    const double t = r.magnetometer[k].t_s;
    if (t < begin_s) continue;
    if (t >= begin_s + length_s) break;
    while (a1 < r.accelerometer.size() && r.accelerometer[a1].t_s <= t) sum += r.accelerometer[a1++].value;
    while (a0 < a1 && r.accelerometer[a0].t_s < t - 0.5) sum -= r.accelerometer[a0++].value;
    if (a1 == a0) continue;
    const Eigen::Vector3d field =
        raw_field ? r.magnetometer[k].value : Eigen::Vector3d(r.magnetometer[k].value - r.magnetometer_bias[k].value);
    vote.add(turn * sum / static_cast<double>(a1 - a0), field);
  }
  return vote;
}

constexpr double kStretchS = 5;  // server/app_ingest.hpp's kFramesEvidenceS (the daemon's)

Verdicts judge(const Recording& r, bool raw_field) {
  Verdicts v;
  const double t0 = r.magnetometer.front().t_s, t1 = r.magnetometer.back().t_s;
  for (double begin = t0 + 0.5; begin + kStretchS <= t1; begin += 1) {
    for (const double turn : {1.0, -1.0}) {
      const int sign = stretch_of(r, begin, kStretchS, raw_field, turn).sign(true);  // Rennes: north
      (sign == 0 ? v.none : sign == turn ? v.right : v.wrong)++;
    }
  }
  return v;
}

}  // namespace

TEST(GravitySignDatasetTest, FiveSecondsOfATyrexWalkTellTheFramesRightOrNotAtAll) {
  const auto root = io::datasets_dir();
  if (!root) GTEST_SKIP() << "datasets folder absent (set PDR_DATASETS or put it at ../shared/datasets)";
  Verdicts calibrated, raw;
  int recordings = 0;
  for (const auto& entry : std::filesystem::directory_iterator(*root / "tyrex-attitude")) {
    const auto name = io::parse_tyrex_name(entry.path().filename().string());
    if (!name) continue;  // the calibration sessions
    const Recording r = io::load_recording(entry.path());
    ASSERT_EQ(r.magnetometer_bias.size(), r.magnetometer.size()) << entry.path();
    const Verdicts c = judge(r, false), w = judge(r, true);
    EXPECT_EQ(c.wrong, 0) << entry.path().filename();
    calibrated.right += c.right, calibrated.wrong += c.wrong, calibrated.none += c.none;
    raw.right += w.right, raw.wrong += w.wrong, raw.none += w.none;
    ++recordings;
  }
  ASSERT_GT(recordings, 20);
  const int stretches = calibrated.right + calibrated.wrong + calibrated.none;
  // The raw field (the phone's own offset in it) is why the check takes the calibrated one.
  std::printf(
      "%d recordings, %d verdicts on %.0f s: calibrated field %d right, %d wrong, %d none; "
      "raw field %d right, %d wrong, %d none\n",
      recordings, stretches, kStretchS, calibrated.right, calibrated.wrong, calibrated.none, raw.right, raw.wrong,
      raw.none);
  EXPECT_GE(calibrated.right, 0.9 * stretches);
}

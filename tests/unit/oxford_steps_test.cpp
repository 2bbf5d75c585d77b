#include <gtest/gtest.h>

#include "protocol/recording_formats.hpp"

using namespace pdr::protocol;

namespace {

Source oxford_folder(std::string accelerometer, std::string steps) {
  Source s{"Samsung_Carmelo_Hard_Armband_1", true, {}};
  s.files.push_back({"accelerometer.csv", std::move(accelerometer)});
  s.files.push_back({"stepcounter.csv", std::move(steps)});
  s.files.push_back({"metadata.txt", "accelerometer : MPU6500 Acceleration Sensor\n"});
  return s;
}

const char* kAccelerometer =
    "590886278292315,3,-0.075417355,5.2744265,8.255207\n"
    "590886281918398,3,-0.017956512,5.2684407,8.318654\n"
    "590886286918398,3,0.08738836,5.261258,8.379706\n";

}  // namespace

TEST(OxfordStepsTest, ReadsNanosecondsAsSecondsAndDevice) {
  const pdr::Recording r = parse_recording(oxford_folder(kAccelerometer, ""));
  EXPECT_EQ(r.format, "oxford-steps");
  EXPECT_EQ(r.device, "Samsung");
  EXPECT_EQ(r.metadata.at("accelerometer_sensor"), "MPU6500 Acceleration Sensor");
  ASSERT_EQ(r.accelerometer.size(), 3u);
  EXPECT_NEAR(r.accelerometer[0].t_s, 590886.278292315, 1e-9);
  EXPECT_NEAR(r.accelerometer[1].t_s - r.accelerometer[0].t_s, 0.003626083, 1e-9);
  EXPECT_EQ(r.accelerometer[2].value, Eigen::Vector3d(0.08738836, 5.261258, 8.379706));
  EXPECT_TRUE(r.true_step_times_s.empty());
  EXPECT_TRUE(r.problems.empty());
}

TEST(OxfordStepsTest, EachZeroToOneChangeOfEitherFootIsOneStep) {
  // The first row only sets the state (both feet down is not two steps).
  const char* steps =
      "1000000000,1,1\n"
      "2000000000,1,0\n"
      "3000000000,1,1\n"  // foot 2 lands: step at 3 s
      "4000000000,0,1\n"
      "5000000000,1,1\n"  // foot 1 lands: step at 5 s
      "6000000000,0,0\n"
      "7000000000,1,1\n";  // both land in one sample: two steps at 7 s
  const pdr::Recording r = parse_recording(oxford_folder(kAccelerometer, steps));
  EXPECT_EQ(r.true_step_times_s, (std::vector<double>{3, 5, 7, 7}));
}

TEST(OxfordStepsTest, TakesReadingsOfEveryAccuracyAndRejectsBadAccuraciesAndSwitchValues) {
  std::string acc = kAccelerometer;
  // The second column is Android's accuracy status, 0 (unreliable) .. 3 (high): all readings.
  for (int i = 0; i < 10; ++i) {
    acc += std::to_string(590886300000000 + i * 5000000) + "," + std::to_string(i % 4) + ",0,0,9.8\n";
  }
  acc += "590886400000000,4,0,0,9.8\n";  // line 14: no accuracy status
  std::string steps;
  for (int i = 0; i < 10; ++i) steps += std::to_string(1000000000 + i * 100000000) + ",0,0\n";
  steps += "3000000000,2,0\n";  // line 11: a switch is 0 or 1
  const pdr::Recording r = parse_recording(oxford_folder(acc, steps));
  EXPECT_EQ(r.accelerometer.size(), 13u);
  ASSERT_EQ(r.problems.size(), 2u);
  EXPECT_NE(r.problems[0].find("accelerometer.csv: 1 of 14 lines skipped (1 value out of range, first at line 14"),
            std::string::npos)
      << r.problems[0];
  EXPECT_NE(r.problems[1].find("stepcounter.csv: 1 of 11 lines skipped"), std::string::npos) << r.problems[1];
}

TEST(OxfordStepsTest, StepTimeGoingBackwardsIsDroppedNotReordered) {
  std::string steps = "1000000000,0,0\n2000000000,1,0\n1500000000,0,0\n3000000000,0,0\n4000000000,1,0\n";
  for (int i = 0; i < 10; ++i) steps += std::to_string(5000000000 + i * 100000000) + ",1,0\n";
  const pdr::Recording r = parse_recording(oxford_folder(kAccelerometer, steps));
  // The dropped row does not change the feet's state: 0 -> 1 at 2 s, 1 -> 0 at 3 s, 0 -> 1 at 4 s.
  EXPECT_EQ(r.true_step_times_s, (std::vector<double>{2, 4}));
  ASSERT_EQ(r.problems.size(), 1u);
  EXPECT_NE(r.problems[0].find("time not increasing (sample dropped), first at line 3"), std::string::npos);
}

#pragma once
// A recording in memory: timestamped sensor streams plus optional ground truth.
// Plain data, no behaviour beyond small derived statistics; every file or wire format is
// parsed into this by protocol/.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <map>
#include <string>
#include <vector>

namespace pdr {

/// One reading of a three-axis sensor in device axes as Android defines them
/// (x right, y up the screen, z out of the screen).
struct Vec3Sample {
  double t_s = 0;                  // sensor clock, seconds
  Eigen::Vector3d value{0, 0, 0};  // unit given by the stream
};

struct ScalarSample {
  double t_s = 0;  // sensor clock, seconds
  double value = 0;
};

/// The phone's own fused orientation: rotation from device axes to the world frame
/// (east, north, up), as Android's rotation vector defines it.
struct OrientationSample {
  double t_s = 0;  // sensor clock, seconds
  Eigen::Quaterniond device_to_world = Eigen::Quaterniond::Identity();
};

/// Motion-capture pose of the phone (tyrex-attitude): room frame, z up, metres.
struct MocapPose {
  double t_s = 0;  // sensor clock, seconds
  Eigen::Vector3d position_m{0, 0, 0};
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // as exported, row-major r11..r33
};

/// Surveyed point the walker stood on (IPIN POSI), local east/north metres around the
/// recording's first landmark.
struct Landmark {
  double t_s = 0;  // common clock, seconds
  double east_m = 0;
  double north_m = 0;
  int floor = 0;
};

struct Recording {
  std::string name;    // file or folder name it came from
  std::string format;  // "tyrex-attitude", "oxford-steps", "ipin-logfile", "pdr-recording"
  std::string device;  // manufacturer and model where known

  std::vector<Vec3Sample> accelerometer;  // m/s^2, includes gravity
  std::vector<Vec3Sample> gyroscope;      // rad/s
  std::vector<Vec3Sample> magnetometer;   // microtesla, uncalibrated
  // Android's own hard-iron estimate at each magnetometer sample (same times), microtesla;
  // Android's calibrated field is magnetometer - magnetometer_bias. Empty where unknown.
  std::vector<Vec3Sample> magnetometer_bias;
  std::vector<ScalarSample> pressure;  // hPa (= mbar)
  std::vector<OrientationSample> orientation;

  // The recording's common clock (IPIN AppTimestamp, tyrex first column) minus the sensor
  // clock, seconds. Zero where they are the same clock.
  double common_minus_sensor_s = 0;

  // Ground truth, empty where the source has none.
  std::vector<MocapPose> mocap;
  std::vector<double> true_step_times_s;  // sensor clock
  std::vector<Landmark> landmarks;
  double landmark_origin_lat_deg = 0;
  double landmark_origin_lon_deg = 0;

  // Lines or records skipped while parsing: one summary per file or stream, with counts
  // and the first line of each kind.
  std::vector<std::string> problems;
  // Free-form facts about the recording (e.g. "user", "placement", "motion" read from a
  // dataset's folder name). Keys are lower_snake_case; values are one line of text.
  std::map<std::string, std::string> metadata;
};

}  // namespace pdr

#pragma once
// The per-user streaming PDR pipeline: raw samples in (any sensor, any interleaving, the phone's
// own timestamps), events out. The offline tool and the daemon run exactly this.

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <variant>
#include <vector>

#include "core/motion_mode.hpp"

namespace pdr {

enum class SensorType { Accelerometer, Gyroscope, Magnetometer, Pressure };

struct RawSample {
  SensorType sensor = SensorType::Accelerometer;
  double t_s = 0;                  // phone's sensor clock, seconds
  Eigen::Vector3d value{0, 0, 0};  // m/s^2 with gravity, rad/s, microtesla; pressure: hPa in x
};

/// One step or stride: where the walker is after it.
struct PositionEvent {
  double t_s = 0;         // sensor clock of the event
  double east_m = 0;      // position, metres east of the start
  double north_m = 0;     // position, metres north of the start
  double heading_deg = 0; // walking direction, clockwise from north
  double length_m = 0;    // horizontal length of this step or stride
  int steps = 0;          // 1 or 2
  MotionMode mode;
  double position_sigma_m = 0;  // 1-sigma horizontal position uncertainty
  double heading_sigma_deg = 0; // 1-sigma heading uncertainty
};

struct ModeChangeEvent {
  double t_s = 0;
  MotionMode from;
  MotionMode to;
};

/// Calibration, disturbance, missing sensor, gap... A short code and a sentence.
struct NoticeEvent {
  double t_s = 0;
  std::string code;  // e.g. "mag_disturbed", "no_gyroscope", "gap"
  std::string text;
};

using PipelineEvent = std::variant<PositionEvent, ModeChangeEvent, NoticeEvent>;

/// Where and how a walk starts (a reset sets it again).
struct StartState {
  double east_m = 0;
  double north_m = 0;
  double heading_deg = 0;
  bool heading_known = false;  // false: the magnetometer gives the heading
};

class Pipeline {
 public:
  Pipeline();

  /// Feeds one raw sample. Never throws on bad data: NaN, duplicates, time going backwards
  /// are dropped and counted (see diagnostics()).
  void push(const RawSample& sample);

  /// Moves the events produced so far into `out` (appends).
  void poll(std::vector<PipelineEvent>& out);

  /// Applies a user's calibration (stride parameters per pose, magnetometer calibration,
  /// declination, height), as the daemon's REST API carries it. Throws std::invalid_argument
  /// naming the offending field; on a throw nothing is changed.
  void apply_calibration(const nlohmann::json& calibration);

  /// Starts over from `start`, keeping the calibration.
  void reset(const StartState& start);

  /// The whole state (bounded in size), to persist and restore a session.
  nlohmann::json snapshot() const;
  /// Throws std::invalid_argument for a snapshot that does not fit.
  void restore(const nlohmann::json& snapshot);

  struct Diagnostics {
    std::size_t samples_in = 0;
    std::size_t samples_dropped = 0;
    std::size_t positions_out = 0;
  };
  Diagnostics diagnostics() const { return diagnostics_; }

 private:
  Diagnostics diagnostics_;
  StartState start_;
  nlohmann::json calibration_ = nlohmann::json::object();
  std::vector<PipelineEvent> pending_;
};

}  // namespace pdr

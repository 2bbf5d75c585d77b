#pragma once
// The per-user streaming PDR pipeline: raw samples in (any sensor, any interleaving, the phone's
// own timestamps), events out. The offline tool and the daemon run exactly this.
//
//   raw samples -> Conditioner (100 Hz grid, 15 Hz low-pass, smoothing)
//   each frame, on_frame:
//     watch_sensors            a missing gyroscope or magnetometer is said, once
//     calibrate_magnetometer   the user's calibration; else learnt online: the ellipsoid fit once
//                              the phone has turned through enough directions, before that the
//                              hard iron from the gyroscope's turns (GyroHardIron); then the hard
//                              iron a calibration leaves over, from the walk's turns
//                              (HardIronRefiner)
//     ModeRecognizer           state x pose (or a forced mode)
//     StepDetector             steps, or strides of two in Swinging/Pocket
//   each step or stride, on_step:
//     collect_stride_frames    the frames since the previous step
//     HeadingEstimator         the pose's heading method; its compass corrects the heading only
//                              while it turns with the gyroscope (walk_heading_deg turns it to
//                              the start heading; announce_heading_source says who heads)
//     stride length            L = a f + b var + c, per pose
//     stride_direction_deg     the heading, plus the lead of a phone held ahead in a turn, less
//                              the trunk's sway
//     advance                  east += L sin(psi), north += L cos(psi)
//
// Memory is bounded: every stage keeps fixed-size buffers, whatever the length of the walk.

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "core/conditioning.hpp"
#include "core/floor_tracker.hpp"
#include "core/gyro_hard_iron.hpp"
#include "core/hard_iron_refiner.hpp"
#include "core/heading_estimator.hpp"
#include "core/lever_arm.hpp"
#include "core/local_frame.hpp"
#include "core/magnetometer_calibration.hpp"
#include "core/mode_model.hpp"
#include "core/mode_recognizer.hpp"
#include "core/motion_mode.hpp"
#include "core/position_fix.hpp"
#include "core/ring_buffer.hpp"
#include "core/step_detector.hpp"
#include "core/step_sway_filter.hpp"
#include "core/stride_length.hpp"

namespace pdr {

enum class SensorType { Accelerometer, Gyroscope, Magnetometer, Pressure };

struct RawSample {
  SensorType sensor = SensorType::Accelerometer;
  double t_s = 0;                  // phone's sensor clock, seconds
  Eigen::Vector3d value{0, 0, 0};  // m/s^2 with gravity, rad/s, microtesla; pressure: hPa in x
};

/// One step or stride: where the walker is after it.
struct PositionEvent {
  double t_s = 0;          // sensor clock of the event
  double east_m = 0;       // position, metres east of the origin
  double north_m = 0;      // position, metres north of the origin
  double heading_deg = 0;  // direction the phone moved over the event, clockwise from north
  double length_m = 0;     // horizontal length of this step or stride
  int steps = 0;           // 1 or 2
  MotionMode mode;
  double position_sigma_m = 0;   // 1-sigma horizontal position uncertainty
  double heading_sigma_deg = 0;  // 1-sigma heading uncertainty
  double height_m = 0;           // barometric height above the start, smoothed (0 without a barometer)
  int floor = 0;                 // the start's floor, changed by the barometer (core/floor_tracker)
  // UTC, seconds since the Unix epoch: pdrd maps the phone's clock (server/stream_clock); the
  // pipeline, which has no wall clock, leaves it unset.
  std::optional<double> t_unix_s{};
  // Where the walk's site (core/site) puts the position on the globe, and the site's id: set by
  // pdrd and `pdr run --site`, which know the site; the pipeline leaves them unset.
  std::optional<GeoPoint> geo{};
  std::string site{};
  // Where map matching (core/matched_walk) moved the position from: the pipeline's own
  // east/north. Unset where the position was not matched.
  std::optional<Eigen::Vector2d> unmatched_en{};
};

struct ModeChangeEvent {
  double t_s = 0;
  MotionMode from;
  MotionMode to;
};

/// Calibration, disturbance, missing sensor, gap... A short code and a sentence.
struct NoticeEvent {
  double t_s = 0;
  // "gap", "no_gyroscope", "no_magnetometer", "mag_calibrated", "mag_disturbed", "mag_clean",
  // "floor_change"...
  std::string code;
  std::string text;
};

using PipelineEvent = std::variant<PositionEvent, ModeChangeEvent, NoticeEvent>;

/// Where and how a walk starts (a reset sets it again).
struct StartState {
  double east_m = 0;
  double north_m = 0;
  double heading_deg = 0;
  bool heading_known = false;  // false: the magnetometer gives the absolute heading
  int floor = 0;               // the floor number the walk starts on
  // false: east_m, north_m are only the walk's own origin, and its first fix places it.
  bool position_known = false;

  template <class A>
  void visit_state(A& a) {
    a(east_m, north_m, heading_deg, heading_known, floor, position_known);
  }
};

/// A user's calibration: what the daemon's REST API and `pdr run --calibration` carry (its JSON
/// form is protocol/user_calibration_json.hpp; `pdr magcal --json` prints one).
struct UserCalibration {
  StrideModel stride;
  std::optional<MagCalibration> magnetometer;  // nullopt: learnt online from the stream
  // What the magnetometer part was fitted from (pdr magcal --json prints its recording's name,
  // format, readings and field CVs): a JSON object's text, kept as given; empty: not said.
  std::string fitted_from_json;
  double declination_deg = 0;      // true minus magnetic north, east positive
  std::optional<double> height_m;  // the walker's height, for the stride defaults
};

/// The walk's state a session keeps between runs (Pipeline::snapshot and restore): position,
/// heading, counts, mode, calibration and the hard iron learnt from the gyroscope. Its JSON
/// form is protocol/pipeline_snapshot_json.hpp.
struct PipelineSnapshot {
  StartState start;
  double east_m = 0, north_m = 0;
  double position_variance_m2 = 0;
  double heading_offset_rad = 0;
  bool heading_offset_pending = false;
  double last_heading_deg = 0;
  MotionMode mode;
  std::size_t positions = 0, steps = 0;
  double distance_m = 0;
  UserCalibration calibration;
  std::optional<Eigen::Vector3d> learnt_hard_iron_ut;
  int floor = 0;        // the floor the walk is on
  bool placed = false;  // a known start or a fix has placed the walk in its frame
};

struct PipelineSettings {
  ConditioningSettings conditioning = kDefaultConditioningSettings;
  StepDetectorSettings steps = kDefaultStepDetectorSettings;
  std::shared_ptr<const ModeModel> mode_model;  // null: no recognition, the mode stays `initial_mode`
  std::optional<MotionMode> forced_mode;        // set: recognition is not used
  MotionMode initial_mode{MovementState::Walking, Pose::Holding};
  double missing_sensor_notice_s = 3.0;  // seconds without gyroscope/magnetometer before saying so
  // After the magnetometer calibration (the user's, or the online fit once it has one), follow
  // the hard iron it leaves over (core/hard_iron_refiner); off: the calibration is applied as it is.
  bool refine_hard_iron = true;
  HardIronRefinerSettings hard_iron = kDefaultHardIronRefinerSettings;
  // Without a calibration of the user's and before the online ellipsoid fit has one, the hard
  // iron comes from how the field turns against the gyroscope (core/gyro_hard_iron); off: the
  // raw field until the ellipsoid fit.
  bool gyro_hard_iron = true;
  GyroHardIronSettings gyro_iron = kDefaultGyroHardIronSettings;
  // The per-stride heading (core/heading_estimator); its declination is the calibration's.
  HeadingEstimatorSettings heading = kDefaultHeadingEstimatorSettings;
  // Each position is headed where the phone moves: in a turn a phone held in front leads the
  // direction it points (core/lever_arm).
  LeverArmSettings lever_arm = kDefaultLeverArmSettings;
  // Consecutive single steps are freed of the trunk's left-right sway (core/step_sway_filter);
  // max_gap_s = 0 turns it off.
  StepSwayFilterSettings step_sway = kDefaultStepSwayFilterSettings;
  // The floor from the barometer, counted from the start's (core/floor_tracker); a site sets
  // its storey height.
  FloorTrackerSettings floors = kDefaultFloorTrackerSettings;
  // How position fixes are weighed against the walk (core/position_fix).
  FixSettings fixes = kDefaultFixSettings;
};

class Pipeline {
 public:
  explicit Pipeline(const PipelineSettings& settings = {});

  /// Feeds one raw sample. Never throws on bad data: NaN, duplicates, time going backwards
  /// are dropped and counted (see diagnostics()).
  void push(const RawSample& sample);

  /// The end of the input: whatever is still waiting in the filters goes out.
  void finish();

  /// Moves the events produced so far into `out` (appends).
  void poll(std::vector<PipelineEvent>& out);

  /// Applies a user's calibration (protocol::parse_user_calibration reads one).
  void apply_calibration(const UserCalibration& calibration);
  const UserCalibration& calibration() const { return calibration_; }

  /// Starts over from `start`, keeping the calibration.
  void reset(const StartState& start);

  /// A position fix (core/position_fix): the position moves towards it as the two
  /// uncertainties say, and the fix's floor, when it has one, becomes the walk's. A walk not yet
  /// placed (its start's position not known) takes its first fix as it is. Emits a position at
  /// the newest sample's time (steps 0, length 0) and a notice, "fix" or "fix_inconsistent".
  /// Throws std::invalid_argument for a fix that is not finite or has no positive sigma;
  /// nothing is changed then.
  FixOutcome apply_fix(const PositionFix& fix);

  /// Another phone streams now: forgets the hard iron learnt from the gyroscope for the
  /// previous one, and starts from `learnt_ut`, the new phone's own from an earlier session
  /// (learnt_hard_iron() then), when known. Throws std::invalid_argument for an offset
  /// beyond a magnetometer's range.
  void switch_phone(const std::optional<Eigen::Vector3d>& learnt_ut);
  /// The hard iron learnt from the gyroscope, once it has pinned two directions.
  std::optional<Eigen::Vector3d> learnt_hard_iron() const;

  /// The walk's state, bounded in size, to persist and restore a session. The signal filters
  /// are not part of it: after a restore they warm up again for about a second.
  PipelineSnapshot snapshot() const;
  /// Throws std::invalid_argument for a snapshot no walk could have left (a learnt hard iron
  /// beyond a magnetometer's range); nothing is changed then.
  void restore(const PipelineSnapshot& snapshot);

  /// The whole walk as it stands, every filter, window and estimate included
  /// (core/state_archive), so that a restart of the process resumes the very same track. A few
  /// hundred kB: for a clean stop, where snapshot() is for a crash. Events not yet polled are
  /// not part of it.
  std::string state() const;
  /// Goes on from a state(). The pipeline must have been made with the same settings and given
  /// the same calibration. Throws std::invalid_argument for a state that does not fit (another
  /// build, other settings, a corrupt one); nothing is changed then.
  void resume(std::string_view state);

  struct Diagnostics {
    std::size_t samples_in = 0;
    std::size_t samples_dropped = 0;  // invalid, out of order, or unknown (conditioner's counts included)
    std::size_t frames = 0;
    std::size_t clock_jumps = 0;  // the sensor clock went back: stages restarted
    std::size_t positions_out = 0;
    std::size_t steps = 0;
    double distance_m = 0;
    MotionMode mode;
    bool has_gyro = false;
    bool has_mag = false;
    MagModel mag_model = MagModel::None;
    double mag_refinement_ut = 0;  // |offset| the hard-iron refiner removes after the calibration
    // Where the hard iron applied now comes from: "uploaded" (the user's calibration), "online
    // fit" (the ellipsoid or sphere fit of the stream), "gyroscope" (core/gyro_hard_iron), or
    // "none" (the field as streamed).
    std::string mag_source = "none";
    GyroHardIron::State gyro_iron;  // the gyroscope's estimate, whether applied or not
    bool compass_trusted = true;    // the compass turns with the gyroscope (core/compass_check)
    int floor = 0;
    // Where the floor comes from: "barometer" once one streams, else "start" (the start's
    // floor, held).
    std::string floor_source = "start";
    std::size_t floor_changes = 0;

    template <class A>
    void visit_state(A& a) {
      a(samples_in, samples_dropped, frames, clock_jumps, positions_out, steps, distance_m, mode, has_gyro, has_mag,
        mag_model, mag_refinement_ut, mag_source, gyro_iron, compass_trusted, floor, floor_source, floor_changes);
    }
  };
  Diagnostics diagnostics() const;
  /// A known start or a fix has placed the walk in its frame (a site's, where it walks in one).
  bool placed() const { return placed_; }

 private:
  void drain_conditioner();
  // One conditioned frame, through the method's steps in order.
  void on_frame(ImuFrame frame);
  void watch_sensors(const ImuFrame& frame);
  void calibrate_magnetometer(ImuFrame& frame);
  // One step or stride: its frames, heading, direction, and the position it leads to.
  void on_step(const StepEvent& step);
  std::size_t collect_stride_frames(const StepEvent& step);
  double walk_heading_deg(const HeadingEstimate& h);
  void announce_heading_source(double t_s, const HeadingEstimate& h);
  double stride_direction_deg(const StepEvent& step, double heading_deg, double length_m,
                              std::span<const ImuFrame> since_start);
  void advance(const StepEvent& step, double length_m, double direction_deg, const HeadingEstimate& h);
  void set_mode(double t_s, MotionMode mode);
  MotionMode with_barometer(double t_s, MotionMode mode) const;
  void on_floor_change(const FloorChange& change);
  PositionEvent position_now(double t_s, double heading_deg);
  void notice(double t_s, std::string code, std::string text);
  void restart_stages();
  void restart_heading();  // a fresh heading estimator for the calibration's declination
  template <class A>
  void visit_state(A& a);

  PipelineSettings settings_;
  UserCalibration calibration_;
  StartState start_;

  Conditioner conditioner_;
  OnlineMagCalibrator online_mag_;
  GyroHardIron gyro_iron_;
  bool gyro_iron_in_use_ = false;     // its offset is applied now
  bool gyro_iron_announced_ = false;  // a notice said so
  HardIronRefiner hard_iron_;
  std::optional<ModeRecognizer> recognizer_;
  StepDetector step_detector_;
  HeadingEstimator heading_;
  StepSwayFilter step_sway_;
  FloorTracker floors_;
  RingBuffer<ImuFrame> recent_frames_;    // the last few seconds, for the stride's heading
  std::vector<ImuFrame> stride_scratch_;  // reserved once

  MotionMode mode_;
  double east_m_ = 0, north_m_ = 0;
  double position_variance_m2_ = 0;
  double heading_offset_rad_ = 0;  // added to the estimated heading (known start heading)
  bool heading_offset_pending_ = false;
  double last_heading_deg_ = 0;  // held while no heading estimate is usable
  double last_heading_sigma_deg_ = 180;
  bool placed_ = false;               // a known start or a fix put the walk in its frame
  std::optional<double> newest_t_s_;  // newest sample time seen, any sensor
  std::optional<double> last_step_t_s_;
  bool disturbed_ = false;
  bool compass_trusted_ = true;
  std::optional<double> gyro_missing_since_s_, mag_missing_since_s_;
  bool gyro_notice_sent_ = false, mag_notice_sent_ = false;

  Diagnostics counters_;
  std::vector<PipelineEvent> pending_;
};

}  // namespace pdr

#pragma once
// The magnetometer's hard iron from the rotation the gyroscope measures, from any start.
//
// In the room the Earth's field is constant, so in device axes it turns against the phone's own
// rotation: with R_i the phone's attitude at reading i, the true field m_j = A m_i, where
// A = R_j^T R_i is the rotation the gyroscope integrates from i to j. A reading is h = m + b
// with b the hard iron, so every pair of readings gives three linear equations in b alone:
//
//     (I - A) b = h_j - A h_i
//
// (Troni and Whitcomb's "adaptive identification"; Kok and Schoen's gyro-aided calibration).
// Unlike the ellipsoid fit it needs no coverage of the sphere: a turn about one axis pins the
// two components of b across that axis, whatever b is, even hundreds of microtesla away. The
// component along the axis stays open, and it is also the one that does not move the heading
// while the phone keeps that tilt; the sway of a walk (a few degrees of pitch and roll per
// step) pins it slowly. Only a place whose field changes (a magnet, a steel door) breaks the
// equations: once an estimate stands, a pair far from it is left out.
//
// Least squares over pairs `lag_s` apart, with a fading memory and a prior of zero (most phones'
// streams are already calibrated by the operating system, which then leaves little over) that
// only holds a direction no rotation has pinned.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>

#include "core/imu_frame.hpp"
#include "core/ring_buffer.hpp"

namespace pdr {

struct GyroHardIronSettings {
  double lag_s = 0.5;                   // seconds between the two readings of a pair
  double min_pair_rotation_rad = 0.05;  // a pair that turned less says little: left out
  double memory_s = 300;                // seconds: time constant of the fading memory (a phone's
                                        // hard iron moves over hours, not within a walk)
  double max_gap_s = 0.1;               // a longer gap between frames restarts the integration
  double prior_sigma_ut = 1000;         // microtesla, per axis: what is known of the hard iron before
                                        // any turn (phones ship with offsets of hundreds); a direction
                                        // no turn has pinned stays at zero with that uncertainty
  double converged_sigma_ut = 3;        // a direction counts as pinned when b's standard error along
                                        // it is under this, microtesla
  double max_pair_residual_ut = 6;      // once converged, a pair whose residual exceeds this and
                                        // 4 times the typical one is a disturbance: left out
  double max_variance_ratio = 0.5;      // the offset is used only while it makes the variance of the
                                        // squared field strength this much smaller
};

inline constexpr GyroHardIronSettings kDefaultGyroHardIronSettings{};

class GyroHardIron {
 public:
  struct State {
    Eigen::Vector3d offset_ut{0, 0, 0};  // the hard iron, microtesla, device axes
    int pinned_directions = 0;           // 0..3: directions of b with a small standard error
    double rotation_seen_deg = 0;        // gyroscope rotation integrated since reset, degrees
    double residual_ut = 0;              // RMS of a pair's residual |(I - A) b - (h_j - A h_i)|
    std::size_t pairs = 0;               // pairs used
    std::size_t pairs_left_out = 0;      // pairs left out as disturbed
    // Variance of |h - b|^2 over the memory against that of |h|^2: under 1, the offset makes
    // the field's strength steadier.
    double variance_ratio = 1;
    bool steadier = false;   // variance_ratio under max_variance_ratio
    bool converged = false;  // see converged()

    template <class A>
    void visit_state(A& a) {
      a(offset_ut, pinned_directions, rotation_seen_deg, residual_ut, pairs, pairs_left_out, variance_ratio, steadier,
        converged);
    }
  };

  /// Throws std::invalid_argument for settings that are not positive and finite.
  explicit GyroHardIron(const GyroHardIronSettings& settings = kDefaultGyroHardIronSettings);

  /// One frame with its gyroscope and raw magnetometer reading (frames without either, or not
  /// finite, are skipped and restart the integration). True when the estimate was updated.
  bool update(const ImuFrame& frame);

  /// Two pinned directions (enough for the heading of a phone that keeps its tilt), and the
  /// offset makes the field's strength steadier than the readings as they are: a stream that
  /// the operating system calibrated already, but whose calibration jumps, breaks the equations,
  /// and an offset fitted to them would only add an error.
  bool converged() const { return state_.converged; }
  const State& state() const { return state_; }
  /// Starts from an offset learnt before (an earlier session of the same phone), as if turns
  /// had pinned it: new pairs move it as they come, and the field-strength test (converged())
  /// still waits for the stream's own readings. Non-finite offsets are ignored.
  void seed(const Eigen::Vector3d& offset_ut);
  Eigen::Vector3d apply(const Eigen::Vector3d& raw_ut) const { return raw_ut - state_.offset_ut; }
  void reset();

  /// Every member that changes, for core/state_archive.
  template <class A>
  void visit_state(A& a) {
    a(history_, lag_frames_, last_t_s_, running_, gating_, attitude_, normal_, rhs_, y_squares_, weight_, m_weight_,
      m_h_, m_hh_, m_qh_, m_q_, m_qq_, since_solve_, state_);
  }

 private:
  struct Reading {
    double t_s = 0;
    Eigen::Quaterniond attitude = Eigen::Quaterniond::Identity();  // device to a fixed frame
    Eigen::Vector3d raw_ut{0, 0, 0};

    template <class A>
    void visit_state(A& a) {
      a(t_s, attitude, raw_ut);
    }
  };

  void solve();
  double squared_strength_variance(const Eigen::Vector3d& b) const;
  double frames_per_independent_pair() const;
  Eigen::Matrix3d prior_information(double noise2) const;

  GyroHardIronSettings settings_;
  RingBuffer<Reading> history_;
  std::size_t lag_frames_ = 0;  // set from the first frames' spacing
  double last_t_s_ = 0;
  bool running_ = false;
  bool gating_ = false;  // set once converged: from then on disturbed pairs are left out
  Eigen::Quaterniond attitude_ = Eigen::Quaterniond::Identity();
  // Fading sums over pairs: sum M^T M, sum M^T y, sum y^T y, and the weight of the pairs.
  Eigen::Matrix3d normal_ = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs_ = Eigen::Vector3d::Zero();
  double y_squares_ = 0;
  double weight_ = 0;
  // Fading moments of the readings h, for the variance of |h - b|^2: the weight, sum h,
  // sum h h^T, sum |h|^2 h, sum |h|^2, sum |h|^4.
  double m_weight_ = 0;
  Eigen::Vector3d m_h_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d m_hh_ = Eigen::Matrix3d::Zero();
  Eigen::Vector3d m_qh_ = Eigen::Vector3d::Zero();
  double m_q_ = 0, m_qq_ = 0;
  std::size_t since_solve_ = 0;
  State state_;
};

}  // namespace pdr

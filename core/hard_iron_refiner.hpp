#pragma once
// Follows a phone's hard iron after its calibration was made. The hard iron moves: between the
// tyrex phone's calibration sessions by as much as the Earth's horizontal
// field, and a magnetic heading computed with the wrong one swings back and forth instead of
// turning (a walker circling a room drifts off in a straight line). A walk does not turn the
// phone through the directions an ellipsoid fit needs, but it does turn it about the vertical:
// the calibrated readings trace a circle (phone held flat) or a band of the sphere, whose
// centre is the offset still left over.
//
// Model: refined = calibrated - offset. The sphere |calibrated - offset| = field in its linear
// form |c|^2 = 2 c . offset + k (k = field^2 - |offset|^2), least squares over the readings
// with a fading memory, and ridges on the offset and on k: a direction the readings do not pin
// (the vertical of a phone that stays flat) keeps the calibration's offset and field.

#include <Eigen/Core>
#include <cstddef>

namespace pdr {

struct HardIronRefinerSettings {
  double memory_readings = 6000;     // readings: time constant of the fit's fading memory (1 min
                                     // of the pipeline's 100 Hz frames). A phone's hard iron moves
                                     // over hours or days; a walk turns through every heading
                                     // within tens of seconds
  std::size_t min_readings = 500;    // readings before the first fit (5 s)
  std::size_t refit_interval = 250;  // readings between fits (2.5 s)
  double min_sweep_ut = 10;          // microtesla: the readings in memory must spread at least
                                     // this far (standard deviation x sqrt 2) in two directions,
                                     // i.e. the phone turned: a walk facing one way pins nothing
  double ridge = 0.001;              // the ridges' weight (offset towards the calibration's,
                                     // field towards its field), relative to the readings' own
                                     // (one per reading): any turned-through direction outweighs it
  double max_offset_ut = 40;         // microtesla: a larger correction is a fit to something
                                     // else (a disturbance), not a moved hard iron
  double min_field_ut = 15;          // microtesla: the fitted field must be an Earth field
  double max_field_ut = 80;
  double max_deviation = 0.25;  // once a fit is accepted, a reading this far (relative)
                                // from its field is a disturbance (a magnet, a steel
                                // door): left out
  double max_residual = 0.1;    // RMS of (|refined|^2 - field^2) / field^2 over the memory
};

inline constexpr HardIronRefinerSettings kDefaultHardIronRefinerSettings{};

class HardIronRefiner {
 public:
  struct Diagnostics {
    std::size_t readings = 0;  // given
    std::size_t left_out = 0;  // non-finite, or off the field by more than max_deviation
    std::size_t fits = 0;      // tried
    std::size_t accepted_fits = 0;

    template <class A>
    void visit_state(A& a) {
      a(readings, left_out, fits, accepted_fits);
    }
  };

  /// Throws std::invalid_argument for settings that are not positive and finite.
  explicit HardIronRefiner(const HardIronRefinerSettings& settings = kDefaultHardIronRefinerSettings);

  /// One calibrated reading, microtesla, device axes. True when a fit was accepted.
  bool update(const Eigen::Vector3d& calibrated_ut);

  /// The reading with the offset left over removed (unchanged before the first accepted fit).
  Eigen::Vector3d apply(const Eigen::Vector3d& calibrated_ut) const { return calibrated_ut - offset_ut_; }

  const Eigen::Vector3d& offset_ut() const { return offset_ut_; }
  double field_ut() const { return field_ut_; }  // 0 before the first accepted fit
  const Diagnostics& diagnostics() const { return diagnostics_; }
  /// Forgets every reading. `expected_field_ut`: the calibration's field strength, which the
  /// fit leans towards where the readings leave it open (0 or not finite: none).
  void reset(double expected_field_ut = 0);

  /// Every member that changes, for core/state_archive.
  template <class A>
  void visit_state(A& a) {
    a(fade_, expected_field_ut_, normal_, rhs_, t_squares_, weight_, mean_magnitude_ut_, accepted_readings_, offset_ut_,
      field_ut_, diagnostics_);
  }

 private:
  bool refit();

  HardIronRefinerSettings settings_;
  double fade_ = 1;  // each reading's weight shrinks by this per newer reading
  double expected_field_ut_ = 0;
  // The fading least-squares sums, in v = (2c, 1), t = |c|^2: sum v v^T, sum v t, sum t^2,
  // sum of weights; and the fading mean |c| (the field before the first fit).
  Eigen::Matrix4d normal_ = Eigen::Matrix4d::Zero();
  Eigen::Vector4d rhs_ = Eigen::Vector4d::Zero();
  double t_squares_ = 0;
  double weight_ = 0;
  double mean_magnitude_ut_ = 0;
  std::size_t accepted_readings_ = 0;
  Eigen::Vector3d offset_ut_{0, 0, 0};
  double field_ut_ = 0;
  Diagnostics diagnostics_;
};

}  // namespace pdr

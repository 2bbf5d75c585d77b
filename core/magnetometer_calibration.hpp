#pragma once
// Magnetometer calibration: hard iron (an offset) and soft iron (a 3x3 matrix), from raw
// readings taken while the phone turns through many orientations. The readings of a
// constant field then lie on an ellipsoid; a least-squares fit of the general quadric
// (9 parameters, as in the paper) gives its centre (the offset) and shape (the matrix),
// accepted only when gates pass: enough orientation coverage, a plausible Earth field
// (15-80 microtesla), a small fit residual and a mild shape. Otherwise it falls back to a
// sphere (offset and field strength, 4 parameters), which needs far less coverage, and
// failing that to no calibration.
//
// Model: calibrated = soft_iron * (raw - offset_ut), with soft_iron symmetric and of
// determinant 1 (it reshapes the ellipsoid to a sphere without changing its volume), so that
// |calibrated| = field_ut on the fitted surface.

#include <Eigen/Core>
#include <cstddef>
#include <span>
#include <string_view>
#include <vector>

namespace pdr {

struct MagCalibrationSettings {
  int direction_bins = 100;             // cells of the sphere of field directions (equal areas)
  double min_ellipsoid_coverage = 0.5;  // fraction of cells hit to fit 9 parameters
  double min_sphere_coverage = 0.15;    // fraction of cells hit to fit offset and radius
  double min_field_ut = 15;             // microtesla: the Earth's field is 25-65 everywhere;
  double max_field_ut = 80;             // outside this band the fit locked onto something else
  double max_residual = 0.03;           // RMS of (|calibrated| - field) / field
  double max_axis_ratio = 1.5;          // longest / shortest ellipsoid axis; phone soft iron
                                        // is a few percent, a stronger shape is a bad fit
  std::size_t min_samples = 30;         // finite readings needed before trying
};

inline constexpr MagCalibrationSettings kDefaultMagCalibrationSettings{};

enum class MagModel { None, Sphere, Ellipsoid };

/// Why a model was not accepted.
enum class MagFitIssue {
  None,  // accepted (or not tried because a better model was)
  TooFewSamples,
  PoorCoverage,      // the readings span too few directions for this model
  Degenerate,        // the least-squares system or the quadric is not an ellipsoid
  FieldOutOfRange,   // fitted field outside min_field_ut..max_field_ut
  ShapeTooStrong,    // axis ratio above max_axis_ratio
  ResidualTooLarge,  // above max_residual
};

std::string_view to_string(MagModel model);
std::string_view to_string(MagFitIssue issue);

/// With model None, the other fields describe the rejected sphere fit (when there was one),
/// for diagnostics; apply() ignores them.
struct MagCalibration {
  MagModel model = MagModel::None;                          // None: apply() returns the raw reading
  Eigen::Vector3d offset_ut{0, 0, 0};                       // hard iron, microtesla
  Eigen::Matrix3d soft_iron = Eigen::Matrix3d::Identity();  // symmetric, determinant 1
  double field_ut = 0;                                      // fitted field strength, microtesla
  double residual = 0;                              // RMS of (|calibrated| - field) / field over the fitted readings
  double coverage = 0;                              // fraction of direction cells hit, about the fitted centre
  std::size_t samples = 0;                          // finite readings fitted
  MagFitIssue ellipsoid_issue = MagFitIssue::None;  // why the ellipsoid was not used
  MagFitIssue sphere_issue = MagFitIssue::None;     // why the sphere was not used (model None)

  template <class A>
  void visit_state(A& a) {
    a(model, offset_ut, soft_iron, field_ut, residual, coverage, samples, ellipsoid_issue, sphere_issue);
  }
};

/// Fits a calibration to raw readings (microtesla, device axes). Non-finite readings are
/// ignored. Never throws for bad data: the result says what failed.
MagCalibration fit_mag_calibration(std::span<const Eigen::Vector3d> raw_ut,
                                   const MagCalibrationSettings& settings = kDefaultMagCalibrationSettings);

/// Calibrated field, microtesla, device axes.
Eigen::Vector3d apply(const MagCalibration& calibration, const Eigen::Vector3d& raw_ut);

/// Coefficient of variation (standard deviation / mean) of the magnitudes of finite
/// readings; 0 for fewer than two. A well calibrated, undisturbed field has a small one.
double magnitude_cv(std::span<const Eigen::Vector3d> field_ut);

/// Fraction (0..1) of `bins` equal-area cells of the sphere hit by the directions of
/// readings - centre_ut.
double direction_coverage(std::span<const Eigen::Vector3d> raw_ut, const Eigen::Vector3d& centre_ut, int bins);

struct OnlineMagCalibrationSettings {
  MagCalibrationSettings fit = kDefaultMagCalibrationSettings;
  int refit_new_cells = 5;                    // refit when this many more direction cells are filled
  std::size_t refit_interval_samples = 3000;  // and at least this often (60 s at 50 Hz), to
                                              // follow a slowly changing hard iron
};

inline constexpr OnlineMagCalibrationSettings kDefaultOnlineMagCalibrationSettings{};

/// Per-session calibration from a live stream. Memory is bounded: it keeps the newest reading
/// per direction cell (about the current centre estimate) and refits from those as coverage
/// grows; a fit replaces the current calibration when it passes the gates.
class OnlineMagCalibrator {
 public:
  struct Diagnostics {
    std::size_t samples = 0;       // readings given
    std::size_t rejected = 0;      // non-finite or absurd
    std::size_t filled_cells = 0;  // direction cells holding a reading
    std::size_t fits = 0;          // fits tried
    std::size_t accepted_fits = 0;

    template <class A>
    void visit_state(A& a) {
      a(samples, rejected, filled_cells, fits, accepted_fits);
    }
  };

  /// Throws std::invalid_argument for direction_bins outside 6..10000 or a refit setting
  /// below 1.
  explicit OnlineMagCalibrator(const OnlineMagCalibrationSettings& settings = kDefaultOnlineMagCalibrationSettings);

  /// One raw reading, microtesla. True when it produced a newly accepted calibration.
  bool update(const Eigen::Vector3d& raw_ut);

  /// The last accepted calibration (model None before the first).
  const MagCalibration& calibration() const { return calibration_; }
  Diagnostics diagnostics() const;
  void reset();

  /// Every member that changes, for core/state_archive.
  template <class A>
  void visit_state(A& a) {
    a(cells_, centre_ut_, calibration_, diagnostics_, filled_at_last_fit_, samples_at_last_fit_);
  }

 private:
  struct Cell {
    Eigen::Vector3d raw_ut{0, 0, 0};
    std::size_t sequence = 0;  // 0 = empty; otherwise which reading it was (newest wins)

    template <class A>
    void visit_state(A& a) {
      a(raw_ut, sequence);
    }
  };

  int cell_of(const Eigen::Vector3d& raw_ut) const;
  void rebin();
  bool refit();

  OnlineMagCalibrationSettings settings_;
  std::vector<Eigen::Vector3d> cell_directions_;  // unit vectors, one per cell
  std::vector<Cell> cells_;
  Eigen::Vector3d centre_ut_{0, 0, 0};  // fitted offset, or the running mean before a fit
  MagCalibration calibration_;
  Diagnostics diagnostics_;
  std::size_t filled_at_last_fit_ = 0;
  std::size_t samples_at_last_fit_ = 0;
  std::vector<Eigen::Vector3d> scratch_;  // fit input, reserved once
};

}  // namespace pdr

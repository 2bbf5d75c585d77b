#include "core/hard_iron_refiner.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <stdexcept>

namespace pdr {

HardIronRefiner::HardIronRefiner(const HardIronRefinerSettings& settings) : settings_(settings) {
  const auto positive = [](double v) { return std::isfinite(v) && v > 0; };
  if (!(settings.memory_readings >= 1) || !std::isfinite(settings.memory_readings) || settings.min_readings < 1 ||
      settings.refit_interval < 1 || !positive(settings.min_sweep_ut) || !positive(settings.ridge) ||
      !positive(settings.max_offset_ut) || !positive(settings.min_field_ut) ||
      !(settings.max_field_ut > settings.min_field_ut) || !std::isfinite(settings.max_field_ut) ||
      !positive(settings.max_deviation) || !positive(settings.max_residual)) {
    throw std::invalid_argument("hard iron refiner settings must be positive and finite (max field above min)");
  }
  fade_ = 1.0 - 1.0 / settings.memory_readings;
}

void HardIronRefiner::reset(double expected_field_ut) {
  *this = HardIronRefiner(settings_);
  if (std::isfinite(expected_field_ut) && expected_field_ut > 0) expected_field_ut_ = expected_field_ut;
}

bool HardIronRefiner::update(const Eigen::Vector3d& calibrated_ut) {
  ++diagnostics_.readings;
  if (!calibrated_ut.allFinite()) {
    ++diagnostics_.left_out;
    return false;
  }
  // Before the first fit the offset may be far off and the magnitudes spread by twice its
  // size: the readings that show it would be the ones left out.
  const double magnitude_ut = (calibrated_ut - offset_ut_).norm();
  if (field_ut_ > 0 && std::abs(magnitude_ut - field_ut_) > settings_.max_deviation * field_ut_) {
    ++diagnostics_.left_out;
    return false;
  }
  const Eigen::Vector4d v(2 * calibrated_ut.x(), 2 * calibrated_ut.y(), 2 * calibrated_ut.z(), 1);
  const double t = calibrated_ut.squaredNorm();
  normal_ = fade_ * normal_ + v * v.transpose();
  rhs_ = fade_ * rhs_ + v * t;
  t_squares_ = fade_ * t_squares_ + t * t;
  weight_ = fade_ * weight_ + 1;
  mean_magnitude_ut_ += (calibrated_ut.norm() - mean_magnitude_ut_) / std::min(weight_, settings_.memory_readings);
  ++accepted_readings_;
  if (accepted_readings_ < settings_.min_readings || accepted_readings_ % settings_.refit_interval != 0) return false;
  return refit();
}

bool HardIronRefiner::refit() {
  ++diagnostics_.fits;
  // The readings' spread from the sums: normal_ holds 4 sum c c^T, 2 sum c and the weight.
  const Eigen::Vector3d mean = normal_.block<3, 1>(0, 3) / (2 * weight_);
  const Eigen::Matrix3d covariance = normal_.topLeftCorner<3, 3>() / (4 * weight_) - mean * mean.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> spread(covariance, Eigen::EigenvaluesOnly);
  if (!(spread.eigenvalues()[1] >= settings_.min_sweep_ut * settings_.min_sweep_ut / 2)) return false;
  // The ridge in the units of the sums: each reading adds about 4 |c|^2 to an offset term.
  Eigen::Matrix4d a = normal_;
  const double ridge = settings_.ridge * weight_ * 4 * mean_magnitude_ut_ * mean_magnitude_ut_;
  for (int i = 0; i < 3; ++i) a(i, i) += ridge;
  // And one on k towards the calibration's field (with the offset small, k = field^2): a
  // phone that stays flat sees a constant vertical component, and the vertical offset and the
  // field would trade off freely against each other.
  Eigen::Vector4d b = rhs_;
  if (expected_field_ut_ > 0) {
    a(3, 3) += settings_.ridge * weight_;
    b[3] += settings_.ridge * weight_ * expected_field_ut_ * expected_field_ut_;
  }
  const Eigen::LDLT<Eigen::Matrix4d> solver(a);
  if (solver.info() != Eigen::Success) return false;
  const Eigen::Vector4d x = solver.solve(b);
  const Eigen::Vector3d offset = x.head<3>();
  const double field_squared = x[3] + offset.squaredNorm();
  if (!x.allFinite() || !(field_squared > 0)) return false;
  const double field = std::sqrt(field_squared);
  // sum w (t - v.x)^2 from the sums, without the readings.
  const double squares = t_squares_ - 2 * x.dot(rhs_) + x.dot(normal_ * x);
  const double residual = std::sqrt(std::max(0.0, squares) / weight_) / field_squared;
  if (offset.norm() > settings_.max_offset_ut || field < settings_.min_field_ut || field > settings_.max_field_ut ||
      residual > settings_.max_residual) {
    return false;
  }
  offset_ut_ = offset;
  field_ut_ = field;
  ++diagnostics_.accepted_fits;
  return true;
}

}  // namespace pdr

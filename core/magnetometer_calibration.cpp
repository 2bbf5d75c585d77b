#include "core/magnetometer_calibration.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <iterator>
#include <numbers>
#include <optional>
#include <stdexcept>

namespace pdr {

namespace {

// No magnetometer reads this much (microtesla); such a reading is corrupt.
constexpr double kMaxAbsReading_ut = 1e4;
constexpr int kMinBins = 6;
constexpr int kMaxBins = 1000;

bool usable(const Eigen::Vector3d& m) { return m.allFinite() && m.cwiseAbs().maxCoeff() <= kMaxAbsReading_ut; }

// N nearly equal-area cells of the sphere: the Voronoi cells of a Fibonacci lattice.
std::vector<Eigen::Vector3d> fibonacci_directions(int n) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(static_cast<std::size_t>(n));
  const double golden_angle = std::numbers::pi * (3 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1 - (2 * i + 1) / static_cast<double>(n);
    const double r = std::sqrt(1 - z * z);
    out.emplace_back(r * std::cos(golden_angle * i), r * std::sin(golden_angle * i), z);
  }
  return out;
}

// Cell of direction `v` (any length > 0); -1 for a zero vector.
int nearest_direction(const std::vector<Eigen::Vector3d>& directions, const Eigen::Vector3d& v) {
  const double norm = v.norm();
  if (!(norm > 0)) return -1;
  int best = 0;
  double best_dot = -2;
  for (std::size_t i = 0; i < directions.size(); ++i) {
    const double dot = directions[i].dot(v) / norm;
    if (dot > best_dot) {
      best_dot = dot;
      best = static_cast<int>(i);
    }
  }
  return best;
}

// Readings moved to their mean and scaled to unit RMS radius, so that the least-squares
// systems are well conditioned whatever the offset (hundreds of microtesla on some phones).
struct Normalisation {
  Eigen::Vector3d mean{0, 0, 0};
  double scale = 1;
};

Normalisation normalisation(std::span<const Eigen::Vector3d> raw) {
  Normalisation n;
  for (const auto& m : raw) n.mean += m;
  n.mean /= static_cast<double>(raw.size());
  double sum_sq = 0;
  for (const auto& m : raw) sum_sq += (m - n.mean).squaredNorm();
  n.scale = std::sqrt(sum_sq / static_cast<double>(raw.size()));
  if (!(n.scale > 0)) n.scale = 1;
  return n;
}

// A fitted shape before the gates: centre and the matrix M of (m - c)^T M (m - c) = 1.
struct Quadric {
  Eigen::Vector3d centre_ut{0, 0, 0};
  Eigen::Matrix3d shape = Eigen::Matrix3d::Identity();  // 1 / microtesla^2
};

// General quadric x^T Q x + 2 u^T x = 1 (in normalised coordinates), least squares.
std::optional<Quadric> fit_ellipsoid(std::span<const Eigen::Vector3d> raw, const Normalisation& n) {
  Eigen::MatrixXd design(static_cast<Eigen::Index>(raw.size()), 9);
  for (std::size_t i = 0; i < raw.size(); ++i) {
    const Eigen::Vector3d p = (raw[i] - n.mean) / n.scale;
    design.row(static_cast<Eigen::Index>(i)) << p.x() * p.x(), p.y() * p.y(), p.z() * p.z(), 2 * p.y() * p.z(),
        2 * p.x() * p.z(), 2 * p.x() * p.y(), 2 * p.x(), 2 * p.y(), 2 * p.z();
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(design);
  if (qr.rank() < 9) return std::nullopt;
  const Eigen::VectorXd theta = qr.solve(Eigen::VectorXd::Ones(design.rows()));
  Eigen::Matrix3d q;
  q << theta[0], theta[5], theta[4], theta[5], theta[1], theta[3], theta[4], theta[3], theta[2];
  const Eigen::Vector3d u = theta.tail<3>();
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(q);
  if (!lu.isInvertible()) return std::nullopt;
  const Eigen::Vector3d c = -lu.solve(u);
  // (x - c)^T Q (x - c) = 1 + c^T Q c
  const double s = 1 + c.dot(q * c);
  if (!std::isfinite(s) || s == 0) return std::nullopt;
  Quadric out;
  out.centre_ut = n.mean + n.scale * c;
  out.shape = q / (s * n.scale * n.scale);
  return out;
}

// Sphere |x - c|^2 = r^2 as the linear system 2 c.x + (r^2 - |c|^2) = |x|^2.
std::optional<Quadric> fit_sphere(std::span<const Eigen::Vector3d> raw, const Normalisation& n) {
  Eigen::MatrixXd design(static_cast<Eigen::Index>(raw.size()), 4);
  Eigen::VectorXd rhs(design.rows());
  for (std::size_t i = 0; i < raw.size(); ++i) {
    const Eigen::Vector3d p = (raw[i] - n.mean) / n.scale;
    design.row(static_cast<Eigen::Index>(i)) << 2 * p.x(), 2 * p.y(), 2 * p.z(), 1;
    rhs[static_cast<Eigen::Index>(i)] = p.squaredNorm();
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(design);
  if (qr.rank() < 4) return std::nullopt;
  const Eigen::Vector4d theta = qr.solve(rhs);
  const Eigen::Vector3d c = theta.head<3>();
  const double r2 = theta[3] + c.squaredNorm();
  if (!(r2 > 0)) return std::nullopt;
  Quadric out;
  out.centre_ut = n.mean + n.scale * c;
  out.shape = Eigen::Matrix3d::Identity() / (r2 * n.scale * n.scale);
  return out;
}

// Turns a quadric into a calibration and applies the gates; issue None when accepted.
MagFitIssue judge(const std::optional<Quadric>& quadric, MagModel model, std::span<const Eigen::Vector3d> raw,
                  const MagCalibrationSettings& settings, MagCalibration& out) {
  if (!quadric) return MagFitIssue::Degenerate;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(quadric->shape);
  if (eig.info() != Eigen::Success || !(eig.eigenvalues().minCoeff() > 0)) return MagFitIssue::Degenerate;
  const Eigen::Vector3d radii = eig.eigenvalues().cwiseSqrt().cwiseInverse();
  MagCalibration cal;
  cal.model = model;
  cal.offset_ut = quadric->centre_ut;
  cal.field_ut = std::cbrt(radii.prod());
  cal.soft_iron =
      cal.field_ut * eig.eigenvectors() * eig.eigenvalues().cwiseSqrt().asDiagonal() * eig.eigenvectors().transpose();
  cal.samples = raw.size();
  cal.coverage = direction_coverage(raw, cal.offset_ut, settings.direction_bins);
  double sum_sq = 0;
  for (const auto& m : raw) {
    const double e = apply(cal, m).norm() / cal.field_ut - 1;
    sum_sq += e * e;
  }
  cal.residual = std::sqrt(sum_sq / static_cast<double>(raw.size()));
  out = cal;

  const double min_coverage =
      model == MagModel::Ellipsoid ? settings.min_ellipsoid_coverage : settings.min_sphere_coverage;
  if (cal.coverage < min_coverage) return MagFitIssue::PoorCoverage;
  if (!(cal.field_ut >= settings.min_field_ut && cal.field_ut <= settings.max_field_ut)) {
    return MagFitIssue::FieldOutOfRange;
  }
  if (radii.maxCoeff() > settings.max_axis_ratio * radii.minCoeff()) return MagFitIssue::ShapeTooStrong;
  if (!(cal.residual <= settings.max_residual)) return MagFitIssue::ResidualTooLarge;
  return MagFitIssue::None;
}

}  // namespace

std::string_view to_string(MagModel model) {
  switch (model) {
    case MagModel::None: return "none";
    case MagModel::Sphere: return "sphere";
    case MagModel::Ellipsoid: return "ellipsoid";
  }
  return "?";
}

std::string_view to_string(MagFitIssue issue) {
  switch (issue) {
    case MagFitIssue::None: return "none";
    case MagFitIssue::TooFewSamples: return "too_few_samples";
    case MagFitIssue::PoorCoverage: return "poor_coverage";
    case MagFitIssue::Degenerate: return "degenerate";
    case MagFitIssue::FieldOutOfRange: return "field_out_of_range";
    case MagFitIssue::ShapeTooStrong: return "shape_too_strong";
    case MagFitIssue::ResidualTooLarge: return "residual_too_large";
  }
  return "?";
}

MagCalibration fit_mag_calibration(std::span<const Eigen::Vector3d> raw_ut, const MagCalibrationSettings& settings) {
  std::vector<Eigen::Vector3d> readings;
  readings.reserve(raw_ut.size());
  std::copy_if(raw_ut.begin(), raw_ut.end(), std::back_inserter(readings), usable);
  MagCalibration none;
  none.samples = readings.size();
  if (readings.size() < std::max<std::size_t>(settings.min_samples, 9)) {
    none.ellipsoid_issue = none.sphere_issue = MagFitIssue::TooFewSamples;
    return none;
  }
  const Normalisation n = normalisation(readings);
  MagCalibration ellipsoid;
  none.ellipsoid_issue = judge(fit_ellipsoid(readings, n), MagModel::Ellipsoid, readings, settings, ellipsoid);
  if (none.ellipsoid_issue == MagFitIssue::None) return ellipsoid;
  MagCalibration sphere;
  none.sphere_issue = judge(fit_sphere(readings, n), MagModel::Sphere, readings, settings, sphere);
  if (none.sphere_issue == MagFitIssue::None) {
    sphere.ellipsoid_issue = none.ellipsoid_issue;
    return sphere;
  }
  // Say how far the rejected sphere got (coverage, field, residual), but apply nothing.
  if (none.sphere_issue != MagFitIssue::Degenerate) {
    sphere.model = MagModel::None;
    sphere.ellipsoid_issue = none.ellipsoid_issue;
    sphere.sphere_issue = none.sphere_issue;
    return sphere;
  }
  return none;
}

Eigen::Vector3d apply(const MagCalibration& calibration, const Eigen::Vector3d& raw_ut) {
  if (calibration.model == MagModel::None) return raw_ut;
  return calibration.soft_iron * (raw_ut - calibration.offset_ut);
}

double magnitude_cv(std::span<const Eigen::Vector3d> field_ut) {
  double sum = 0, sum_sq = 0;
  std::size_t n = 0;
  for (const auto& m : field_ut) {
    if (!m.allFinite()) continue;
    const double norm = m.norm();
    sum += norm;
    sum_sq += norm * norm;
    ++n;
  }
  if (n < 2 || !(sum > 0)) return 0;
  const double mean = sum / static_cast<double>(n);
  const double variance = std::max(0.0, sum_sq / static_cast<double>(n) - mean * mean);
  return std::sqrt(variance) / mean;
}

double direction_coverage(std::span<const Eigen::Vector3d> raw_ut, const Eigen::Vector3d& centre_ut, int bins) {
  bins = std::clamp(bins, kMinBins, kMaxBins);
  const std::vector<Eigen::Vector3d> directions = fibonacci_directions(bins);
  std::vector<bool> hit(directions.size(), false);
  for (const auto& m : raw_ut) {
    if (!usable(m)) continue;
    if (int cell = nearest_direction(directions, m - centre_ut); cell >= 0) hit[static_cast<std::size_t>(cell)] = true;
  }
  return static_cast<double>(std::count(hit.begin(), hit.end(), true)) / bins;
}

// --- OnlineMagCalibrator ------------------------------------------------------------------

OnlineMagCalibrator::OnlineMagCalibrator(const OnlineMagCalibrationSettings& settings) : settings_(settings) {
  if (settings.fit.direction_bins < kMinBins || settings.fit.direction_bins > kMaxBins) {
    throw std::invalid_argument("magnetometer calibration needs 6 to 1000 direction cells");
  }
  if (settings.refit_new_cells < 1 || settings.refit_interval_samples < 1) {
    throw std::invalid_argument("magnetometer refit settings must be at least 1");
  }
  cell_directions_ = fibonacci_directions(settings.fit.direction_bins);
  scratch_.reserve(cell_directions_.size());
  reset();
}

void OnlineMagCalibrator::reset() {
  cells_.assign(cell_directions_.size(), Cell{});
  centre_ut_.setZero();
  calibration_ = MagCalibration{};
  diagnostics_ = Diagnostics{};
  filled_at_last_fit_ = samples_at_last_fit_ = 0;
}

int OnlineMagCalibrator::cell_of(const Eigen::Vector3d& raw_ut) const {
  return nearest_direction(cell_directions_, raw_ut - centre_ut_);
}

bool OnlineMagCalibrator::update(const Eigen::Vector3d& raw_ut) {
  ++diagnostics_.samples;
  if (!usable(raw_ut)) {
    ++diagnostics_.rejected;
    return false;
  }
  const std::size_t accepted = diagnostics_.samples - diagnostics_.rejected;
  if (calibration_.model == MagModel::None) centre_ut_ += (raw_ut - centre_ut_) / static_cast<double>(accepted);
  if (const int index = cell_of(raw_ut); index >= 0) {
    Cell& cell = cells_[static_cast<std::size_t>(index)];
    if (cell.sequence == 0) ++diagnostics_.filled_cells;
    cell = Cell{raw_ut, accepted};
  }
  const bool more_cells = diagnostics_.filled_cells >= filled_at_last_fit_ + settings_.refit_new_cells;
  const bool interval = accepted >= samples_at_last_fit_ + settings_.refit_interval_samples;
  if (diagnostics_.filled_cells < settings_.fit.min_samples || !(more_cells || interval)) return false;
  return refit();
}

bool OnlineMagCalibrator::refit() {
  const std::size_t accepted = diagnostics_.samples - diagnostics_.rejected;
  scratch_.clear();
  for (const Cell& cell : cells_) {
    if (cell.sequence != 0) scratch_.push_back(cell.raw_ut);
  }
  ++diagnostics_.fits;
  filled_at_last_fit_ = diagnostics_.filled_cells;
  samples_at_last_fit_ = accepted;
  MagCalibration fit = fit_mag_calibration(scratch_, settings_.fit);
  // Never trade a full ellipsoid for a mere sphere: a sphere-only refit means the newest
  // cells are worse (a disturbance), not that the phone changed.
  if (fit.model == MagModel::None || fit.model < calibration_.model) return false;
  ++diagnostics_.accepted_fits;
  calibration_ = fit;
  centre_ut_ = fit.offset_ut;
  rebin();
  return true;
}

void OnlineMagCalibrator::rebin() {
  // The cells are directions about the centre, which just moved: re-file every kept reading,
  // the newest winning where two now share a cell.
  std::vector<Cell> old(cells_.size());
  old.swap(cells_);
  diagnostics_.filled_cells = 0;
  for (const Cell& cell : old) {
    if (cell.sequence == 0) continue;
    const int index = cell_of(cell.raw_ut);
    if (index < 0) continue;
    Cell& target = cells_[static_cast<std::size_t>(index)];
    if (target.sequence == 0) ++diagnostics_.filled_cells;
    if (cell.sequence > target.sequence) target = cell;
  }
  filled_at_last_fit_ = diagnostics_.filled_cells;
}

OnlineMagCalibrator::Diagnostics OnlineMagCalibrator::diagnostics() const { return diagnostics_; }

}  // namespace pdr

#include "core/mode_features.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <numbers>
#include <stdexcept>
#include <string>

namespace pdr {

namespace {

constexpr std::size_t kN = kModeWindowFrames;
static_assert((kN & (kN - 1)) == 0, "the FFT below is radix-2");

// Band edges of the spectrum features, Hz. Walking cadence is 1.5-2.5 Hz (steps), arm swing
// and pocket-leg swing run at half of it (strides), running at 2.5-3.5 Hz; above 4 Hz is
// impact and handling.
constexpr double kBandEdgesHz[] = {0.3, 1.5, 2.5, 4.0, 10.0};
constexpr std::size_t kBands = std::size(kBandEdgesHz) - 1;
constexpr double kDominantMinHz = 0.3;  // below: posture drift, not gait
constexpr double kDominantMaxHz = 10.0;
// Powers (variances, energies, band powers) span four decades between a phone lying still and
// one swung while running; their logarithm keeps both ends apart after standardisation.
constexpr double kPowerFloor = 1e-6;  // unit^2: below any real sensor's noise
double log_power(double p) { return std::log10(p + kPowerFloor); }

enum Channel { AccX, AccY, AccZ, AccNorm, GyroX, GyroY, GyroZ, GyroNorm, kChannels };
constexpr std::string_view kChannelNames[kChannels] = {"acc_x",  "acc_y",  "acc_z",  "acc_norm",
                                                       "gyro_x", "gyro_y", "gyro_z", "gyro_norm"};
constexpr Channel kSpectrumChannels[] = {AccX, AccY, AccZ, AccNorm, GyroX, GyroY, GyroZ};
constexpr std::size_t kSpectrumFeatures = 1 + kBands;
constexpr std::size_t kSpectra = std::size(kSpectrumChannels) + 1;  // + the gyro total
constexpr std::size_t kGravityFeatures = 3;
static_assert(kModeFeatureCount ==
              kChannels * 3 + kGravityFeatures + 1 + kSpectra * kSpectrumFeatures + kModeGeometryFeatureCount);
// Keeps the shares and the spread finite for a phone that does not move at all.
constexpr double kShareFloor = 1e-9;    // (unit)^2
constexpr double kMaxStrideRatio = 10;  // gyro peak at 10 Hz over |acc| peak at 1 Hz: noise

// Swing-radius fit (see swing_fit): the arc's radius is clamped to what a limb can carry a
// phone on; the ridge keeps it near 0 when the phone barely rotates (held, at the ear),
// where any radius explains the little rotational acceleration there is.
constexpr double kMaxSwingRadiusM = 2.0;
constexpr double kSwingRidge = 1.0;  // (rad/s^2)^2 per frame: |A p| of 1 m/s^2 per m of radius

bool is_gyro(Channel c) { return c >= GyroX; }

Eigen::Matrix3d cross_matrix(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

struct SwingFit {
  double radius_m = 0;
  double explained_share = 0;  // of the acceleration's variance about its mean, 0..1
};

// A phone carried rigidly by a limb turning about a pivot (shoulder, hip) at -p (device
// axes, metres) measures f(t) = R(t)^T u + dw/dt x p + w x (w x p) + (the pivot's own
// acceleration): u is gravity's reaction in the window's first device frame, R(t) the
// rotation since then integrated from the gyro. Both u and p enter linearly, so one least
// squares over the window gives them; |p| is the radius of the arc the phone moves on
// (most of an arm's length in a swinging hand, centimetres in a pocket, at the ear or in front)
// whatever the grip, and the share of the acceleration's variance the fit explains says how
// much of the motion is that of a limb rather than of the body's bounce.
SwingFit swing_fit(std::span<const ImuFrame> window) {
  const double dt = 1 / kModeSampleRateHz;
  Eigen::Matrix<double, 6, 6> normal = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> rhs = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // device at frame n -> first frame
  Eigen::Vector3d acc_mean = Eigen::Vector3d::Zero();
  for (const ImuFrame& f : window) acc_mean += f.acc / double(kN);
  double acc_var = 0, acc_sq = 0;
  for (std::size_t n = 0; n < kN; ++n) {
    const Eigen::Vector3d& w = window[n].gyro;
    const std::size_t before = n == 0 ? 0 : n - 1, after = std::min(n + 1, kN - 1);
    const Eigen::Vector3d dw = (window[after].gyro - window[before].gyro) / (dt * double(after - before));
    const Eigen::Matrix3d wx = cross_matrix(w);
    Eigen::Matrix<double, 3, 6> row;
    row << rotation.transpose(), cross_matrix(dw) + wx * wx;
    normal += row.transpose() * row;
    rhs += row.transpose() * window[n].acc;
    acc_var += (window[n].acc - acc_mean).squaredNorm();
    acc_sq += window[n].acc.squaredNorm();
    const double angle = w.norm() * dt;
    if (angle > 0) rotation = rotation * Eigen::AngleAxisd(angle, w / w.norm()).toRotationMatrix();
  }
  Eigen::Matrix<double, 6, 6> regularised = normal;
  regularised.bottomRightCorner<3, 3>() += Eigen::Matrix3d::Identity() * (kSwingRidge * double(kN));
  const Eigen::Matrix<double, 6, 1> x = regularised.partialPivLu().solve(rhs);
  // sum |f - A x|^2 from the normal equations, without keeping the rows.
  const double residual = std::max(0.0, acc_sq - 2 * x.dot(rhs) + x.dot(normal * x));
  SwingFit out;
  out.radius_m = std::min(x.tail<3>().norm(), kMaxSwingRadiusM);
  out.explained_share = std::clamp(1 - residual / (acc_var + kShareFloor), 0.0, 1.0);
  return out;
}
using PowerSpectrum = std::array<double, kModeWindowFrames / 2 + 1>;

struct FeatureTable {
  std::array<std::string, kModeFeatureCount> names;
  std::array<ModeFeatureInfo, kModeFeatureCount> info;
  FeatureTable() {
    std::size_t i = 0;
    for (int c = 0; c < kChannels; ++c) {
      for (const char* stat : {"_mean", "_log_var", "_log_energy"}) {
        names[i] = std::string(kChannelNames[c]) + stat;
        info[i] = {names[i], true, is_gyro(Channel(c))};
        ++i;
      }
    }
    // |mean_x| / |mean|: the phone at the left or the right ear is the same pose.
    for (const char* name : {"gravity_x_abs_cos", "gravity_y_cos", "gravity_z_cos"}) {
      names[i] = name;
      info[i] = {names[i], true, false};
      ++i;
    }
    names[i] = "gyro_total_log_var";
    info[i] = {names[i], true, true};
    ++i;
    auto spectrum = [&](std::string_view channel, bool needs_gyro) {
      names[i] = std::string(channel) + "_dominant_hz";
      info[i] = {names[i], false, needs_gyro};
      ++i;
      for (std::size_t b = 0; b < kBands; ++b) {
        char edges[64];
        std::snprintf(edges, sizeof edges, "_log_band_%g_%g", kBandEdgesHz[b], kBandEdgesHz[b + 1]);
        names[i] = std::string(channel) + edges;
        info[i] = {names[i], false, needs_gyro};
        ++i;
      }
    };
    for (Channel c : kSpectrumChannels) spectrum(kChannelNames[c], is_gyro(c));
    spectrum("gyro_total", true);
    // In the order compute_mode_features fills them; the gyro ones last.
    const ModeFeatureInfo geometry[] = {{"gravity_y_abs_cos", true, false},    {"gravity_z_abs_cos", true, false},
                                        {"gravity_log_spread", true, false},   {"acc_vertical_share", true, false},
                                        {"gyro_vertical_share", true, true},   {"gyro_x_share", true, true},
                                        {"gyro_y_share", true, true},          {"gyro_z_share", true, true},
                                        {"gyro_stride_ratio", false, true},    {"swing_radius_m", true, true},
                                        {"swing_explained_share", true, true}, {"gyro_tilt_log_power", true, true}};
    static_assert(std::size(geometry) == kModeGeometryFeatureCount);
    for (const ModeFeatureInfo& g : geometry) {
      names[i] = g.name;
      info[i] = {names[i], g.time_domain, g.needs_gyro};
      ++i;
    }
  }
};

const FeatureTable& feature_table() {
  static const FeatureTable table;
  return table;
}

using Spectrum = std::array<std::complex<double>, kN>;

// In-place iterative radix-2 FFT (decimation in time).
void fft(Spectrum& a) {
  for (std::size_t i = 1, j = 0; i < kN; ++i) {
    std::size_t bit = kN >> 1;
    for (; j & bit; bit >>= 1) j ^= bit;
    j ^= bit;
    if (i < j) std::swap(a[i], a[j]);
  }
  for (std::size_t len = 2; len <= kN; len <<= 1) {
    const double angle = -2 * std::numbers::pi / double(len);
    const std::complex<double> step(std::cos(angle), std::sin(angle));
    for (std::size_t i = 0; i < kN; i += len) {
      std::complex<double> w(1, 0);
      for (std::size_t k = 0; k < len / 2; ++k) {
        const auto u = a[i + k];
        const auto v = a[i + k + len / 2] * w;
        a[i + k] = u + v;
        a[i + k + len / 2] = u - v;
        w *= step;
      }
    }
  }
}

struct HannWindow {
  std::array<double, kN> w;
  double mean_square = 0;
  HannWindow() {
    for (std::size_t n = 0; n < kN; ++n) {
      w[n] = 0.5 * (1 - std::cos(2 * std::numbers::pi * double(n) / double(kN)));
      mean_square += w[n] * w[n] / double(kN);
    }
  }
};

// One-sided power spectrum of the window minus its mean, scaled so that the bins sum to the
// signal's mean square (Parseval, corrected for the Hann window's power loss).
PowerSpectrum power_spectrum(const std::array<double, kN>& x, double mean) {
  static const HannWindow hann;
  Spectrum s;
  for (std::size_t n = 0; n < kN; ++n) s[n] = (x[n] - mean) * hann.w[n];
  fft(s);
  PowerSpectrum power{};
  for (std::size_t k = 1; k <= kN / 2; ++k) {
    const double one_sided = (k == kN / 2) ? 1.0 : 2.0;
    power[k] = one_sided * std::norm(s[k]) / (double(kN) * double(kN) * hann.mean_square);
  }
  return power;
}

// Dominant frequency (Hz, parabolic interpolation between bins) and band powers.
void spectrum_features(const PowerSpectrum& power, double* out) {
  const double bin_hz = kModeSampleRateHz / double(kN);
  std::size_t peak = 0;
  for (std::size_t k = 1; k < kN / 2; ++k) {
    const double f = double(k) * bin_hz;
    if (f < kDominantMinHz || f > kDominantMaxHz) continue;
    if (peak == 0 || power[k] > power[peak]) peak = k;
  }
  double offset = 0;
  const double l = power[peak - 1], c = power[peak], r = power[peak + 1];
  if (const double denom = l - 2 * c + r; denom < 0) offset = std::clamp(0.5 * (l - r) / denom, -0.5, 0.5);
  out[0] = (double(peak) + offset) * bin_hz;
  for (std::size_t b = 0; b < kBands; ++b) {
    double sum = 0;
    for (std::size_t k = 1; k <= kN / 2; ++k) {
      const double f = double(k) * bin_hz;
      if (f >= kBandEdgesHz[b] && f < kBandEdgesHz[b + 1]) sum += power[k];
    }
    out[1 + b] = log_power(sum);
  }
}

}  // namespace

std::span<const ModeFeatureInfo, kModeFeatureCount> mode_feature_table() { return feature_table().info; }

std::optional<std::size_t> mode_feature_index(std::string_view name) {
  const auto& info = feature_table().info;
  for (std::size_t i = 0; i < info.size(); ++i) {
    if (info[i].name == name) return i;
  }
  return std::nullopt;
}

ModeFeatureVector compute_mode_features(std::span<const ImuFrame> window) {
  if (window.size() != kN) {
    throw std::invalid_argument("mode features need " + std::to_string(kN) + " frames, got " +
                                std::to_string(window.size()));
  }
  const bool has_gyro = std::all_of(window.begin(), window.end(), [](const ImuFrame& f) { return f.has_gyro; });
  std::array<std::array<double, kN>, kChannels> x{};
  for (std::size_t n = 0; n < kN; ++n) {
    const ImuFrame& f = window[n];
    for (int a = 0; a < 3; ++a) x[AccX + a][n] = f.acc[a];
    x[AccNorm][n] = f.acc.norm();
    if (has_gyro) {
      for (int a = 0; a < 3; ++a) x[GyroX + a][n] = f.gyro[a];
      x[GyroNorm][n] = f.gyro.norm();
    }
  }
  ModeFeatureVector out{};
  std::array<double, kChannels> means{}, variances{};
  std::size_t i = 0;
  for (int c = 0; c < kChannels; ++c) {
    double sum = 0, sum_sq = 0;
    for (double v : x[c]) {
      sum += v;
      sum_sq += v * v;
    }
    const double mean = sum / double(kN);
    double var = 0;  // two-pass: the energy-minus-mean-square shortcut cancels badly under gravity
    for (double v : x[c]) var += (v - mean) * (v - mean);
    means[c] = mean;
    variances[c] = var / double(kN);
    out[i++] = mean;
    out[i++] = log_power(variances[c]);
    out[i++] = log_power(sum_sq / double(kN));
  }
  if (!has_gyro) {  // documented as zero, not the log floor: the model knows not to use them
    for (std::size_t g = std::size_t(GyroX) * 3; g < std::size_t(kChannels) * 3; ++g) out[g] = 0;
  }
  const double gravity = std::sqrt(means[AccX] * means[AccX] + means[AccY] * means[AccY] + means[AccZ] * means[AccZ]);
  const double inverse_gravity = gravity > 0 ? 1 / gravity : 0;
  out[i++] = std::abs(means[AccX]) * inverse_gravity;
  out[i++] = means[AccY] * inverse_gravity;
  out[i++] = means[AccZ] * inverse_gravity;
  out[i++] = has_gyro ? log_power(variances[GyroX] + variances[GyroY] + variances[GyroZ]) : 0.0;
  PowerSpectrum gyro_total{};
  double acc_norm_dominant_hz = 0;
  for (Channel c : kSpectrumChannels) {
    if (is_gyro(c) && !has_gyro) {
      i += kSpectrumFeatures;  // stays zero: meaningless, and the model knows not to use it
      continue;
    }
    const PowerSpectrum power = power_spectrum(x[c], means[c]);
    if (is_gyro(c)) {
      for (std::size_t k = 0; k < power.size(); ++k) gyro_total[k] += power[k];
    }
    spectrum_features(power, &out[i]);
    if (c == AccNorm) acc_norm_dominant_hz = out[i];
    i += kSpectrumFeatures;
  }
  if (has_gyro) spectrum_features(gyro_total, &out[i]);
  const double gyro_total_dominant_hz = out[i];
  i += kSpectrumFeatures;

  // Pose geometry (see the header). g: unit vector of the mean acceleration, device axes.
  const Eigen::Vector3d g = Eigen::Vector3d(means[AccX], means[AccY], means[AccZ]) * inverse_gravity;
  out[i++] = std::abs(g.y());
  out[i++] = std::abs(g.z());
  Eigen::Vector3d unit_sum = Eigen::Vector3d::Zero();
  // The mean of acc.g is gravity itself (the mean is linear), so this is already two-pass.
  double vertical_var = 0, gyro_vertical_sq = 0, gyro_sq = 0;
  for (const ImuFrame& f : window) {
    const double norm = f.acc.norm();
    if (norm > 0) unit_sum += f.acc / norm;
    vertical_var += (f.acc.dot(g) - gravity) * (f.acc.dot(g) - gravity) / double(kN);
    gyro_vertical_sq += f.gyro.dot(g) * f.gyro.dot(g);
    gyro_sq += f.gyro.squaredNorm();
  }
  out[i++] = log_power(std::max(0.0, 1 - unit_sum.norm() / double(kN)));
  const double acc_var = variances[AccX] + variances[AccY] + variances[AccZ];
  out[i++] = std::min(1.0, vertical_var / (acc_var + kShareFloor));
  if (!has_gyro) return out;  // the gyro geometry stays zero, like the other gyro features
  out[i++] = gyro_vertical_sq / (gyro_sq + kShareFloor);
  const double gyro_var = variances[GyroX] + variances[GyroY] + variances[GyroZ];
  for (Channel c : {GyroX, GyroY, GyroZ}) out[i++] = variances[c] / (gyro_var + kShareFloor);
  out[i++] = std::clamp(gyro_total_dominant_hz / acc_norm_dominant_hz, 0.0, kMaxStrideRatio);
  const SwingFit swing = swing_fit(window);
  out[i++] = swing.radius_m;
  out[i++] = swing.explained_share;
  out[i++] = log_power(std::max(0.0, gyro_sq - gyro_vertical_sq) / double(kN));
  return out;
}

bool mode_features_finite(const ModeFeatureVector& features) {
  return std::all_of(features.begin(), features.end(), [](double v) { return std::isfinite(v); });
}

}  // namespace pdr

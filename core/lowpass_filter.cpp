#include "core/lowpass_filter.hpp"

#include <cmath>
#include <complex>
#include <numbers>
#include <stdexcept>

namespace pdr {

LowpassFilter::LowpassFilter(const LowpassSettings& settings) { set_settings(settings); }

void LowpassFilter::set_settings(const LowpassSettings& settings) {
  if (!std::isfinite(settings.sample_rate_hz) || !(settings.sample_rate_hz > 0) || !std::isfinite(settings.cutoff_hz) ||
      !(settings.cutoff_hz > 0)) {
    throw std::invalid_argument("low-pass rate and cutoff must be positive and finite");
  }
  if (!(settings.cutoff_hz < settings.sample_rate_hz / 2)) {
    throw std::invalid_argument("low-pass cutoff must lie below half the sample rate");
  }
  if (settings.order < 1 || settings.order > kMaxOrder) {
    throw std::invalid_argument("low-pass order must be 1 to 8");
  }
  settings_ = settings;

  // Pre-warped analogue cutoff, normalised: K = tan(pi fc / fs).
  const double k = std::tan(std::numbers::pi * settings.cutoff_hz / settings.sample_rate_hz);
  const int n = settings.order;
  section_count_ = 0;
  // Each conjugate pole pair of the Butterworth prototype: s^2 + s/Q + 1 with
  // Q = 1 / (2 sin((2i + 1) pi / (2n))).
  for (int i = 0; i < n / 2; ++i) {
    const double q = 1.0 / (2.0 * std::sin((2 * i + 1) * std::numbers::pi / (2.0 * n)));
    const double norm = 1.0 / (1.0 + k / q + k * k);
    Section& s = sections_[section_count_++];
    s.b0 = k * k * norm;
    s.b1 = 2 * s.b0;
    s.b2 = s.b0;
    s.a1 = 2 * (k * k - 1) * norm;
    s.a2 = (1 - k / q + k * k) * norm;
  }
  if (n % 2 == 1) {  // the real pole: s + 1
    Section& s = sections_[section_count_++];
    s.b0 = k / (k + 1);
    s.b1 = s.b0;
    s.b2 = 0;
    s.a1 = (k - 1) / (k + 1);
    s.a2 = 0;
  }
  reset();
}

void LowpassFilter::prime(const Eigen::Vector3d& value) {
  // Transposed direct form II at rest on x (each section has unit DC gain, so y = x):
  // s2 = (b2 - a2) x, s1 = (b1 - a1) x + s2.
  for (int i = 0; i < section_count_; ++i) {
    const Section& s = sections_[i];
    state_[i][1] = (s.b2 - s.a2) * value;
    state_[i][0] = (s.b1 - s.a1) * value + state_[i][1];
  }
  primed_ = true;
}

Eigen::Vector3d LowpassFilter::update(const Eigen::Vector3d& x) {
  if (!primed_) prime(x);
  Eigen::Vector3d y = x;
  for (int i = 0; i < section_count_; ++i) {
    const Section& s = sections_[i];
    const Eigen::Vector3d in = y;
    y = s.b0 * in + state_[i][0];
    state_[i][0] = s.b1 * in - s.a1 * y + state_[i][1];
    state_[i][1] = s.b2 * in - s.a2 * y;
  }
  return y;
}

double LowpassFilter::gain_at(double frequency_hz) const {
  const double w = 2 * std::numbers::pi * frequency_hz / settings_.sample_rate_hz;
  const std::complex<double> z1 = std::polar(1.0, -w);  // z^-1
  std::complex<double> h = 1;
  for (int i = 0; i < section_count_; ++i) {
    const Section& s = sections_[i];
    h *= (s.b0 + s.b1 * z1 + s.b2 * z1 * z1) / (1.0 + s.a1 * z1 + s.a2 * z1 * z1);
  }
  return std::abs(h);
}

double LowpassFilter::group_delay_s() const {
  // For a polynomial sum c_n z^-n the delay at DC is sum n c_n / sum c_n (samples); a
  // section's delay is its numerator's minus its denominator's.
  double samples = 0;
  for (int i = 0; i < section_count_; ++i) {
    const Section& s = sections_[i];
    samples += (s.b1 + 2 * s.b2) / (s.b0 + s.b1 + s.b2) - (s.a1 + 2 * s.a2) / (1 + s.a1 + s.a2);
  }
  return samples / settings_.sample_rate_hz;
}

}  // namespace pdr

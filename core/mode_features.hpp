#pragma once
// Features of one motion-mode window: 256 conditioned frames at 100 Hz (2.56 s).
// Time domain (mean, variance, energy of every accelerometer and gyroscope axis and of both
// magnitudes; the direction of gravity in device axes; the total gyro variance) and frequency
// domain (Hann-windowed FFT of the window: dominant frequency and band powers of every
// accelerometer axis, the acceleration magnitude, every gyro axis, and the sum of the three
// gyro axes' power spectra). The gravity direction, the magnitudes and the gyro totals do not
// depend on how the phone sits in the hand or pocket, which is what lets a pose learnt from
// one walker carry over to another.

#include <array>
#include <cstddef>
#include <optional>
#include <span>
#include <string_view>

#include "core/imu_frame.hpp"

namespace pdr {

inline constexpr std::size_t kModeWindowFrames = 256;  // frames per window (2.56 s at 100 Hz)
inline constexpr std::size_t kModeWindowHopFrames = 128;  // 50% overlap
inline constexpr double kModeSampleRateHz = 100;        // the conditioned grid

struct ModeFeatureInfo {
  std::string_view name;  // e.g. "acc_norm_log_var", "gyro_z_log_band_1.5_2.5"
  bool time_domain;       // false: from the spectrum
  bool needs_gyro;        // meaningless (zero) when the recording has no gyroscope
};

/// 8 channels x {mean, var, energy} + 3 gravity cosines + total gyro variance
/// + 8 spectra x {dominant frequency, 4 band powers}.
inline constexpr std::size_t kModeFeatureCount = 8 * 3 + 3 + 1 + 8 * 5;
using ModeFeatureVector = std::array<double, kModeFeatureCount>;

/// Name and kind of every feature, in the order of ModeFeatureVector.
std::span<const ModeFeatureInfo, kModeFeatureCount> mode_feature_table();

/// Index of a feature by name; nullopt for an unknown name.
std::optional<std::size_t> mode_feature_index(std::string_view name);

/// Features of `window` (exactly kModeWindowFrames frames, evenly spaced at 100 Hz).
/// Units: means m/s^2 or rad/s; variances, energies (= mean of squares) and band powers
/// (mean square in the band) as log10 of their squared units; gravity cosines 0..1 or -1..1;
/// dominant frequencies in Hz. Without gyroscope (any frame has_gyro false)
/// the gyro features are 0. Non-finite inputs give non-finite features: callers check
/// (see mode_features_finite). Throws std::invalid_argument on a wrong window length.
ModeFeatureVector compute_mode_features(std::span<const ImuFrame> window);

bool mode_features_finite(const ModeFeatureVector& features);

}  // namespace pdr

#pragma once
// Features of one motion-mode window: 256 conditioned frames at 100 Hz (2.56 s).
// Time domain (mean, variance, energy of every accelerometer and gyroscope axis and of both
// magnitudes; the direction of gravity in device axes; the total gyro variance) and frequency
// domain (Hann-windowed FFT of the window: dominant frequency and band powers of every
// accelerometer axis, the acceleration magnitude, every gyro axis, and the sum of the three
// gyro axes' power spectra). The gravity direction, the magnitudes and the gyro totals do not
// depend on how the phone sits in the hand or pocket, which is what lets a pose learnt from
// one walker carry over to another. Last come the pose geometry features: how the phone sits
// and moves relative to gravity, each sign-invariant or rotation-invariant so that a phone
// upside down in the pocket or at the other ear gives the same values (see
// compute_mode_features).

#include <array>
#include <cstddef>
#include <optional>
#include <span>
#include <string_view>

#include "core/imu_frame.hpp"

namespace pdr {

inline constexpr std::size_t kModeWindowFrames = 256;     // frames per window (2.56 s at 100 Hz)
inline constexpr std::size_t kModeWindowHopFrames = 128;  // 50% overlap
inline constexpr double kModeSampleRateHz = 100;          // the conditioned grid

struct ModeFeatureInfo {
  std::string_view name;  // e.g. "acc_norm_log_var", "gyro_z_log_band_1.5_2.5"
  bool time_domain;       // false: from the spectrum
  bool needs_gyro;        // meaningless (zero) when the recording has no gyroscope
};

/// Pose geometry: |gravity y|, |gravity z| cosines, gravity spread, vertical shares of the
/// dynamic acceleration and of the rotation, the three gyro axis shares, gyro/step frequency,
/// swing radius and the share of the acceleration it explains, and the tilt-rate power.
inline constexpr std::size_t kModeGeometryFeatureCount = 2 + 1 + 2 + 3 + 1 + 2 + 1;

/// 8 channels x {mean, var, energy} + 3 gravity cosines + total gyro variance
/// + 8 spectra x {dominant frequency, 4 band powers} + the pose geometry.
inline constexpr std::size_t kModeFeatureCount = 8 * 3 + 3 + 1 + 8 * 5 + kModeGeometryFeatureCount;
using ModeFeatureVector = std::array<double, kModeFeatureCount>;

/// Name and kind of every feature, in the order of ModeFeatureVector.
std::span<const ModeFeatureInfo, kModeFeatureCount> mode_feature_table();

/// Index of a feature by name; nullopt for an unknown name.
std::optional<std::size_t> mode_feature_index(std::string_view name);

/// Features of `window` (exactly kModeWindowFrames frames, evenly spaced at 100 Hz).
/// Units: means m/s^2 or rad/s; variances, energies (= mean of squares) and band powers
/// (mean square in the band) as log10 of their squared units; gravity cosines 0..1 or -1..1;
/// dominant frequencies in Hz. Pose geometry, with g the window's mean acceleration direction:
/// - gravity_y_abs_cos, gravity_z_abs_cos: |g_y|, |g_z| (0..1): screen up (Holding), phone
///   upright (Calling, Pocket), whichever way up;
/// - gravity_log_spread: log10(1 - |mean of the unit acceleration vectors|): 0-ish for a phone
///   whose tilt barely changes (Holding, Calling), large when it swings with the arm;
/// - acc_vertical_share: variance of acc along g over the summed axis variances (0..1):
///   the body's vertical bounce versus the sideways and pendulum accelerations of a limb;
/// - gyro_vertical_share: mean (w.g)^2 over mean |w|^2 (0..1): turning about the vertical
///   versus tilting (arm and thigh swing about the body's lateral, horizontal axis);
/// - gyro_x_share, gyro_y_share, gyro_z_share: each gyro axis's variance over their sum
///   (0..1): which device axis the limb swings about (x in a pocket, z in a swinging hand);
/// - gyro_stride_ratio: dominant frequency of the gyro total over that of |acc| (0..10):
///   about 1/2 when the phone swings once per stride and the body bounces once per step;
/// - swing_radius_m: radius of the arc the phone moves on (0..2 m), from a least-squares fit
///   of the acceleration to gravity turning with the gyro plus the tangential and centripetal
///   acceleration of a point at a fixed offset from the rotation's pivot. The fit's ridge
///   shrinks it below the arm's length; on tyrex most of an arm's length in a swinging hand,
///   a few centimetres in a pocket, at the ear or held in front, alike for both walkers;
/// - swing_explained_share: the share of the acceleration's variance that fit explains (0..1);
/// - gyro_tilt_log_power: log10 of the mean of |w - (w.g) g|^2, the rotation rate about the
///   horizontal axes: a thigh tilts a pocket phone at every stride, a head at the ear barely
///   tilts it, and turning about the vertical (a walk round a small room is full of turns) is
///   left out. On tyrex-attitude Walking one threshold learnt on either walker tells Calling
///   from Pocket for the other, mostly right.
/// Without gyroscope (any frame has_gyro false)
/// the gyro features are 0. Non-finite inputs give non-finite features: callers check
/// (see mode_features_finite). Throws std::invalid_argument on a wrong window length.
ModeFeatureVector compute_mode_features(std::span<const ImuFrame> window);

bool mode_features_finite(const ModeFeatureVector& features);

}  // namespace pdr

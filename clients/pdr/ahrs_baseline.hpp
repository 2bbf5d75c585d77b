#pragma once
// The textbook PDR a phone alone gives, as the baseline every track evaluation is shown against:
// steps from the peaks of |acc| (the project's step detector, a phone held in front), each
// step's length from Weinberg's rule L = K (max |acc| - min |acc|)^(1/4) over the step, and its
// heading from the phone's own fused orientation (Android's rotation vector, the IPIN logs'
// AHRS lines): the direction the top of the phone points, clockwise from north.

#include <vector>

#include "core/offline/track_alignment.hpp"
#include "core/recording.hpp"

namespace pdr::cli {

// Weinberg's constant for a walker's step, metres per (m/s^2)^(1/4) (Weinberg, "Using the
// ADXL202 in pedometer and personal navigation applications", Analog Devices AN-602, 2002).
inline constexpr double kWeinbergK = 0.48;

/// The baseline's track, east/north metres from the first step's start, on the sensor clock;
/// just the start where the recording has no orientation.
std::vector<TimedPoint> ahrs_baseline_track(const Recording& recording);

}  // namespace pdr::cli

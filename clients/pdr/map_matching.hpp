#pragma once
// A pipeline's positions placed where the walker is: moved to start on a fix, or run through the
// map matcher with the fixes as measurements, as `pdr run --fixes --map-match` and
// `pdr eval track` both use them.

#include <memory>
#include <span>
#include <vector>

#include "core/map_matcher.hpp"
#include "core/matched_walk.hpp"
#include "core/pipeline.hpp"

namespace pdr::cli {

/// Metres: the uncertainty given to a surveyed waypoint (an IPIN POSI line carries none).
inline constexpr double kSurveyedFixSigma_m = 1.0;

/// Where the walker was known to be at a time: a fix in the plan's frame.
struct Fix {
  double t_s = 0;  // sensor clock
  Eigen::Vector2d xy{0, 0};
  double sigma_m = kSurveyedFixSigma_m;
};

struct MatchedPoint {
  double t_s = 0;  // sensor clock
  MatchedPosition position;
};

struct MatchedTrack {
  std::vector<MatchedPoint> points;
  std::size_t inconsistent_fixes = 0;  // reported by MapMatcher::on_fix (taken or left)
};

/// With fixes (in time order), the matcher starts on the first at its time and takes the strides
/// after it, each later fix as a measurement before the first stride that follows it; without
/// any, it starts over the floor's corridors at the first stride. The first point is the start
/// fix where there is one; then one point per stride.
MatchedTrack map_match(const std::vector<PositionEvent>& track, std::shared_ptr<const FloorPlan> plan,
                       std::span<const Fix> fixes, const MapMatcherSettings& settings);

struct PlacedTrack {
  std::vector<PositionEvent> events;
  std::size_t inconsistent_fixes = 0;
};

/// The events after the first fix (all of them without one), in the fixes' frame: with a
/// `plan`, each event's east/north is the matched position and its position_sigma_m the
/// particles' spread; without one, the track is moved so that the last event at or before the
/// first fix is on it (later fixes need the plan's matcher and are not used). With neither, the
/// track as it is.
PlacedTrack placed_track(const std::vector<PositionEvent>& track, std::span<const Fix> fixes,
                         std::shared_ptr<const FloorPlan> plan, const MapMatcherSettings& settings);

}  // namespace pdr::cli

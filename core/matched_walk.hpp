#pragma once
// One walker's map matching as the pipeline's positions come: the map matcher (core/map_matcher)
// on the plan of the floor the walker is on, fed each stride and fix in turn, so the position
// reported is the one the walls allow. pdrd runs one per user in a site with plans, and
// `pdr run --map-match` runs the same on a recording.
//
// A walker who changes floors keeps their position: the matcher on the new floor's plan starts
// around the last matched one. One with no plan under them passes unmatched.

#include <memory>
#include <optional>

#include "core/map_matcher.hpp"
#include "core/pipeline.hpp"

namespace pdr {

class MatchedWalk {
 public:
  explicit MatchedWalk(const MapMatcherSettings& settings = kDefaultMapMatcherSettings) : settings_(settings) {}

  /// The plan of the floor the walker is on; null for a floor without one. Another plan than
  /// the current one starts a matcher on it around the last matched position, where there is one.
  void set_plan(std::shared_ptr<const FloorPlan> plan);
  const std::shared_ptr<const FloorPlan>& plan() const { return plan_; }

  /// A position fix, in the plan's frame: weighs the particles, or starts them around it.
  /// Without a plan it is only kept as where the walker is.
  FixVerdict on_fix(const Eigen::Vector2d& xy, double sigma_m);

  /// Matches one of the pipeline's positions in place. A stride (steps > 0) moves the particles,
  /// which start around the walk's position before it when the walk is `placed` (a fix or a
  /// known start), else over the floor's corridors; a fix (steps 0) is on_fix at its position.
  /// east_m, north_m become the matched position, position_sigma_m the particles' spread, and
  /// unmatched_en the pipeline's own. Without a plan the event is left as it is.
  void match(PositionEvent& e, bool placed);

  /// Where the walker was when the matching last stopped (a restart): the next stride starts
  /// the particles there.
  void resume_at(const Eigen::Vector2d& xy, double sigma_m);
  /// Frees the particles (an idle walker), keeping where they said the walker is: the next
  /// position starts them there.
  void park();
  /// Forgets the walk (a reset, another site): the next position starts afresh.
  void restart();

  /// The matcher's estimate; nullopt before it started.
  std::optional<MatchedPosition> estimate() const;
  /// Strides after which every particle had met a wall and they were spread again.
  std::size_t recoveries() const { return recoveries_ + (matcher_ ? matcher_->recoveries() : 0); }

 private:
  void start_matcher();

  MapMatcherSettings settings_;
  std::shared_ptr<const FloorPlan> plan_;
  std::optional<MapMatcher> matcher_;
  // Where to start the next matcher: the last matched position and its spread (or a fix).
  std::optional<Eigen::Vector2d> last_xy_;
  double last_sigma_m_ = 1;
  std::size_t recoveries_ = 0;  // of matchers left behind on other floors
};

}  // namespace pdr

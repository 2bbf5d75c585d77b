#include "clients/pdr/map_matching.hpp"

#include <algorithm>

namespace pdr::cli {

MatchedTrack map_match(const std::vector<PositionEvent>& track, std::shared_ptr<const FloorPlan> plan,
                       std::span<const Fix> fixes, const MapMatcherSettings& settings) {
  MatchedWalk walk(settings);  // what pdrd runs for a user in a site with plans
  walk.set_plan(std::move(plan));
  MatchedTrack matched;
  std::size_t next_fix = 0;
  if (!fixes.empty()) {
    walk.on_fix(fixes[0].xy, fixes[0].sigma_m);
    matched.points.push_back({fixes[0].t_s, *walk.estimate()});
    next_fix = 1;
  }
  for (const PositionEvent& p : track) {
    if (p.steps == 0 || (!fixes.empty() && p.t_s <= fixes[0].t_s)) continue;
    for (; next_fix < fixes.size() && fixes[next_fix].t_s < p.t_s; ++next_fix) {
      if (walk.on_fix(fixes[next_fix].xy, fixes[next_fix].sigma_m) != FixVerdict::taken) {
        ++matched.inconsistent_fixes;
      }
    }
    PositionEvent stride = p;
    walk.match(stride, false);
    const auto m = walk.estimate();
    if (!m) break;  // a plan with no corridor
    matched.points.push_back({p.t_s, *m});
  }
  return matched;
}

PlacedTrack placed_track(const std::vector<PositionEvent>& track, std::span<const Fix> fixes,
                         std::shared_ptr<const FloorPlan> plan, const MapMatcherSettings& settings) {
  PlacedTrack placed;
  for (const PositionEvent& p : track) {
    if (fixes.empty() || p.t_s > fixes[0].t_s) placed.events.push_back(p);
  }
  if (plan) {
    const MatchedTrack matched = map_match(track, std::move(plan), fixes, settings);
    placed.inconsistent_fixes = matched.inconsistent_fixes;
    // With a fix, points[0] is the start fix itself; the strides follow one for one.
    const std::size_t first = fixes.empty() ? 0 : 1;
    placed.events.resize(std::min(placed.events.size(), matched.points.size() - first));
    for (std::size_t i = 0; i < placed.events.size(); ++i) {
      const MatchedPosition& m = matched.points[i + first].position;
      placed.events[i].east_m = m.xy.x();
      placed.events[i].north_m = m.xy.y();
      placed.events[i].position_sigma_m = m.spread_m;
    }
  } else if (!fixes.empty()) {
    Eigen::Vector2d at_fix{0, 0};
    for (const PositionEvent& p : track) {
      if (p.t_s <= fixes[0].t_s) at_fix = {p.east_m, p.north_m};
    }
    for (PositionEvent& p : placed.events) {
      p.east_m += fixes[0].xy.x() - at_fix.x();
      p.north_m += fixes[0].xy.y() - at_fix.y();
    }
  }
  return placed;
}

}  // namespace pdr::cli

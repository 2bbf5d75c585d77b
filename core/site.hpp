#pragma once
// A site: a building placed on the globe, and its floors. Every walker in a site shares one
// frame, east/north metres (true north) around the site's origin, so positions, fixes, floor
// plans and the dashboard's drawing line up, and latitude/longitude follow from the origin.

#include <memory>
#include <string>
#include <vector>

#include "core/floor_plan.hpp"
#include "core/local_frame.hpp"

namespace pdr {

struct SiteFloor {
  int number = 0;                         // the floor's number as the building counts (0 ground, -1 below, ...)
  std::string name;                       // as signs say ("F2", "Ground"); may be empty
  std::shared_ptr<const FloorPlan> plan;  // in the site's frame; null where the floor has none
  std::size_t rooms = 0;                  // rooms (shops) of the plan
};

struct Site {
  std::string name;
  GeoPoint origin;                // where the site frame's 0, 0 is (WGS-84)
  double floor_height_m = 3.0;    // one storey, floor to floor: what the barometer's height counts
  int default_floor = 0;          // where a walker starts when nothing says otherwise
  std::vector<SiteFloor> floors;  // by number, each number once

  /// The floor numbered `number`; null where the site has none.
  const SiteFloor* floor(int number) const;
};

}  // namespace pdr

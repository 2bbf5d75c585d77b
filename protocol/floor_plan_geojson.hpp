#pragma once
// A floor plan from GeoJSON (RFC 7946: WGS-84 longitude, latitude), laid out as the
// Indoor Location Competition's maps are (ms-indoor-site1/<floor>/geojson_map.json): the first
// feature is the floor's outline, a Polygon or MultiPolygon; every later Polygon or
// MultiPolygon feature is a room (a shop), walkable inside and entered through its wall.
// Features of other geometry types (points of interest, lines) or of none are skipped and counted.

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

#include "core/floor_plan.hpp"
#include "core/local_frame.hpp"

namespace pdr::protocol {

struct FloorPlanFile {
  FloorPlan plan;
  GeoPoint origin;  // of the plan's east/north frame
  std::size_t rooms = 0;
  std::size_t skipped_features = 0;  // not polygons
};

/// Parses `text` into a plan in east/north metres around `origin`, or without one around the
/// south-west corner of the outline's bounding box (the competition's map frame). Throws
/// FormatError naming `file_name` for anything that is not such a plan: not JSON, not a
/// FeatureCollection, an outline that is not a polygon, a position that is not two or three
/// finite numbers within the WGS-84 ranges, a ring of fewer than three distinct positions.
FloorPlanFile parse_floor_plan_geojson(std::string_view text, const std::optional<GeoPoint>& origin,
                                       const std::string& file_name);

}  // namespace pdr::protocol

#pragma once
// A site (core/site.hpp) as JSON, as pdrd.conf's site files, PUT /v1/sites/{id} and
// `pdr run --site` take it:
//   {"name": "Mall",
//    "origin": {"lat_deg": 30.27, "lon_deg": 120.13},   (optional: else the south-west corner
//                                                         of the first floor plan's outline)
//    "floor_height_m": 5.0,                             (optional, 3)
//    "default_floor": 0,                                (optional, 0)
//    "floors": [{"number": 0, "name": "F1", "plan": {GeoJSON}},
//               {"number": 1, "plan_file": "F2/geojson_map.json"}, ...]}
// A floor's plan is GeoJSON laid out as protocol/floor_plan_geojson.hpp says, inline ("plan")
// or in a file beside the site file ("plan_file", where the caller can read files).

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "core/site.hpp"

namespace pdr::protocol {

/// The text of a plan_file, by the name the site gives; the caller resolves it (relative to the
/// site file) and throws what it cannot read.
using PlanFileReader = std::function<std::string(const std::string& name)>;

struct SiteDocument {
  Site site;
  nlohmann::json json;  // the site as parsed: plans inline, the origin filled in (what pdrd stores)
};

/// Throws FormatError naming `file_name` for anything that is not such a site: not a JSON
/// object, a member of the wrong type or range, a floor number twice, a plan that is not a floor
/// plan, a plan_file where `read_plan_file` is empty (over REST), no origin and no plan.
SiteDocument parse_site(std::string_view text, const std::string& file_name, const PlanFileReader& read_plan_file);

/// What the dashboard draws of a floor: {"number", "name", "outline": [rings], "rooms":
/// [[rings]]}, each ring [[east_m, north_m], ...] in the site frame, rounded to centimetres.
nlohmann::json floor_plan_json(const SiteFloor& floor);

}  // namespace pdr::protocol

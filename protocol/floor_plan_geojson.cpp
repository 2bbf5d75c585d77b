#include "protocol/floor_plan_geojson.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

#include "protocol/recording_formats.hpp"

namespace pdr::protocol {

namespace {

using json = nlohmann::json;

// WGS-84 positions as GeoJSON gives them, longitude first.
using GeoRing = std::vector<GeoPoint>;
using GeoPolygon = std::vector<GeoRing>;

// A member's text, or "" where it is missing or not a string.
std::string text_member(const json& object, const char* key) {
  const auto it = object.find(key);
  return it != object.end() && it->is_string() ? it->get<std::string>() : std::string();
}

struct Reader {
  const std::string& file;

  [[noreturn]] void fail(const std::string& message) const { throw FormatError(file, 0, message); }

  GeoPoint position(const json& j, const std::string& where) const {
    if (!j.is_array() || j.size() < 2 || j.size() > 3) fail(where + ": a position is not [longitude, latitude]");
    for (const auto& v : j) {
      if (!v.is_number() || !std::isfinite(v.get<double>())) fail(where + ": a coordinate is not a finite number");
    }
    const GeoPoint p{j[1].get<double>(), j[0].get<double>()};
    if (std::abs(p.lat_deg) > 90 || std::abs(p.lon_deg) > 180) fail(where + ": a position is outside WGS-84's range");
    return p;
  }

  GeoRing ring(const json& j, const std::string& where) const {
    if (!j.is_array()) fail(where + ": a ring is not an array of positions");
    GeoRing r;
    for (const auto& position_json : j) {
      const GeoPoint p = position(position_json, where);
      if (r.empty() || p.lat_deg != r.back().lat_deg || p.lon_deg != r.back().lon_deg) r.push_back(p);
    }
    // RFC 7946 closes a ring by repeating its first position; the plan closes rings itself.
    if (r.size() > 1 && r.front().lat_deg == r.back().lat_deg && r.front().lon_deg == r.back().lon_deg) r.pop_back();
    if (r.size() < 3) fail(where + ": a ring has fewer than three distinct positions");
    return r;
  }

  GeoPolygon polygon(const json& j, const std::string& where) const {
    if (!j.is_array() || j.empty()) fail(where + ": a polygon has no rings");
    GeoPolygon p;
    for (const auto& r : j) p.push_back(ring(r, where));
    return p;
  }

  // A Polygon or MultiPolygon feature as its polygons; nullopt for another geometry.
  std::optional<std::vector<GeoPolygon>> polygons(const json& feature, const std::string& where) const {
    if (!feature.is_object() || !feature.contains("geometry")) fail(where + ": not a feature");
    const json& geometry = feature["geometry"];
    if (geometry.is_null()) return std::nullopt;  // RFC 7946: a feature placed nowhere
    if (!geometry.is_object()) fail(where + ": the geometry is not an object");
    const std::string type = text_member(geometry, "type");
    if (!geometry.contains("coordinates")) fail(where + ": the geometry has no coordinates");
    const json& coordinates = geometry["coordinates"];
    if (type == "Polygon") return std::vector<GeoPolygon>{polygon(coordinates, where)};
    if (type != "MultiPolygon") return std::nullopt;
    if (!coordinates.is_array() || coordinates.empty()) fail(where + ": a multipolygon has no polygons");
    std::vector<GeoPolygon> all;
    for (const auto& p : coordinates) all.push_back(polygon(p, where));
    return all;
  }
};

std::vector<Ring> to_rings(const std::vector<GeoPolygon>& polygons, const GeoPoint& origin) {
  std::vector<Ring> rings;
  for (const auto& polygon : polygons) {
    for (const auto& geo_ring : polygon) {
      Ring& ring = rings.emplace_back();
      for (const auto& p : geo_ring) ring.push_back(to_local(origin, p));
    }
  }
  return rings;
}

}  // namespace

FloorPlanFile parse_floor_plan_geojson(std::string_view text, const std::optional<GeoPoint>& origin,
                                       const std::string& file_name) {
  const Reader reader{file_name};
  const json doc = json::parse(text, nullptr, false);
  if (doc.is_discarded()) reader.fail("not JSON");
  if (!doc.is_object() || text_member(doc, "type") != "FeatureCollection" || !doc.contains("features") ||
      !doc["features"].is_array() || doc["features"].empty()) {
    reader.fail("not a GeoJSON FeatureCollection with features");
  }
  const json& features = doc["features"];
  const auto outline = reader.polygons(features[0], "feature 1 (the outline)");
  if (!outline) reader.fail("feature 1 (the outline) is not a Polygon or MultiPolygon");

  GeoPoint frame_origin;
  if (origin) {
    frame_origin = *origin;
  } else {
    frame_origin = outline->front().front().front();
    for (const auto& polygon : *outline) {
      for (const auto& p : polygon.front()) {
        frame_origin.lat_deg = std::min(frame_origin.lat_deg, p.lat_deg);
        frame_origin.lon_deg = std::min(frame_origin.lon_deg, p.lon_deg);
      }
    }
  }

  std::vector<std::vector<Ring>> rooms;
  std::size_t skipped = 0;
  for (std::size_t i = 1; i < features.size(); ++i) {
    const auto room = reader.polygons(features[i], "feature " + std::to_string(i + 1));
    if (room) {
      rooms.push_back(to_rings(*room, frame_origin));
    } else {
      ++skipped;
    }
  }
  const std::size_t room_count = rooms.size();
  return {FloorPlan(to_rings(*outline, frame_origin), std::move(rooms)), frame_origin, room_count, skipped};
}

}  // namespace pdr::protocol

#include "protocol/track_formats.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "protocol/utc_time.hpp"
#include "protocol/xml_text.hpp"

namespace pdr::protocol {

std::optional<GeoPoint> placed(const PositionEvent& e, const std::optional<GeoPoint>& origin) {
  if (e.geo) return e.geo;
  if (origin) return to_geographic(*origin, {e.east_m, e.north_m});
  return std::nullopt;
}

std::string track_csv(const std::vector<PositionEvent>& track, double clock_offset_s,
                      const std::optional<GeoPoint>& origin) {
  const bool placed_columns =
      origin || std::any_of(track.begin(), track.end(), [](const PositionEvent& e) { return e.geo.has_value(); });
  std::string out =
      std::string(kTrackCsvHeader) + (placed_columns ? std::string(",") + kPlacedTrackCsvColumns : "") + "\n";
  char line[256];
  for (const PositionEvent& e : track) {
    std::snprintf(line, sizeof line, "%.3f,%.3f,%.3f,%.1f,%.3f,%d,%s,%s", e.t_s + clock_offset_s, e.east_m, e.north_m,
                  e.heading_deg, e.length_m, e.steps, std::string(to_string(e.mode.state)).c_str(),
                  std::string(to_string(e.mode.pose)).c_str());
    out += line;
    if (placed_columns) {
      // Nine decimals of a degree: a tenth of a millimetre, finer than any position here.
      if (const auto g = placed(e, origin)) {
        std::snprintf(line, sizeof line, ",%.9f,%.9f,%d,", g->lat_deg, g->lon_deg, e.floor);
      } else {
        std::snprintf(line, sizeof line, ",,,%d,", e.floor);
      }
      out += line;
      if (e.t_unix_s) {
        std::snprintf(line, sizeof line, "%.3f", *e.t_unix_s);
        out += line;
      }
    }
    out += "\n";
  }
  return out;
}

nlohmann::json track_geojson(const std::vector<PositionEvent>& track, const std::optional<GeoPoint>& origin,
                             double clock_offset_s) {
  nlohmann::json line = nlohmann::json::array();
  nlohmann::json features = nlohmann::json::array();
  for (const PositionEvent& e : track) {
    const auto g = placed(e, origin);
    if (!g) continue;
    const nlohmann::json coordinates = {g->lon_deg, g->lat_deg};
    line.push_back(coordinates);
    features.push_back({{"type", "Feature"},
                        {"geometry", {{"type", "Point"}, {"coordinates", coordinates}}},
                        {"properties",
                         {{"t_s", e.t_s + clock_offset_s},
                          {"x_m", e.east_m},
                          {"y_m", e.north_m},
                          {"heading_deg", e.heading_deg},
                          {"length_m", e.length_m},
                          {"steps", e.steps},
                          {"floor", e.floor},
                          {"state", to_string(e.mode.state)},
                          {"pose", to_string(e.mode.pose)}}}});
    if (e.t_unix_s) features.back()["properties"]["t_unix_s"] = *e.t_unix_s;
    if (!e.site.empty()) features.back()["properties"]["site"] = e.site;
  }
  nlohmann::json whole_track = {{"type", "Feature"},
                                {"geometry", {{"type", "LineString"}, {"coordinates", line}}},
                                {"properties", {{"name", "track"}}}};
  features.insert(features.begin(), std::move(whole_track));
  return {{"type", "FeatureCollection"}, {"features", features}};
}

std::string track_gpx(const std::vector<PositionEvent>& track, const std::optional<GeoPoint>& origin,
                      std::string_view name) {
  std::string out =
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<gpx version=\"1.1\" creator=\"pdrd\" xmlns=\"http://www.topografix.com/GPX/1/1\">\n"
      "<trk><name>" +
      xml_text(name) + "</name><trkseg>\n";
  char line[160];
  for (const PositionEvent& e : track) {
    const auto g = placed(e, origin);
    if (!g) continue;
    std::snprintf(line, sizeof line, "<trkpt lat=\"%.9f\" lon=\"%.9f\">", g->lat_deg, g->lon_deg);
    out += line;
    if (const auto time = e.t_unix_s ? iso_utc(*e.t_unix_s) : std::nullopt) out += "<time>" + *time + "</time>";
    out += "</trkpt>\n";
  }
  out += "</trkseg></trk>\n</gpx>\n";
  return out;
}

nlohmann::json owntracks_location(std::string_view user, const PositionEvent& position,
                                  const std::optional<GeoPoint>& origin, std::int64_t unix_s) {
  // tid: the two characters OwnTracks' maps print on the marker.
  nlohmann::json out = {{"_type", "location"},
                        {"tid", std::string(user.substr(0, 2))},
                        {"tst", unix_s},
                        {"user", user},
                        {"t_s", position.t_s},
                        {"east_m", position.east_m},
                        {"north_m", position.north_m},
                        {"heading_deg", position.heading_deg},
                        {"height_m", position.height_m},
                        {"floor", position.floor},
                        {"state", to_string(position.mode.state)},
                        {"pose", to_string(position.mode.pose)}};
  if (const auto g = placed(position, origin)) {
    out["lat"] = g->lat_deg;
    out["lon"] = g->lon_deg;
    // OwnTracks' acc and cog are integers; an accuracy under a metre still reads 1.
    out["acc"] = std::max<std::int64_t>(1, std::llround(position.position_sigma_m));
    out["cog"] = std::llround(std::fmod(position.heading_deg + 360.0, 360.0)) % 360;
  }
  return out;
}

}  // namespace pdr::protocol

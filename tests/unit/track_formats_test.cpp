#include "protocol/track_formats.hpp"

#include <gtest/gtest.h>

#include <cstdio>

using namespace pdr;

namespace {

std::vector<PositionEvent> two_strides() {
  PositionEvent a;
  a.t_s = 1.0;
  a.east_m = 0.5;
  a.north_m = 1.25;
  a.heading_deg = 21.8;
  a.length_m = 1.346;
  a.steps = 2;
  a.mode = {MovementState::Walking, Pose::Pocket};
  PositionEvent b = a;
  b.t_s = 2.1;
  b.east_m = 1.0;
  b.north_m = 2.5;
  b.floor = -1;
  b.t_unix_s = 1'766'620'800.25;  // 2025-12-25 00:00:00.25 UTC
  return {a, b};
}

}  // namespace

TEST(TrackFormatsTest, CsvHasHeaderAndOneRowPerEventOnTheCommonClock) {
  const std::string csv = protocol::track_csv(two_strides(), 10.0);
  EXPECT_EQ(csv,
            "t_s,x_m,y_m,heading_deg,length_m,steps,state,pose\n"
            "11.000,0.500,1.250,21.8,1.346,2,Walking,Pocket\n"
            "12.100,1.000,2.500,21.8,1.346,2,Walking,Pocket\n");
}

TEST(TrackFormatsTest, APlacedCsvAddsEachRowsLatitudeLongitudeAndFloor) {
  const GeoPoint origin{49.46, 11.11};
  const auto rows = protocol::track_csv(two_strides(), 0.0, origin);
  const auto second_line = rows.find('\n') + 1;
  EXPECT_EQ(rows.substr(0, second_line),
            "t_s,x_m,y_m,heading_deg,length_m,steps,state,pose,lat_deg,lon_deg,floor,t_unix_s\n");
  // The first position has no UTC: its field is empty.
  const auto first = rows.substr(second_line, rows.find('\n', second_line) - second_line);
  EXPECT_EQ(first.back(), ',') << first;
  const auto last = rows.substr(rows.rfind('\n', rows.size() - 2) + 1);
  EXPECT_EQ(last.rfind("2.100,1.000,2.500,21.8,1.346,2,Walking,Pocket,", 0), 0u) << last;
  const GeoPoint g = to_geographic(origin, {1.0, 2.5});
  char expected[64];
  std::snprintf(expected, sizeof expected, ",%.9f,%.9f,-1,1766620800.250\n", g.lat_deg, g.lon_deg);
  EXPECT_EQ(last.substr(last.size() - std::string(expected).size()), expected);
}

TEST(TrackFormatsTest, GeoJsonPlacesPointsAroundTheOrigin) {
  const GeoPoint origin{49.46, 11.11};
  const auto j = protocol::track_geojson(two_strides(), origin, 0.0);
  EXPECT_EQ(j["type"], "FeatureCollection");
  ASSERT_EQ(j["features"].size(), 3u);
  EXPECT_EQ(j["features"][0]["geometry"]["type"], "LineString");
  EXPECT_EQ(j["features"][0]["geometry"]["coordinates"].size(), 2u);
  const double lon = j["features"][2]["geometry"]["coordinates"][0];
  const double lat = j["features"][2]["geometry"]["coordinates"][1];
  const Eigen::Vector2d en = to_local(origin, {lat, lon});
  EXPECT_NEAR(en.x(), 1.0, 1e-6);
  EXPECT_NEAR(en.y(), 2.5, 1e-6);
  EXPECT_EQ(j["features"][1]["properties"]["pose"], "Pocket");
  EXPECT_EQ(j["features"][2]["properties"]["floor"], -1);
  EXPECT_EQ(j["features"][2]["properties"]["t_unix_s"], 1'766'620'800.25);
  EXPECT_FALSE(j["features"][1]["properties"].contains("t_unix_s"));
}

TEST(TrackFormatsTest, GpxHasAPointPerStepWithItsUtcTime) {
  const GeoPoint origin{49.46, 11.11};
  const std::string gpx = protocol::track_gpx(two_strides(), origin, "a<b");
  EXPECT_EQ(gpx.rfind("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<gpx version=\"1.1\"", 0), 0u) << gpx;
  EXPECT_NE(gpx.find("<name>a&lt;b</name>"), std::string::npos);
  const GeoPoint g = to_geographic(origin, {1.0, 2.5});
  char point[128];
  std::snprintf(point, sizeof point, "<trkpt lat=\"%.9f\" lon=\"%.9f\"><time>2025-12-25T00:00:00.250Z</time></trkpt>",
                g.lat_deg, g.lon_deg);
  EXPECT_NE(gpx.find(point), std::string::npos) << gpx;
  std::size_t points = 0;
  for (auto at = gpx.find("<trkpt"); at != std::string::npos; at = gpx.find("<trkpt", at + 1)) ++points;
  EXPECT_EQ(points, 2u);
  EXPECT_EQ(gpx.find("<time>"), gpx.rfind("<time>")) << "only the second position has a UTC time";
}

TEST(TrackFormatsTest, OwnTracksLocationHasLatLonOnlyWhereTheSiteIsPlaced) {
  PositionEvent p = two_strides()[1];
  p.position_sigma_m = 2.6;
  p.heading_deg = -90.4;  // the pipeline's range is (-180, 180]; OwnTracks' cog is 0-359
  const GeoPoint origin{49.46, 11.11};
  const auto placed = protocol::owntracks_location("alice", p, origin, 1766000000);
  EXPECT_EQ(placed["_type"], "location");
  EXPECT_EQ(placed["tid"], "al");
  EXPECT_EQ(placed["tst"], 1766000000);
  EXPECT_EQ(placed["acc"], 3);
  EXPECT_EQ(placed["cog"], 270);
  EXPECT_EQ(placed["user"], "alice");
  EXPECT_EQ(placed["east_m"], 1.0);
  EXPECT_EQ(placed["pose"], "Pocket");
  const Eigen::Vector2d en = to_local(origin, {placed["lat"].get<double>(), placed["lon"].get<double>()});
  EXPECT_NEAR(en.x(), 1.0, 1e-6);
  EXPECT_NEAR(en.y(), 2.5, 1e-6);

  const auto relative = protocol::owntracks_location("b", p, std::nullopt, 1766000000);
  EXPECT_EQ(relative["_type"], "location");
  EXPECT_EQ(relative["tid"], "b");
  for (const char* key : {"lat", "lon", "acc", "cog"}) EXPECT_FALSE(relative.contains(key)) << key;
  EXPECT_EQ(relative["north_m"], 2.5);
}

// A position its site placed keeps its own latitude/longitude in every format; one placed by
// nothing is left out of GeoJSON and GPX, and has empty degrees in CSV.
TEST(TrackFormatsTest, PositionsPlacedByTheirSiteKeepTheirOwnDegrees) {
  auto track = two_strides();
  track[1].geo = GeoPoint{30.5, 120.25};
  track[1].site = "mall";
  const auto rows = protocol::track_csv(track, 0.0);
  EXPECT_NE(rows.find("Walking,Pocket,,,0,\n"), std::string::npos) << rows;
  EXPECT_NE(rows.find(",30.500000000,120.250000000,-1,1766620800.250\n"), std::string::npos) << rows;
  const auto j = protocol::track_geojson(track, std::nullopt, 0.0);
  ASSERT_EQ(j["features"].size(), 2u);
  EXPECT_EQ(j["features"][1]["geometry"]["coordinates"], (nlohmann::json{120.25, 30.5}));
  EXPECT_EQ(j["features"][1]["properties"]["site"], "mall");
  // With an origin too, the site's degrees win for the position it placed.
  const auto both = protocol::track_geojson(track, GeoPoint{49.46, 11.11}, 0.0);
  ASSERT_EQ(both["features"].size(), 3u);
  EXPECT_EQ(both["features"][2]["geometry"]["coordinates"], (nlohmann::json{120.25, 30.5}));
  const std::string gpx = protocol::track_gpx(track, std::nullopt, "a");
  EXPECT_NE(gpx.find("<trkpt lat=\"30.500000000\" lon=\"120.250000000\">"), std::string::npos) << gpx;
  EXPECT_EQ(gpx.find("<trkpt"), gpx.rfind("<trkpt"));
  const auto location = protocol::owntracks_location("alice", track[1], std::nullopt, 1766000000);
  EXPECT_EQ(location["lat"], 30.5);
}

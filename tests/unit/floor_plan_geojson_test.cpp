#include "protocol/floor_plan_geojson.hpp"

#include <gtest/gtest.h>

#include "protocol/recording_formats.hpp"

using namespace pdr;

namespace {

// A floor 0.001 degrees square (about 96 m east by 111 m north at latitude 30) with a hole, a
// shop, a point of interest and a feature with no geometry; as ms-indoor-site1's maps lay it out.
const char* kPlan = R"({"type": "FeatureCollection", "features": [
 {"type": "Feature", "properties": {"name": "F1"}, "geometry": {"type": "MultiPolygon", "coordinates": [[
   [[120.0, 30.0], [120.001, 30.0], [120.001, 30.001], [120.0, 30.001], [120.0, 30.0]],
   [[120.0004, 30.0004], [120.0006, 30.0004], [120.0006, 30.0006], [120.0004, 30.0006], [120.0004, 30.0004]]]]}},
 {"type": "Feature", "properties": {"name": "shop"}, "geometry": {"type": "Polygon", "coordinates": [
   [[120.0001, 30.0001, 12.5], [120.0003, 30.0001, 12.5], [120.0003, 30.0003, 12.5], [120.0001, 30.0001, 12.5]]]}},
 {"type": "Feature", "properties": {"name": "poi"}, "geometry": {"type": "Point", "coordinates": [120.0002, 30.0008]}},
 {"type": "Feature", "properties": {"name": "placed nowhere"}, "geometry": null}
]})";

std::string plan_with_outline(const std::string& geometry) {
  return R"({"type": "FeatureCollection", "features": [{"type": "Feature", "geometry": )" + geometry + "}]}";
}

}  // namespace

TEST(FloorPlanGeojsonTest, ReadsTheOutlineItsHolesTheRoomsAndSkipsTheRest) {
  const auto file = protocol::parse_floor_plan_geojson(kPlan, std::nullopt, "plan.geojson");
  EXPECT_EQ(file.rooms, 1u);
  EXPECT_EQ(file.skipped_features, 2u);
  // Without an origin: the outline's south-west corner.
  EXPECT_DOUBLE_EQ(file.origin.lat_deg, 30.0);
  EXPECT_DOUBLE_EQ(file.origin.lon_deg, 120.0);
  ASSERT_EQ(file.plan.outline().size(), 2u);
  ASSERT_EQ(file.plan.outline()[0].size(), 4u);  // the closing repeat dropped
  EXPECT_NEAR(file.plan.outline()[0][2].x(), 96.5, 0.5);
  EXPECT_NEAR(file.plan.outline()[0][2].y(), 110.9, 0.5);
  EXPECT_TRUE(file.plan.in_corridor({80, 80}));
  EXPECT_FALSE(file.plan.in_corridor({48, 55}));  // the hole
  EXPECT_FALSE(file.plan.in_corridor({18, 14}));  // in the shop
}

TEST(FloorPlanGeojsonTest, PlacesThePlanAroundAGivenOrigin) {
  const auto file = protocol::parse_floor_plan_geojson(kPlan, GeoPoint{30.0005, 120.0005}, "plan.geojson");
  EXPECT_DOUBLE_EQ(file.origin.lat_deg, 30.0005);
  EXPECT_NEAR(file.plan.outline()[0][0].x(), -48.2, 0.5);
  EXPECT_NEAR(file.plan.outline()[0][0].y(), -55.4, 0.5);
}

TEST(FloorPlanGeojsonTest, RefusesWhatIsNotAFloorPlanNamingTheFile) {
  const std::string square = "[[[0, 0], [1, 0], [1, 1], [0, 0]]]";
  for (const std::string& bad : {
           std::string("not json"),
           std::string(R"({"type": "Feature"})"),
           std::string(R"({"type": 7, "features": [1]})"),
           plan_with_outline(R"({"type": 7, "coordinates": [[[0, 0], [1, 0], [1, 1]]]})"),
           std::string(R"({"type": "FeatureCollection", "features": [7]})"),
           std::string(R"({"type": "FeatureCollection", "features": []})"),
           plan_with_outline(R"({"type": "Point", "coordinates": [0, 0]})"),
           plan_with_outline("null"),
           plan_with_outline(R"({"type": "Polygon"})"),
           plan_with_outline(R"({"type": "Polygon", "coordinates": [[[0, 0], [1, 0], [0, 0]]]})"),
           plan_with_outline(R"({"type": "Polygon", "coordinates": [[[0, 91], [1, 0], [1, 1]]]})"),
           plan_with_outline(R"({"type": "Polygon", "coordinates": [[[0, "x"], [1, 0], [1, 1]]]})"),
           plan_with_outline(R"({"type": "Polygon", "coordinates": [[[0], [1, 0], [1, 1]]]})"),
           plan_with_outline(R"({"type": "MultiPolygon", "coordinates": []})"),
           plan_with_outline(R"({"type": "Polygon", "coordinates": )" + square + "}") + "x",
       }) {
    EXPECT_THROW(
        {
          try {
            protocol::parse_floor_plan_geojson(bad, std::nullopt, "plan.geojson");
          } catch (const protocol::FormatError& e) {
            EXPECT_NE(std::string(e.what()).find("plan.geojson"), std::string::npos) << e.what();
            throw;
          }
        },
        protocol::FormatError)
        << bad;
  }
  EXPECT_NO_THROW(protocol::parse_floor_plan_geojson(
      plan_with_outline(R"({"type": "Polygon", "coordinates": )" + square + "}"), std::nullopt, "plan.geojson"));
}

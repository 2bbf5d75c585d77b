#include "protocol/site_json.hpp"

#include <gtest/gtest.h>

#include "protocol/recording_formats.hpp"

using namespace pdr;
using nlohmann::json;

namespace {

// A floor 0.001 degrees square (about 96 m by 111 m at latitude 30) with one shop.
const char* kPlan = R"({"type": "FeatureCollection", "features": [
 {"type": "Feature", "geometry": {"type": "Polygon", "coordinates": [
   [[120.0, 30.0], [120.001, 30.0], [120.001, 30.001], [120.0, 30.001], [120.0, 30.0]]]}},
 {"type": "Feature", "geometry": {"type": "Polygon", "coordinates": [
   [[120.0001, 30.0001], [120.0003, 30.0001], [120.0003, 30.0003], [120.0001, 30.0003]]]}}]})";

protocol::SiteDocument parse(const std::string& text, const protocol::PlanFileReader& reader = {}) {
  return protocol::parse_site(text, "site.json", reader);
}

}  // namespace

TEST(SiteJsonTest, AnOriginAndFloorsWithoutPlans) {
  const auto doc = parse(R"({"name":"Museum","origin":{"lat_deg":48.1,"lon_deg":11.5},"floor_height_m":4,
                             "default_floor":-1,"floors":[{"number":-1,"name":"Basement"},{"number":0}]})");
  EXPECT_EQ(doc.site.name, "Museum");
  EXPECT_DOUBLE_EQ(doc.site.origin.lat_deg, 48.1);
  EXPECT_DOUBLE_EQ(doc.site.floor_height_m, 4.0);
  EXPECT_EQ(doc.site.default_floor, -1);
  ASSERT_EQ(doc.site.floors.size(), 2u);
  ASSERT_NE(doc.site.floor(-1), nullptr);
  EXPECT_EQ(doc.site.floor(-1)->name, "Basement");
  EXPECT_EQ(doc.site.floor(-1)->plan, nullptr);
  EXPECT_EQ(doc.site.floor(3), nullptr);
  // Defaults where the document is silent.
  const auto bare = parse(R"({"origin":{"lat_deg":1,"lon_deg":2}})");
  EXPECT_DOUBLE_EQ(bare.site.floor_height_m, 3.0);
  EXPECT_EQ(bare.site.default_floor, 0);
  EXPECT_EQ(bare.json.at("floors"), json::array());
}

// Without an origin the first plan's south-west corner places the site; a plan file is read
// through the caller, and the stored document has it inline.
TEST(SiteJsonTest, PlansInlineOrFromFilesPlaceTheSite) {
  std::vector<std::string> asked;
  const auto doc =
      parse(R"({"floors":[{"number":1,"plan_file":"F2/map.json"},{"number":0,"plan":)" + std::string(kPlan) + "}]}",
            [&](const std::string& name) {
              asked.push_back(name);
              return std::string(kPlan);
            });
  EXPECT_EQ(asked, std::vector<std::string>{"F2/map.json"});
  EXPECT_DOUBLE_EQ(doc.site.origin.lat_deg, 30.0);
  EXPECT_DOUBLE_EQ(doc.site.origin.lon_deg, 120.0);
  ASSERT_NE(doc.site.floor(1), nullptr);
  ASSERT_NE(doc.site.floor(1)->plan, nullptr);
  EXPECT_EQ(doc.site.floor(1)->rooms, 1u);
  EXPECT_TRUE(doc.site.floor(0)->plan->in_corridor({80, 80}));
  EXPECT_FALSE(doc.site.floor(0)->plan->in_corridor({19, 22}));  // in the shop
  EXPECT_EQ(doc.json.at("floors")[0].at("plan"), json::parse(kPlan));
  EXPECT_FALSE(doc.json.at("floors")[0].contains("plan_file"));
  EXPECT_EQ(doc.json.at("origin"), (json{{"lat_deg", 30.0}, {"lon_deg", 120.0}}));
  // What is stored parses again to the same site.
  const auto again = parse(doc.json.dump());
  EXPECT_EQ(again.json, doc.json);
  // The dashboard's drawing: metres in the site frame.
  const json drawn = protocol::floor_plan_json(*doc.site.floor(0));
  ASSERT_EQ(drawn.at("outline").size(), 1u);
  EXPECT_EQ(drawn.at("outline")[0][0], (json{0.0, 0.0}));
  EXPECT_NEAR(drawn.at("outline")[0][2][1].get<double>(), 110.9, 0.5);
  EXPECT_EQ(drawn.at("rooms").size(), 1u);
}

TEST(SiteJsonTest, RefusesWhatIsNotASiteNamingTheMember) {
  const std::string plan = kPlan;
  for (const auto& [text, says] : std::vector<std::pair<std::string, std::string>>{
           {"[]", "not a JSON object"},
           {"{", "not a JSON object"},
           {"{}", "origin: needed"},
           {R"({"origin":{"lat_deg":91,"lon_deg":0}})", "lat_deg"},
           {R"({"origin":{"lat_deg":1}})", "origin:"},
           {R"({"origin":{"lat_deg":1,"lon_deg":2},"floor_height_m":0})", "floor_height_m"},
           {R"({"origin":{"lat_deg":1,"lon_deg":2},"default_floor":0.5})", "default_floor"},
           {R"({"origin":{"lat_deg":1,"lon_deg":2},"floors":[{"number":1},{"number":1}]})", "floor 1 twice"},
           {R"({"origin":{"lat_deg":1,"lon_deg":2},"floors":[{"name":"x"}]})", "floors[0]"},
           {R"({"origin":{"lat_deg":1,"lon_deg":2},"floors":[{"number":999}]})", "number"},
           {R"({"origin":{"lat_deg":1,"lon_deg":2},"floors":[{"number":0,"plan":{"type":"Point"}}]})", "GeoJSON"},
           {R"({"origin":{"lat_deg":1,"lon_deg":2},"floors":[{"number":0,"plan_file":"x.json"}]})", "inline"},
           {R"({"origin":{"lat_deg":1,"lon_deg":2},"orign":3})", "unknown member 'orign'"},
       }) {
    try {
      parse(text);
      ADD_FAILURE() << "taken: " << text;
    } catch (const protocol::FormatError& e) {
      EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what() << " for " << text;
      EXPECT_NE(std::string(e.what()).find("json"), std::string::npos) << e.what();
    }
  }
}

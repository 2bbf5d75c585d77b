// `pdr run --fixes first --floor-plan --map-match` on a mall walk of ms-indoor-site1, exactly as
// the issue gives the command: the track starts on the first waypoint, its rows carry WGS-84
// positions, and every position is inside the floor's outline; with `--fixes every` each later
// waypoint pulls the walk back.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <sstream>

#include "clients/io/datasets.hpp"
#include "clients/io/files.hpp"
#include "clients/io/load_recording.hpp"
#include "clients/pdr/commands.hpp"
#include "protocol/floor_plan_geojson.hpp"
#include "tests/support/capture_stdout.hpp"

namespace fs = std::filesystem;

namespace {

std::vector<std::vector<std::string>> csv_rows(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    auto& row = rows.emplace_back();
    std::istringstream fields(line);
    for (std::string field; std::getline(fields, field, ',');) row.push_back(field);
  }
  return rows;
}

// The first walk of F2 by name, and its floor's folder; empty without the datasets.
std::pair<fs::path, fs::path> mall_walk() {
  const auto datasets = pdr::io::datasets_dir();
  if (!datasets) return {};
  const fs::path floor = *datasets / "ms-indoor-site1" / "F2";
  fs::path walk;
  for (const auto& entry : fs::directory_iterator(floor)) {
    if (entry.path().extension() == ".txt" && (walk.empty() || entry.path() < walk)) walk = entry.path();
  }
  return {walk, floor};
}

// `pdr run WALK --fixes FIXES --floor-plan PLAN --map-match`: TRACK.csv's rows, header first.
// With `plan_option` "--site", `floor` is a site file instead of a floor's folder.
std::vector<std::vector<std::string>> matched_rows(const fs::path& walk, const fs::path& floor,
                                                   const std::string& fixes,
                                                   const std::string& plan_option = "--floor-plan") {
  const fs::path out = fs::temp_directory_path() / "pdr_map_match_test.csv";
  {
    pdr::test::CaptureStdout quiet;
    const fs::path plan = plan_option == "--site" ? floor : floor / "geojson_map.json";
    EXPECT_EQ(pdr::cli::cmd_run(
                  {walk.string(), "--fixes", fixes, plan_option, plan.string(), "--map-match", "--out", out.string()}),
              0);
  }
  auto rows = csv_rows(pdr::io::read_file(out));
  fs::remove(out);
  fs::remove(fs::path(out).replace_extension(".geojson"));
  return rows;
}

}  // namespace

TEST(CmdRunMapMatchDatasetTest, APlacedMatchedTrackStartsOnTheFixAndStaysInTheBuilding) {
  const auto [walk, floor] = mall_walk();
  if (walk.empty()) GTEST_SKIP() << "no ../shared/datasets (set PDR_DATASETS): map matching not checked";
  const auto rows = matched_rows(walk, floor, "first");
  ASSERT_GT(rows.size(), 20u);
  EXPECT_EQ(rows[0], (std::vector<std::string>{"t_s", "x_m", "y_m", "heading_deg", "length_m", "steps", "state", "pose",
                                               "lat_deg", "lon_deg", "floor", "t_unix_s"}));
  const pdr::Recording recording = pdr::io::load_recording(walk);
  const pdr::GeoPoint fix{recording.landmark_origin_lat_deg, recording.landmark_origin_lon_deg};
  const auto plan =
      pdr::protocol::parse_floor_plan_geojson(pdr::io::read_file(floor / "geojson_map.json"), fix, "geojson_map.json");
  // The first stride starts on the fix; lat/lon are x/y placed around it.
  const Eigen::Vector2d first(std::stod(rows[1][1]), std::stod(rows[1][2]));
  EXPECT_LT(first.norm(), 3.0);
  const Eigen::Vector2d first_geo = pdr::to_local(fix, {std::stod(rows[1][8]), std::stod(rows[1][9])});
  EXPECT_NEAR((first_geo - first).norm(), 0.0, 0.01);
  for (std::size_t i = 1; i < rows.size(); ++i) {
    EXPECT_TRUE(plan.plan.inside_outline({std::stod(rows[i][1]), std::stod(rows[i][2])})) << "row " << i;
    // The mall's phone has no barometer: every row is on the first fix's floor.
    EXPECT_EQ(rows[i][10], std::to_string(recording.landmarks.front().floor)) << "row " << i;
  }
}

// With every waypoint a fix of 1 m, the stride after each one is near it: nearer than when only
// the first places the walk.
TEST(CmdRunMapMatchDatasetTest, EveryFixPullsTheWalkBackOntoIt) {
  const auto [walk, floor] = mall_walk();
  if (walk.empty()) GTEST_SKIP() << "no ../shared/datasets (set PDR_DATASETS): map matching not checked";
  const pdr::Recording recording = pdr::io::load_recording(walk);
  auto after_each_fix_m = [&](const std::string& fixes) {
    const auto rows = matched_rows(walk, floor, fixes);
    std::vector<double> distances;
    for (std::size_t k = 1; k < recording.landmarks.size(); ++k) {
      const auto& mark = recording.landmarks[k];
      for (std::size_t i = 1; i < rows.size(); ++i) {
        if (std::stod(rows[i][0]) <= mark.t_s) continue;  // TRACK.csv's t_s is on the common clock
        distances.push_back(
            (Eigen::Vector2d(std::stod(rows[i][1]), std::stod(rows[i][2])) - Eigen::Vector2d(mark.east_m, mark.north_m))
                .norm());
        break;
      }
    }
    std::sort(distances.begin(), distances.end());
    return distances.empty() ? 1e9 : distances[distances.size() / 2];
  };
  const double every = after_each_fix_m("every");
  EXPECT_LT(every, 2.0);
  EXPECT_LT(every, after_each_fix_m("first"));
}

// The mall as one site, its five floors' plans beside it (B1 is -1, F1 0, ...): the walk is
// matched on its first waypoint's floor and placed on the globe as with that floor's plan alone,
// only in the site's frame.
TEST(CmdRunMapMatchDatasetTest, TheMallAsASiteGivesTheSameTrackOnTheGlobe) {
  const auto [walk, floor] = mall_walk();
  if (walk.empty()) GTEST_SKIP() << "no ../shared/datasets (set PDR_DATASETS): map matching not checked";
  const fs::path site = fs::temp_directory_path() / "pdr_mall_site.json";
  std::string floors;
  int number = -1;
  for (const char* name : {"B1", "F1", "F2", "F3", "F4"}) {
    if (!floors.empty()) floors += ",";
    floors += "{\"number\":" + std::to_string(number++) + ",\"name\":\"" + name + "\",\"plan_file\":\"" +
              (floor.parent_path() / name / "geojson_map.json").string() + "\"}";
  }
  pdr::io::write_file(site, R"({"floor_height_m":5,"floors":[)" + floors + "]}");
  const auto alone = matched_rows(walk, floor, "first");
  const auto in_site = matched_rows(walk, site, "first", "--site");
  fs::remove(site);
  ASSERT_EQ(in_site.size(), alone.size());
  EXPECT_EQ(in_site[0], alone[0]);
  std::vector<double> apart_m;
  for (std::size_t i = 1; i < alone.size(); ++i) {
    const pdr::GeoPoint a{std::stod(alone[i][8]), std::stod(alone[i][9])};
    const pdr::GeoPoint b{std::stod(in_site[i][8]), std::stod(in_site[i][9])};
    apart_m.push_back(pdr::to_local(a, b).norm());
    EXPECT_EQ(in_site[i][10], alone[i][10]) << "row " << i;
  }
  std::sort(apart_m.begin(), apart_m.end());
  // The particles' random draws meet other rounding in another frame: the same track, to centimetres
  // mostly, never to more than a couple of metres.
  EXPECT_LT(apart_m[apart_m.size() / 2], 0.2);
  EXPECT_LT(apart_m.back(), 3.0);
  // The site's frame is not the floor's: x/y differ where lat/lon agree.
  EXPECT_NE(in_site[1][1], alone[1][1]);
}

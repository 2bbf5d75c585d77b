#include "protocol/pipeline_snapshot_json.hpp"

#include <gtest/gtest.h>

#include <string>

#include "tests/support/refusal.hpp"

using namespace pdr;

namespace {

PipelineSnapshot a_walk() {
  PipelineSnapshot s;
  s.start = {1.5, -2.0, 90.0, true};
  s.east_m = 12.25;
  s.north_m = -3.5;
  s.position_variance_m2 = 0.75;
  s.heading_offset_rad = 0.125;
  s.heading_offset_pending = false;
  s.last_heading_deg = 271.5;
  s.mode = {MovementState::Upstairs, Pose::Pocket};
  s.positions = 41;
  s.steps = 80;
  s.distance_m = 30.5;
  s.calibration.declination_deg = 2.5;
  s.calibration.fitted_from_json = R"({"name":"turn"})";
  s.learnt_hard_iron_ut = Eigen::Vector3d(60, -55, 410);
  return s;
}

std::string error_of(const nlohmann::json& j) {
  return test::refusal_of([&] { protocol::parse_pipeline_snapshot(j); });
}

}  // namespace

TEST(PipelineSnapshotJsonTest, EveryFieldComesBackAsItWasWritten) {
  const PipelineSnapshot want = a_walk();
  const PipelineSnapshot got = protocol::parse_pipeline_snapshot(nlohmann::json::parse(protocol::to_json(want).dump()));
  EXPECT_EQ(got.start.east_m, 1.5);
  EXPECT_EQ(got.start.north_m, -2.0);
  EXPECT_EQ(got.start.heading_deg, 90.0);
  EXPECT_TRUE(got.start.heading_known);
  EXPECT_EQ(got.east_m, 12.25);
  EXPECT_EQ(got.north_m, -3.5);
  EXPECT_EQ(got.position_variance_m2, 0.75);
  EXPECT_EQ(got.heading_offset_rad, 0.125);
  EXPECT_FALSE(got.heading_offset_pending);
  EXPECT_EQ(got.last_heading_deg, 271.5);
  EXPECT_EQ(got.mode, want.mode);
  EXPECT_EQ(got.positions, 41u);
  EXPECT_EQ(got.steps, 80u);
  EXPECT_EQ(got.distance_m, 30.5);
  EXPECT_EQ(got.calibration.declination_deg, 2.5);
  EXPECT_EQ(nlohmann::json::parse(got.calibration.fitted_from_json), nlohmann::json({{"name", "turn"}}));
  ASSERT_TRUE(got.learnt_hard_iron_ut);
  EXPECT_EQ(*got.learnt_hard_iron_ut, Eigen::Vector3d(60, -55, 410));
}

TEST(PipelineSnapshotJsonTest, ASnapshotFromBeforeTheLearntHardIronReadsWithout) {
  nlohmann::json j = protocol::to_json(a_walk());
  j.erase("learnt_hard_iron_ut");
  EXPECT_FALSE(protocol::parse_pipeline_snapshot(j).learnt_hard_iron_ut);
  j["learnt_hard_iron_ut"] = nullptr;
  EXPECT_FALSE(protocol::parse_pipeline_snapshot(j).learnt_hard_iron_ut);
}

TEST(PipelineSnapshotJsonTest, AnythingMissingOrMistypedIsRefusedAsASnapshotError) {
  const nlohmann::json good = protocol::to_json(a_walk());
  EXPECT_EQ(error_of({{"version", 2}}), "snapshot: unknown version");
  EXPECT_EQ(error_of(nlohmann::json::array()), "snapshot: unknown version");
  for (const char* key : {"start", "position", "mode", "counters", "calibration", "last_heading_deg"}) {
    nlohmann::json j = good;
    j.erase(key);
    EXPECT_EQ(error_of(j).rfind("snapshot: ", 0), 0u) << key << ": " << error_of(j);
  }
  nlohmann::json j = good;
  j["position"]["east_m"] = "far";
  EXPECT_EQ(error_of(j).rfind("snapshot: ", 0), 0u);
  j = good;
  j["mode"]["pose"] = "Juggling";
  EXPECT_EQ(error_of(j), "snapshot: mode: unknown state or pose");
  j = good;
  j["learnt_hard_iron_ut"] = {1, 2};
  EXPECT_EQ(error_of(j), "snapshot: learnt_hard_iron_ut: three microtesla values");
  j = good;
  j["calibration"] = {{"colour", 1}};
  EXPECT_NE(error_of(j).find("colour"), std::string::npos) << "the calibration's own error names the field";
}

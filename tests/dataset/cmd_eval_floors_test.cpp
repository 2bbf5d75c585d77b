// `pdr eval floors` in-process on ipin2023-track3: the barometer's floor at the surveyed points
// of Trial52, which goes down two floors and back twice, and no floor change on the logs that
// stay on one floor; the movement state where the floor changes, and never stairs on one floor. The bounds are issue
// 30's targets; the figures are in docs/accuracy.md.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "clients/io/datasets.hpp"
#include "clients/pdr/commands.hpp"
#include "tests/support/capture_stdout.hpp"

TEST(CmdEvalFloorsDatasetTest, Trial52IsOnTheRightFloorAndNoOtherLogChangesFloor) {
  if (!pdr::io::datasets_dir()) GTEST_SKIP() << "no ../shared/datasets (set PDR_DATASETS): floors not checked";
  std::string out;
  {
    pdr::test::CaptureStdout capture;
    ASSERT_EQ(pdr::cli::eval_floors({"--json"}), 0);
    out = capture.text();
  }
  const auto j = nlohmann::json::parse(out);
  bool trial52 = false;
  for (const auto& log : j["logs"]) {
    ASSERT_TRUE(log["barometer"].get<bool>()) << log;
    const std::string name = log["recording"];
    EXPECT_EQ(log["floor_changes"], log["true_floor_changes"]) << name;
    if (name.find("Trial52") == std::string::npos) {
      EXPECT_EQ(log["stairs_positions"], 0) << name << ": a walk on one floor is never stairs";
      continue;
    }
    trial52 = true;
    EXPECT_EQ(log["true_floor_changes"], 8);
    EXPECT_GE(log["right_floor"].get<double>() / log["points"].get<double>(), 0.95);
    EXPECT_EQ(log["by_lift"], 0) << "the walker took the stairs";
    // Each position that passes a floor is Downstairs going down and Upstairs going up.
    EXPECT_GE(log["floor_passing_positions"], 8);
    EXPECT_EQ(log["passing_with_stairs_state"], log["floor_passing_positions"]);
  }
  EXPECT_TRUE(trial52);
  EXPECT_EQ(j["summary"]["false_floor_changes"], 0);
}

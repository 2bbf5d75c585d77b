// `pdr calibrate-stride` in-process on tyrex-attitude's walks: calibrated on one walk, tested on
// the same user's other walks in the pose (the check), with the summary it prints.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "clients/io/datasets.hpp"
#include "clients/pdr/commands.hpp"
#include "tests/support/capture_stdout.hpp"

TEST(CmdCalibrateStrideDatasetTest, OneWalkCalibratesTheUsersOtherWalksBetterThanThePopulation) {
  const auto datasets = pdr::io::datasets_dir();
  if (!datasets) GTEST_SKIP() << "no ../shared/datasets (set PDR_DATASETS): stride calibration not checked";
  pdr::cli::Words words;
  for (const auto& entry : std::filesystem::directory_iterator(*datasets / "tyrex-attitude")) {
    const std::string name = entry.path().filename().string();
    for (const char* motion : {"_Texting", "_Phoning", "_Swinging", "_FrontPocket", "_BackPocket"}) {
      if (name.ends_with(motion)) words.push_back(entry.path().string());
    }
  }
  ASSERT_EQ(words.size(), 20u);  // 2 users x Dist/NoDist x 5 walking motions
  std::sort(words.begin(), words.end());
  words.push_back("--json");
  std::string out;
  {
    pdr::test::CaptureStdout capture;
    ASSERT_EQ(pdr::cli::cmd_calibrate_stride(words), 0);
    out = capture.text();
  }
  const auto summary = nlohmann::json::parse(out)["cross_validation_summary"];
  // Per user: Texting, Phoning and Swinging 2 ordered pairs each, Pocket (front and back, Dist
  // and NoDist) 12.
  EXPECT_EQ(summary["pairs"].get<int>(), 36);
  // Measured at this commit: 13 of 36 within 5 %, median 23.4 % before and 9.8 % after, worst
  // 41.2 % (66.8 % while one walk's b was fitted at one speed: Guillaume's swinging walks).
  EXPECT_GE(summary["pairs_within"].get<int>(), 13);
  EXPECT_LT(summary["median_abs_error_after_percent"].get<double>(),
            summary["median_abs_error_before_percent"].get<double>() / 2);
  EXPECT_LT(summary["max_abs_error_after_percent"].get<double>(), 45.0);
}

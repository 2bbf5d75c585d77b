// core/step_detector on the shared recordings, through the evaluations `pdr eval steps` runs
// (the same numbers it prints).
#include "clients/pdr/step_tools.hpp"

#include <gtest/gtest.h>

#include <string>

#include "clients/io/datasets.hpp"

TEST(StepDetectorDatasetTest, OxfordStepCountsMatchTheFootSwitches) {
  const auto datasets = pdr::io::datasets_dir();
  if (!datasets) GTEST_SKIP() << "no ../shared/datasets (set PDR_DATASETS): oxford-steps not checked";
  const auto result = pdr::cli::evaluate_oxford_steps(*datasets / "oxford-steps");
  const auto& summary = result["summary"];
  EXPECT_EQ(summary["traces"].get<int>(), 24);
  // Measured: median 0.993, worst 0.971, 22 of 24 within 2%. The two others are the foot
  // switches' own errors: Dario_FrontPocket_1 (306 switched; about 15 missed steps and 6
  // bounces in the switch record, so about 315 true: 315 detected) and Dario_ArmBand_2 (312;
  // 6 missed, 12 bounces: about 306; 305 detected).
  EXPECT_GE(summary["median_accuracy"].get<double>(), 0.99);
  EXPECT_GE(summary["worst_accuracy"].get<double>(), 0.965);
  EXPECT_GE(summary["within_2_percent"].get<int>(), 22);
  for (const auto& p : result["placements"]) {
    EXPECT_GE(p["accuracy"].get<double>(), 0.97) << p["placement"];
    // Every placement peaks once per step: the paper's one-peak-per-stride rule doubles.
    EXPECT_GT(p["peak_is_stride_accuracy"].get<double>(), -0.3) << p["placement"];
    EXPECT_LT(p["peak_is_stride_accuracy"].get<double>(), 0.6) << p["placement"];
  }
}

TEST(StepDetectorDatasetTest, TyrexSwingingAndPocketWalksCountStridesAsTwoSteps) {
  const auto datasets = pdr::io::datasets_dir();
  if (!datasets) GTEST_SKIP() << "no ../shared/datasets (set PDR_DATASETS): tyrex-attitude not checked";
  const auto result = pdr::cli::evaluate_tyrex_steps(*datasets / "tyrex-attitude");
  // Pooled over the Swinging and Pocket walks, each also on its own: the paper's
  // one-peak-per-stride rule measures 1.1-1.9.
  int checked = 0;
  double reference = 0, detected = 0, paper = 0;
  for (const auto& r : result["recordings"]) {
    const std::string pose = r["pose"];
    if (pose != "Swinging" && pose != "Pocket") continue;
    // Jakob_Dist_Swinging, one |acc| hump per stride, measured 0.59 before the gyroscope's
    // stride counted them as two steps; now 0.83-0.99 each.
    EXPECT_GT(r["ratio"].get<double>(), 0.8) << r["recording"];
    EXPECT_LT(r["ratio"].get<double>(), 1.1) << r["recording"];
    ++checked;
    reference += r["reference_steps"].get<double>();
    detected += r["detected"].get<double>();
    paper += r["peak_is_stride_ratio"].get<double>() * r["reference_steps"].get<double>();
  }
  EXPECT_GE(checked, 12);  // measured 0.925 over 12 walks
  EXPECT_NEAR(detected / reference, 1.0, 0.1);
  EXPECT_GT(paper / reference, 1.4);
}

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "clients/io/datasets.hpp"
#include "tests/support/run_info.hpp"

using pdr::test::run_info;

TEST(CmdInfoDatasetTest, JsonDescribesAnIpinLogfile) {
  const auto datasets = pdr::io::datasets_dir();
  if (!datasets) GTEST_SKIP() << "shared datasets not found (set PDR_DATASETS or see README)";
  const auto [code, out] =
      run_info({(*datasets / "ipin2023-track3/IPIN2023_T3_TrainingTrial21_repetition01.txt").string(), "--json"});
  EXPECT_EQ(code, 0);
  const auto j = nlohmann::json::parse(out);
  EXPECT_EQ(j["format"], "ipin-logfile");
  EXPECT_EQ(j["device"], "samsung SM-G930F");
  EXPECT_EQ(j["streams"]["accelerometer"]["count"], 7457);
  EXPECT_NEAR(j["streams"]["accelerometer"]["rate_hz"].get<double>(), 50, 2);
  EXPECT_EQ(j["streams"]["gyroscope"]["count"], 7457);
  EXPECT_EQ(j["ground_truth"]["landmarks"]["count"], 10);
  EXPECT_EQ(j["ground_truth"]["mocap"]["count"], 0);
  EXPECT_TRUE(j["problems"].empty());
}

TEST(CmdInfoDatasetTest, FindsRelativePathsInTheDatasetsFolder) {
  if (!pdr::io::datasets_dir()) GTEST_SKIP() << "shared datasets not found (set PDR_DATASETS or see README)";
  const auto [code, out] = run_info({"tyrex-attitude/calib_mag_Nexus5_d2"});
  EXPECT_EQ(code, 0);
  EXPECT_NE(out.find("format      tyrex-attitude"), std::string::npos) << out;
}

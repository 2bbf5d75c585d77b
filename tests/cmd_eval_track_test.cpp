// `pdr eval track` in-process on the shared recordings: the summary figures the pipeline's
// targets name, so that a change that loses them fails here and not only in a closing note.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "clients/io/datasets.hpp"
#include "clients/pdr/commands.hpp"
#include "tests/capture_stdout.hpp"

TEST(CmdEvalTrackDatasetTest, TracksMeetTheTargetsOnTheSharedRecordings) {
  const auto datasets = pdr::io::datasets_dir();
  if (!datasets) GTEST_SKIP() << "no ../shared/datasets (set PDR_DATASETS): tracks not checked";
  std::string out;
  {
    pdr::test::CaptureStdout capture;
    ASSERT_EQ(pdr::cli::eval_track({"--json"}), 0);
    out = capture.text();
  }
  const auto j = nlohmann::json::parse(out);
  // Measured at this commit: 3.40 %, 6.8 m, 4.95 %. A textbook PDR with the phone's own
  // orientation gets about 8 % and 31 m on the IPIN logs.
  EXPECT_LE(j["ipin_median_mean_pct_fitted"].get<double>(), 4.0);
  EXPECT_LE(j["ipin_p75_m_absolute"].get<double>(), 15.0);
  EXPECT_LE(j["tyrex_walking_mean_pct"].get<double>(), 5.0);
  // Every recording with ground truth gave a track: 24 tyrex walks and runs, 13 IPIN logs twice.
  EXPECT_EQ(j["recordings"].size(), 24u + 2 * 13u);
}

// pdr and pdrd as a user meets them on the command line: --help and --version answer and exit
// 0 without doing any work, a mistyped option or a combination that cannot work is refused by
// name (exit 2), and an output path that cannot be written is refused before the run.
#include <gtest/gtest.h>

#include <filesystem>

#include "tests/support/run_binary.hpp"

using pdr::test::run_binary;

TEST(CommandLineTest, HelpAndVersionExitZero) {
  const auto version = run_binary(PDR_BINARY, "--version");
  EXPECT_EQ(version.exit_code, 0);
  EXPECT_EQ(version.out.rfind("pdr ", 0), 0u) << version.out;
  const auto daemon_version = run_binary(PDRD_BINARY, "--version");
  EXPECT_EQ(daemon_version.exit_code, 0);
  EXPECT_EQ(daemon_version.out, "pdrd" + version.out.substr(3));

  // eval track would read every dataset; with --help it lists its options and stops.
  const auto track_help = run_binary(PDR_BINARY, "eval track --help");
  EXPECT_EQ(track_help.exit_code, 0) << track_help.out;
  EXPECT_NE(track_help.out.find("--phone-calibration"), std::string::npos) << track_help.out;
  EXPECT_NE(track_help.out.find("--calibration FILE"), std::string::npos) << track_help.out;
  const auto run_help = run_binary(PDR_BINARY, "run --help");
  EXPECT_EQ(run_help.exit_code, 0);
  EXPECT_NE(run_help.out.find("--no-hard-iron-refinement"), std::string::npos) << run_help.out;
  // Each option says what it does.
  EXPECT_NE(run_help.out.find("without refining its offset"), std::string::npos) << run_help.out;
  EXPECT_EQ(run_binary(PDR_BINARY, "eval --help").exit_code, 0);
}

TEST(CommandLineTest, AMistypedOptionIsRefusedByName) {
  const auto r = run_binary(PDR_BINARY, "run nowhere.csv --out /tmp/x.csv --no-hardiron-refinement");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("not expected: --no-hardiron-refinement"), std::string::npos) << r.out;
  EXPECT_EQ(run_binary(PDR_BINARY, "info --jsn nowhere").exit_code, 2);
  const auto no_plan = run_binary(PDR_BINARY, "run nowhere.csv --out /tmp/x.csv --map-match");
  EXPECT_EQ(no_plan.exit_code, 2);
  EXPECT_NE(no_plan.out.find("--map-match needs --floor-plan or --site"), std::string::npos) << no_plan.out;
  EXPECT_EQ(run_binary(PDR_BINARY, "run nowhere.csv --out /tmp/x.csv --floor-plan plan.geojson").exit_code, 2);
  const auto both = run_binary(PDR_BINARY, "run nowhere.csv --out /tmp/x.csv --floor-plan p.json --site s.json");
  EXPECT_EQ(both.exit_code, 2);
  EXPECT_NE(both.out.find("--floor-plan or --site, not both"), std::string::npos) << both.out;
  const auto fixes = run_binary(PDR_BINARY, "run nowhere.csv --out /tmp/x.csv --fixes all");
  EXPECT_EQ(fixes.exit_code, 2);
  EXPECT_NE(fixes.out.find("--fixes takes first, every or none, not 'all'"), std::string::npos) << fixes.out;
  const auto every = run_binary(PDR_BINARY, "run nowhere.csv --out /tmp/x.csv --fixes every");
  EXPECT_EQ(every.exit_code, 2);
  EXPECT_NE(every.out.find("--fixes every needs --map-match"), std::string::npos) << every.out;
}

TEST(CommandLineTest, AnUnwritableOutputIsRefusedBeforeTheRun) {
  // The recording does not exist either: the output path is checked first.
  const auto r = run_binary(PDR_BINARY, "run nowhere.csv --out /no/such/dir/track.csv");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("cannot write /no/such/dir/track.csv: no folder /no/such/dir"), std::string::npos) << r.out;
}

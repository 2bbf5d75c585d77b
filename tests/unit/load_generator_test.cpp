#include "clients/pdr/load_generator.hpp"

#include <gtest/gtest.h>

#include "clients/pdr/args.hpp"
#include "clients/pdr/commands.hpp"

namespace pdr::cli {
namespace {

TEST(LoadGeneratorTest, LoopedStreamKeepsTheClockIncreasingAcrossTheSeam) {
  std::vector<RawSample> samples;
  for (int k = 0; k < 10; ++k) samples.push_back({SensorType::Accelerometer, 5 + k * 0.01, {double(k), 0, 0}});
  const auto out = looped_stream(samples, 7, 0.25, 0.01);
  ASSERT_EQ(out.size(), 26u);  // 5.07 .. 5.32
  for (std::size_t i = 0; i < out.size(); ++i) {
    EXPECT_NEAR(out[i].t_s, 5.07 + static_cast<double>(i) * 0.01, 1e-9) << i;
    EXPECT_EQ(out[i].value.x(), static_cast<double>((7 + i) % 10)) << i;
  }
  EXPECT_TRUE(looped_stream({}, 0, 1, 0.01).empty());
  EXPECT_TRUE(looped_stream(samples, 10, 1, 0.01).empty());
}

TEST(LoadGeneratorTest, ParsesPrometheusSeries) {
  const auto m = parse_prometheus(
      "# HELP pdrd_samples_in_total Samples.\n# TYPE pdrd_samples_in_total counter\npdrd_samples_in_total 1234\n"
      "pdrd_drops_total{reason=\"bad_id\"} 2\npdrd_drops_total{reason=\"lost\"} 0\nbroken line\n"
      "pdrd_ingest_latency_seconds_bucket{le=\"+Inf\"} 7\n\n");
  EXPECT_EQ(m.size(), 4u);
  EXPECT_EQ(m.at("pdrd_samples_in_total"), 1234);
  EXPECT_EQ(m.at("pdrd_drops_total{reason=\"bad_id\"}"), 2);
  EXPECT_EQ(m.at("pdrd_ingest_latency_seconds_bucket{le=\"+Inf\"}"), 7);
}

TEST(LoadGeneratorTest, ReadsCpuTicksFromProcStat) {
  // comm with a space and a parenthesis; utime 1500 and stime 250 are fields 14 and 15.
  EXPECT_EQ(proc_stat_cpu_ticks("4242 (pdr d) x) S 1 4242 4242 0 -1 4194560 1000 0 0 0 1500 250 0 0 20 0 3 0"), 1750u);
  EXPECT_EQ(proc_stat_cpu_ticks("4242 (pdrd) S 1 2 3"), std::nullopt);
  EXPECT_EQ(proc_stat_cpu_ticks("garbage"), std::nullopt);
}

TEST(LoadGeneratorTest, ReportCountsEveryKindOfDrop) {
  LoadReport r;
  r.duration_s = 2;
  r.ack_errors = 1;
  r.missing_acks = 2;
  r.positions_expected = 10;
  r.positions_received = 7;
  r.daemon_drops["subscriber_replaced"] = 4;
  EXPECT_EQ(r.dropped(), 1 + 2 + 3 + 4);
  r.positions_received = 12;
  EXPECT_EQ(r.dropped(), 1 + 2 + 4);
  EXPECT_DOUBLE_EQ(r.positions_per_s(), 6);
}

TEST(ReplayArgsTest, RejectsBadArgumentsBeforeConnecting) {
  const Words recording{"no-such-recording"};
  const auto replay = [&](Words extra) {
    Words w = recording;
    w.insert(w.end(), extra.begin(), extra.end());
    return cmd_replay(w);
  };
  EXPECT_THROW(cmd_replay({}), UsageError);
  EXPECT_THROW(replay({"--transport", "tcp"}), UsageError);
  EXPECT_THROW(replay({"--port", "70000"}), UsageError);
  EXPECT_THROW(replay({"--port", "eighty"}), UsageError);
  EXPECT_THROW(replay({"--batch-s", "0"}), UsageError);
  EXPECT_THROW(replay({"--user", "no spaces"}), UsageError);
  EXPECT_THROW(replay({"--seed", "-1"}), UsageError);
  EXPECT_THROW(replay({"--speed"}), UsageError);  // no value
  // Valid arguments get as far as reading the recording.
  EXPECT_THROW(replay({"--speed", "2"}), std::runtime_error);
}

TEST(LoadArgsTest, RejectsBadArgumentsBeforeConnecting) {
  EXPECT_THROW(cmd_load({"rec"}), UsageError);                               // --phones and --duration are required
  EXPECT_THROW(cmd_load({"--phones", "5", "--duration", "3"}), UsageError);  // no recording
  EXPECT_THROW(cmd_load({"rec", "--phones", "0", "--duration", "3"}), UsageError);
  EXPECT_THROW(cmd_load({"rec", "--phones", "2.5", "--duration", "3"}), UsageError);
  EXPECT_THROW(cmd_load({"rec", "--phones", "100000", "--duration", "3"}), UsageError);
  EXPECT_THROW(cmd_load({"rec", "--phones", "5", "--duration", "0"}), UsageError);
  EXPECT_THROW(cmd_load({"rec", "--phones", "5", "--duration", "3", "--transport", "sctp"}), UsageError);
  EXPECT_THROW(cmd_load({"rec", "--phones", "5", "--duration", "3", "--threads", "0"}), UsageError);
}

}  // namespace
}  // namespace pdr::cli

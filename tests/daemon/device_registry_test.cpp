// server/device_registry: the per-device counts as /metrics shows them, and its log of refusals.
#include "server/device_registry.hpp"

#include <gtest/gtest.h>
#include <spdlog/sinks/ringbuffer_sink.h>
#include <spdlog/spdlog.h>

#include "server/user_session.hpp"

using namespace pdr::server;

TEST(DeviceRegistryTest, MetricsHaveASeriesPerDeviceWithItsLabelsQuoted) {
  DeviceRegistry registry;
  registry.accepted("pixel-7", "alice", Transport::sensor_logger, 300);
  registry.accepted("pixel-7", "alice", Transport::sensor_logger, 200);
  registry.refused("hyperimu-10.0.0.2", "bob", Transport::hyperimu, 4, "13 values per line");
  registry.refused("odd\"one\\\n", "carol", Transport::websocket, 1, "bad");
  const std::string text = registry.render_metrics();
  EXPECT_NE(text.find("# TYPE pdrd_device_accepted_total counter\n"), std::string::npos);
  EXPECT_NE(text.find("\npdrd_device_accepted_total{device=\"pixel-7\",transport=\"sensor_logger\"} 500\n"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("\npdrd_device_refused_total{device=\"hyperimu-10.0.0.2\",transport=\"hyperimu\"} 4\n"),
            std::string::npos);
  EXPECT_NE(text.find("\npdrd_device_refused_total{device=\"odd\\\"one\\\\\\n\",transport=\"websocket\"} 1\n"),
            std::string::npos)
      << text;
}

TEST(DeviceRegistryTest, RefusalsAreLoggedAtOnceThenAtMostOnceAnInterval) {
  auto sink = std::make_shared<spdlog::sinks::ringbuffer_sink_mt>(16);
  const auto previous = spdlog::default_logger();
  spdlog::set_default_logger(std::make_shared<spdlog::logger>("test", sink));
  DeviceRegistry registry;
  for (int i = 0; i < 100; ++i) registry.refused("hyperimu-10.0.0.2", "bob", Transport::hyperimu, 1, "13 values");
  registry.refused("pixel-7", "alice", Transport::sensor_logger, 2, "2 entries with a missing field");
  spdlog::set_default_logger(previous);
  const auto lines = sink->last_formatted();
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_NE(lines[0].find("hyperimu hyperimu-10.0.0.2 (bob): 1 refused: 13 values"), std::string::npos) << lines[0];
  EXPECT_NE(lines[1].find("sensor_logger pixel-7 (alice): 2 refused"), std::string::npos) << lines[1];
}

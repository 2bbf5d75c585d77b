// server/device_registry: the per-device counts as /metrics shows them.
#include "server/device_registry.hpp"

#include <gtest/gtest.h>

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

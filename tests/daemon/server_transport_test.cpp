// The real pdrd on loopback: what each transport tells the phone. UDP batches are
// acknowledged in datagrams of their own once committed; WebSocket peers get a close frame
// (1001, going away) when the daemon stops.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "tests/support/daemon_fixture.hpp"

using namespace std::chrono_literals;
using namespace pdr::test;

namespace {

std::vector<pdr::RawSample> still_phone(int n) {
  std::vector<pdr::RawSample> samples;
  for (int i = 0; i < n; ++i) {
    samples.push_back({pdr::SensorType::Accelerometer, i * 0.01, {0.1 * std::sin(i * 0.3), 0.2, 9.81}});
  }
  return samples;
}

}  // namespace

TEST(ServerTransportTest, UdpBatchesAreAcknowledgedOnceCommitted) {
  const auto dir = fresh_dir("pdrd-udp-ack");
  Daemon daemon(dir);
  auto batches = make_batches("carol", still_phone(1000));  // 10 s: 20 batches
  ASSERT_EQ(batches.size(), 20u);
  pdr::client::UdpClient udp(kHost, daemon.udp_port);
  for (auto& b : batches) {
    b.token = kPhoneToken;
    udp.send(pdr::protocol::serialize_datagram(b));
  }
  udp.send(pdr::protocol::serialize_datagram(batches[3]));  // a re-send
  pdr::protocol::IngestBatch unauthorized = batches[4];
  unauthorized.token = "wrong";
  udp.send(pdr::protocol::serialize_datagram(unauthorized));  // never answered

  std::set<std::uint64_t> acked;
  int duplicates = 0;
  for (int i = 0; i < 21; ++i) {
    const auto datagram = udp.receive(5s);
    ASSERT_TRUE(datagram) << "only " << i << " acks";
    const auto payload = pdr::protocol::open_datagram(*datagram);
    ASSERT_TRUE(payload) << payload.error.detail;
    const auto reply = pdr::protocol::parse_reply(*payload.value);
    ASSERT_TRUE(reply && reply.value->ack) << *payload.value;
    EXPECT_EQ(reply.value->ack->session, "walk-1");
    if (reply.value->ack->duplicate) {
      ++duplicates;
      EXPECT_EQ(reply.value->ack->seq, 3u);
    } else {
      EXPECT_TRUE(acked.insert(reply.value->ack->seq).second) << "acked twice: " << reply.value->ack->seq;
    }
  }
  EXPECT_EQ(acked.size(), 20u);
  EXPECT_EQ(*acked.rbegin(), 19u);
  EXPECT_EQ(duplicates, 1);
  EXPECT_FALSE(udp.receive(200ms)) << "the unauthorized datagram was answered";
  EXPECT_EQ(daemon.get_json("/v1/users/carol").at("samples_in"), 1000);
  std::filesystem::remove_all(dir);
}

TEST(ServerTransportTest, StoppingSendsWebSocketPeersACloseFrame) {
  const auto dir = fresh_dir("pdrd-close");
  Daemon daemon(dir);
  pdr::client::WebSocketClient phone(kHost, daemon.http_port, std::string("/v1/ingest?token=") + kPhoneToken);
  pdr::client::WebSocketClient dashboard(kHost, daemon.http_port,
                                         std::string("/v1/subscribe?token=") + kDashboardToken);
  const auto batch = make_batches("dave", still_phone(100)).front();
  phone.send(pdr::protocol::serialize_batch(batch));
  ASSERT_TRUE(phone.receive(5s));  // the ack: the connection is up and registered

  // Read while pdrd stops: it waits for each peer's answering close frame. A close frame
  // ends a read with "gracefully closed" (websocket::error::closed), a dropped connection
  // with "End of file", "reset" or "not connected".
  daemon.send_signal(SIGTERM);
  for (auto* ws : {&phone, &dashboard}) {
    try {
      while (ws->receive(5s)) {
      }
      ADD_FAILURE() << "no close within 5 s";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("gracefully closed"), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(daemon.kill_now(SIGTERM), 0);  // already exiting: waits for the clean exit
  std::filesystem::remove_all(dir);
}

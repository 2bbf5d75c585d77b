#pragma once
// Publishes each position to an MQTT broker (mqtt-url), retained, on the user's topic
// (mqtt-topic), as OwnTracks' location JSON (protocol::owntracks_location): what Home
// Assistant, OwnTracks Recorder, Node-RED and Grafana's MQTT source already read.
// Until the broker first answers, pdrd retries on a timer; from then on libmosquitto runs the
// connection on a thread of its own and reconnects by itself. A position that cannot go out (no
// connection, or a backlog that is not draining) is counted, not queued without bound.

#include <atomic>
#include <memory>
#include <string>

#include "server/config.hpp"
#include "server/net.hpp"
#include "server/shared_state.hpp"

struct mosquitto;

namespace pdr::server {

class MqttPublisher : public Subscriber {
 public:
  /// Starts connecting, retrying on `control`; the broker may be down now and come up later.
  /// Throws ConfigError for a bad mqtt-url, std::runtime_error when libmosquitto cannot start.
  MqttPublisher(const Config& config, Metrics& metrics, net::io_context& control);
  ~MqttPublisher() override;  // disconnects and joins libmosquitto's thread
  /// Stops retrying the first connection (before `control` stops).
  void stop();
  MqttPublisher(const MqttPublisher&) = delete;
  MqttPublisher& operator=(const MqttPublisher&) = delete;

  bool wants(const std::string&) const override { return true; }
  void deliver(const std::string& user, bool is_position, std::shared_ptr<const std::string> message) override;
  /// Clears the user's retained position at the broker.
  void forget(const std::string& user) override;

  /// Messages published and not yet written to the broker's socket, at most.
  static constexpr int kMaxBacklog = 10000;

 private:
  static void on_connect(struct mosquitto*, void* self, int rc);
  static void on_disconnect(struct mosquitto*, void* self, int rc);
  static void on_publish(struct mosquitto*, void* self, int mid);
  void connect();  // until the first connection is under way, then libmosquitto's thread
  std::string topic(const std::string& user) const;
  void publish(const std::string& user, const std::string& payload);

  const Config& config_;
  Metrics& metrics_;
  const MqttBroker broker_;
  struct mosquitto* client_ = nullptr;
  net::steady_timer retry_;
  std::chrono::seconds retry_delay_{1};
  bool looping_ = false;  // libmosquitto's thread runs
  std::atomic<int> backlog_{0};
  std::atomic<bool> connected_{false};
};

}  // namespace pdr::server

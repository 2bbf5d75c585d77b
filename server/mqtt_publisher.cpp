#include "server/mqtt_publisher.hpp"

#include <mosquitto.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <stdexcept>

#include "protocol/track_formats.hpp"
#include "protocol/wire_messages.hpp"

namespace pdr::server {

namespace {

// libmosquitto's global state, set up once for the process.
void init_library() {
  static const int once = [] { return mosquitto_lib_init(); }();
  if (once != MOSQ_ERR_SUCCESS) throw std::runtime_error("mqtt: cannot initialise libmosquitto");
}

constexpr int kKeepAliveS = 30;
constexpr std::chrono::seconds kMaxRetryDelay{30};

}  // namespace

MqttPublisher::MqttPublisher(const Config& config, Metrics& metrics, net::io_context& control)
    : config_(config), metrics_(metrics), broker_(parse_mqtt_url(config.mqtt_url)), retry_(control) {
  init_library();
  // No client id: the broker's own, so that two pdrd never knock each other off.
  client_ = mosquitto_new(nullptr, true, this);
  if (!client_) throw std::runtime_error("mqtt: cannot create a client");
  if (!broker_.username.empty()) {
    mosquitto_username_pw_set(client_, broker_.username.c_str(),
                              broker_.password.empty() ? nullptr : broker_.password.c_str());
  }
  mosquitto_connect_callback_set(client_, &MqttPublisher::on_connect);
  mosquitto_disconnect_callback_set(client_, &MqttPublisher::on_disconnect);
  mosquitto_publish_callback_set(client_, &MqttPublisher::on_publish);
  mosquitto_reconnect_delay_set(client_, 1, kMaxRetryDelay.count(), true);
  connect();
}

MqttPublisher::~MqttPublisher() {
  if (looping_) {
    mosquitto_disconnect(client_);
    mosquitto_loop_stop(client_, false);
  }
  mosquitto_destroy(client_);
}

void MqttPublisher::stop() { retry_.cancel(); }

void MqttPublisher::connect() {
  // libmosquitto's thread takes over reconnecting only from a first attempt that got under
  // way: after one refused at once (the broker is down) it would wait for good.
  const int rc = mosquitto_connect_async(client_, broker_.host.c_str(), broker_.port, kKeepAliveS);
  if (rc == MOSQ_ERR_SUCCESS) {
    if (mosquitto_loop_start(client_) != MOSQ_ERR_SUCCESS) throw std::runtime_error("mqtt: cannot start a thread");
    looping_ = true;
    return;
  }
  spdlog::warn("mqtt {}:{}: {}; retrying in {} s", broker_.host, broker_.port,
               rc == MOSQ_ERR_ERRNO ? std::strerror(errno) : mosquitto_strerror(rc), retry_delay_.count());
  retry_.expires_after(retry_delay_);
  retry_delay_ = std::min(2 * retry_delay_, kMaxRetryDelay);
  retry_.async_wait([this](beast::error_code ec) {
    if (!ec) connect();
  });
}

void MqttPublisher::on_connect(struct mosquitto*, void* self, int rc) {
  auto& p = *static_cast<MqttPublisher*>(self);
  if (rc != 0) {
    spdlog::warn("mqtt: the broker refused the connection: {}", mosquitto_connack_string(rc));
    return;
  }
  spdlog::info("mqtt: connected to {}", p.config_.mqtt_url.substr(p.config_.mqtt_url.rfind('@') + 1));
  p.connected_ = true;
  p.metrics_.mqtt_connected = 1;
}

void MqttPublisher::on_disconnect(struct mosquitto*, void* self, int rc) {
  auto& p = *static_cast<MqttPublisher*>(self);
  if (rc != 0 && p.connected_) spdlog::warn("mqtt: connection lost ({}); reconnecting", mosquitto_strerror(rc));
  p.connected_ = false;
  p.metrics_.mqtt_connected = 0;
  // What was waiting to go out went with the connection (QoS 0).
  p.backlog_ = 0;
}

void MqttPublisher::on_publish(struct mosquitto*, void* self, int) {
  auto& p = *static_cast<MqttPublisher*>(self);
  if (p.backlog_.fetch_sub(1) <= 0) p.backlog_.fetch_add(1);
}

std::string MqttPublisher::topic(const std::string& user) const {
  std::string t = config_.mqtt_topic;
  return t.replace(t.find("{user}"), 6, user);
}

void MqttPublisher::deliver(const std::string& user, bool is_position, std::shared_ptr<const std::string> message) {
  if (!is_position) return;
  const auto event = protocol::parse_event(*message);
  const auto* position = event ? std::get_if<PositionEvent>(&event.value->event) : nullptr;
  if (!position) return;  // pdrd's own serialisation: cannot happen
  const auto unix_s =
      std::chrono::duration_cast<std::chrono::seconds>(std::chrono::system_clock::now().time_since_epoch()).count();
  publish(user, protocol::owntracks_location(user, *position, config_.geo_origin, unix_s).dump());
}

void MqttPublisher::forget(const std::string& user) { publish(user, ""); }  // an empty retained message

void MqttPublisher::publish(const std::string& user, const std::string& payload) {
  if (!connected_) {
    metrics_.mqtt_unsent_offline.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  if (backlog_.fetch_add(1) >= kMaxBacklog) {
    backlog_.fetch_sub(1);
    metrics_.mqtt_unsent_backlog.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  const int rc = mosquitto_publish(client_, nullptr, topic(user).c_str(), static_cast<int>(payload.size()),
                                   payload.data(), 0, true);
  if (rc != MOSQ_ERR_SUCCESS) {
    backlog_.fetch_sub(1);
    metrics_.mqtt_unsent_offline.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  metrics_.mqtt_published.fetch_add(1, std::memory_order_relaxed);
}

}  // namespace pdr::server

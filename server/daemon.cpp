#include "server/daemon.hpp"

#include <spdlog/spdlog.h>

#include <malloc.h>

#include <fstream>
#include <thread>

#include "server/app_ingest.hpp"
#include "server/http_session.hpp"
#include "server/hyperimu_listener.hpp"
#include "server/listener.hpp"
#include "server/mqtt_publisher.hpp"
#include "server/sensor_server_connector.hpp"
#include "server/shared_state.hpp"
#include "server/tls_detector.hpp"
#include "server/udp_listener.hpp"

namespace pdr::server {

namespace {

void write_port_file(const std::string& path, unsigned short http_port, unsigned short udp_port,
                     unsigned short hyperimu_port) {
  // Written to a temporary name and renamed: a reader never sees half a file.
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    out << "http=" << http_port << " udp=" << udp_port << " hyperimu=" << hyperimu_port << "\n";
    if (!out) throw std::runtime_error("cannot write port file " + tmp);
  }
  std::filesystem::rename(tmp, path);
}

// How long connections get at shutdown to write their last acks and close frames.
constexpr std::chrono::milliseconds kCloseGrace{1000};

// Stops the io_context once every connection has closed, or at `deadline`.
void wait_for_closes(SharedState& state, std::shared_ptr<net::steady_timer> timer,
                     std::chrono::steady_clock::time_point deadline) {
  if (state.open_connections() == 0 || std::chrono::steady_clock::now() >= deadline) return state.io().stop();
  timer->expires_after(std::chrono::milliseconds(10));
  timer->async_wait([&state, timer, deadline](beast::error_code) { wait_for_closes(state, timer, deadline); });
}

// Once a second: what the phone apps left held reaches its sessions (AppIngest::flush_idle).
// And once pipelines were freed, the heap they held goes back to the system: glibc keeps
// freed memory for reuse, so a burst of users would otherwise hold pdrd at its peak for good.
void once_a_second(SharedState& state, std::shared_ptr<net::steady_timer> timer, std::int64_t live_before) {
  timer->expires_after(std::chrono::seconds(1));
  timer->async_wait([&state, timer, live_before](beast::error_code ec) {
    if (ec) return;  // cancelled: shutting down
    state.app_ingest().flush_idle(std::chrono::steady_clock::now());
    const std::int64_t live = state.metrics().sessions_live.load(std::memory_order_relaxed);
    if (live < live_before) malloc_trim(0);
    once_a_second(state, timer, live);
  });
}

}  // namespace

int run_daemon(const Config& config) {
  validate(config);
  spdlog::set_level(spdlog::level::from_str(config.log_level));
  const unsigned threads = config.threads ? config.threads : std::max(1u, std::thread::hardware_concurrency());

  Store store(config.data_dir, std::chrono::milliseconds(config.commit_interval_ms),
              config.store_synchronous == "full" ? Durability::power_loss : Durability::process_crash,
              config.retention_days);
  // Destroyed before `state`: pending handlers own connections that refer to it.
  auto io_owner = std::make_unique<IoContexts>(threads);
  auto& io = *io_owner;
  SharedState state(config, store, io);

  const auto address = net::ip::make_address(config.listen_address);
  Listener::OnConnection http = [&state](tcp::socket socket) {
    std::make_shared<HttpSession>(state, HttpStream(std::in_place_type<beast::tcp_stream>, std::move(socket)))->run();
  };
  if (!config.tls_certificate.empty()) {
    http = [&state, tls = load_tls_context(config.tls_certificate, config.tls_key)](tcp::socket socket) {
      std::make_shared<TlsDetector>(state, std::move(socket), tls)->run();
    };
  }
  auto listener = std::make_shared<Listener>(state, tcp::endpoint(address, config.port), std::move(http));
  auto udp_listener = std::make_shared<UdpListener>(state, net::ip::udp::endpoint(address, config.udp_port));
  std::shared_ptr<Listener> hyperimu_listener;  // off unless a port is set: HyperIMU has no token
  if (config.hyperimu_port != 0) {
    hyperimu_listener = std::make_shared<Listener>(
        state, tcp::endpoint(address, config.hyperimu_port),
        [&state](tcp::socket socket) { std::make_shared<HyperImuConnection>(state, std::move(socket))->run(); });
  }
  std::shared_ptr<MqttPublisher> mqtt;
  if (!config.mqtt_url.empty()) {
    mqtt = std::make_shared<MqttPublisher>(config, state.metrics(), io.control());
    state.subscribe(mqtt);
  }
  std::vector<std::shared_ptr<SensorServerConnector>> sensor_server_phones;
  for (const auto& entry : config.sensorserver_phones) {
    sensor_server_phones.push_back(std::make_shared<SensorServerConnector>(state, parse_sensor_server_phone(entry)));
  }
  listener->run();
  udp_listener->run();
  if (hyperimu_listener) hyperimu_listener->run();
  for (const auto& phone : sensor_server_phones) phone->run();
  auto idle_flush = std::make_shared<net::steady_timer>(io.control());
  once_a_second(state, idle_flush, 0);
  const auto http_port = listener->local_endpoint().port();
  const auto udp_port = udp_listener->local_endpoint().port();
  const unsigned short hyperimu_port = hyperimu_listener ? hyperimu_listener->local_endpoint().port() : 0;
  if (!config.port_file.empty()) write_port_file(config.port_file, http_port, udp_port, hyperimu_port);
  spdlog::info("pdrd listening on {} {} {} udp {} hyperimu {}, {} sensorserver phones, data in {}, {} threads",
               config.listen_address, config.tls_certificate.empty() ? "http/ws" : "http/ws/https/wss", http_port,
               udp_port, hyperimu_port, sensor_server_phones.size(), config.data_dir, threads);

  // Shutdown: stop taking input, save every session, commit everything, then stop.
  auto signals = std::make_unique<net::signal_set>(io.control(), SIGINT, SIGTERM);
  signals->async_wait([&](beast::error_code ec, int signal) {
    if (ec) return;
    spdlog::info("signal {}: shutting down", signal);
    listener->stop();
    udp_listener->stop();
    if (hyperimu_listener) hyperimu_listener->stop();
    for (const auto& phone : sensor_server_phones) phone->stop();
    if (mqtt) mqtt->stop();
    idle_flush->cancel();
    state.park_all([&] {
      store.flush();  // every ack is now queued on its connection
      if (state.shut_down_connections() == 0) return io.stop();
      wait_for_closes(state, std::make_shared<net::steady_timer>(io.control()),
                      std::chrono::steady_clock::now() + kCloseGrace);
    });
  });

  io.run();
  // Commit the last writes while their acks can still be posted (io stopped, not destroyed).
  store.flush();
  signals.reset();
  idle_flush.reset();
  listener.reset();
  udp_listener.reset();
  hyperimu_listener.reset();
  sensor_server_phones.clear();
  state.drop_sessions();
  mqtt.reset();  // after the last position was published; its retry timer is on `io`
  io_owner.reset();
  spdlog::info("pdrd stopped; store flushed ({} commits)", store.stats().commits);
  return 0;
}

}  // namespace pdr::server

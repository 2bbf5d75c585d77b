#include "server/daemon.hpp"

#include <spdlog/spdlog.h>

#include <fstream>
#include <thread>

#include "server/listener.hpp"
#include "server/shared_state.hpp"
#include "server/udp_listener.hpp"

namespace pdr::server {

namespace {

void write_port_file(const std::string& path, unsigned short http_port, unsigned short udp_port) {
  // Written to a temporary name and renamed: a reader never sees half a file.
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    out << "http=" << http_port << " udp=" << udp_port << "\n";
    if (!out) throw std::runtime_error("cannot write port file " + tmp);
  }
  std::filesystem::rename(tmp, path);
}

}  // namespace

int run_daemon(const Config& config) {
  validate(config);
  spdlog::set_level(spdlog::level::from_str(config.log_level));
  const unsigned threads = config.threads ? config.threads : std::max(1u, std::thread::hardware_concurrency());

  Store store(config.data_dir, std::chrono::milliseconds(config.commit_interval_ms));
  // Destroyed before `state`: pending handlers own connections that refer to it.
  auto io_owner = std::make_unique<net::io_context>(static_cast<int>(threads));
  auto& io = *io_owner;
  SharedState state(config, store, io);

  const auto address = net::ip::make_address(config.listen_address);
  auto listener = std::make_shared<Listener>(state, tcp::endpoint(address, config.port));
  auto udp_listener = std::make_shared<UdpListener>(state, udp::endpoint(address, config.udp_port));
  listener->run();
  udp_listener->run();
  const auto http_port = listener->local_endpoint().port();
  const auto udp_port = udp_listener->local_endpoint().port();
  if (!config.port_file.empty()) write_port_file(config.port_file, http_port, udp_port);
  spdlog::info("pdrd listening on {} http/ws {} udp {}, data in {}, {} threads", config.listen_address, http_port,
               udp_port, config.data_dir, threads);

  // Shutdown: stop taking input, save every session, commit everything, then stop.
  auto signals = std::make_unique<net::signal_set>(io, SIGINT, SIGTERM);
  signals->async_wait([&](beast::error_code ec, int signal) {
    if (ec) return;
    spdlog::info("signal {}: shutting down", signal);
    listener->stop();
    udp_listener->stop();
    state.park_all([&] {
      store.flush();
      io.stop();
    });
  });

  // A handler that throws is a bug, but one user's bad moment must not stop everyone's.
  auto run = [&io] {
    for (;;) {
      try {
        io.run();
        return;
      } catch (const std::exception& e) {
        spdlog::error("handler failed: {}", e.what());
      }
    }
  };
  std::vector<std::thread> pool;
  for (unsigned i = 1; i < threads; ++i) pool.emplace_back(run);
  run();
  for (auto& t : pool) t.join();
  // Commit the last writes while their acks can still be posted (io stopped, not destroyed).
  store.flush();
  signals.reset();
  listener.reset();
  udp_listener.reset();
  state.drop_sessions();
  io_owner.reset();
  spdlog::info("pdrd stopped; store flushed ({} commits)", store.stats().commits);
  return 0;
}

}  // namespace pdr::server

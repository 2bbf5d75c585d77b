#pragma once
// HyperIMU over TCP (protocol/hyperimu.hpp): one connection = one app session of the phone
// at the peer's address; CSV lines in hyperimu-format; readings go to AppIngest.

#include <array>
#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "protocol/hyperimu.hpp"
#include "server/net.hpp"

namespace pdr::server {

class SharedState;

class HyperImuConnection : public std::enable_shared_from_this<HyperImuConnection> {
 public:
  HyperImuConnection(SharedState& state, tcp::socket&& socket);
  ~HyperImuConnection();
  void run();

 private:
  void do_read();
  void on_read(beast::error_code ec, std::size_t bytes);

  SharedState& state_;
  beast::tcp_stream stream_;
  const std::string device_;               // "hyperimu-" + the peer's address
  const protocol::HyperImuFormat format_;  // hyperimu-device-formats for device_, else hyperimu-format
  std::string user_;
  std::string app_session_;
  std::array<char, 4096> buffer_;
  protocol::LineSplitter lines_;
  std::vector<protocol::AppReading> readings_;  // scratch, reused
  std::uint64_t line_count_ = 0;
};

}  // namespace pdr::server

#pragma once
// UDP ingest: one datagram = one batch (protocol::parse_datagram). One socket, one strand;
// datagrams go to the users' sessions, which put them back in sequence order and count
// losses. Each accepted batch is acknowledged to its sender once committed, in a datagram
// of its own; nothing else is ever sent, so a forged sender address gains an attacker at
// most one small ack per valid, authorized batch.

#include <array>
#include <memory>
#include <string>
#include <unordered_map>

#include "protocol/wire_messages.hpp"
#include "server/net.hpp"

namespace pdr::server {

class SharedState;
class UserSession;

class UdpListener : public std::enable_shared_from_this<UdpListener> {
 public:
  /// Opens and binds; throws boost::system::system_error naming the step that failed.
  UdpListener(SharedState& state, net::ip::udp::endpoint endpoint);
  void run();
  void stop();
  net::ip::udp::endpoint local_endpoint() const { return socket_.local_endpoint(); }

 private:
  void do_receive();
  void on_receive(beast::error_code ec, std::size_t bytes);
  void send_reply(const net::ip::udp::endpoint& to, std::string text);

  SharedState& state_;
  net::ip::udp::socket socket_;
  net::ip::udp::endpoint sender_;
  // One byte more than the protocol allows, so that an oversized datagram is seen as such.
  std::array<std::byte, protocol::kMaxDatagramBytes + 1> buffer_;
  // Sessions looked up so far: this strand's own cache, so datagrams take no lock.
  std::unordered_map<std::string, std::shared_ptr<UserSession>> sessions_;
  std::size_t replies_in_flight_ = 0;  // bounded: a burst of acks cannot grow memory
};

}  // namespace pdr::server

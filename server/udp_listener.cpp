#include "server/udp_listener.hpp"

#include "server/shared_state.hpp"

namespace pdr::server {

UdpListener::UdpListener(SharedState& state, net::ip::udp::endpoint endpoint)
    : state_(state), socket_(net::make_strand(state.io().control())) {
  beast::error_code ec;
  socket_.open(endpoint.protocol(), ec);
  if (ec) throw boost::system::system_error(ec, "udp open");
  // Bursts from many phones arrive faster than one strand parses: give the kernel room.
  socket_.set_option(net::socket_base::receive_buffer_size(8 << 20), ec);
  socket_.bind(endpoint, ec);
  if (ec) throw boost::system::system_error(ec, "udp bind");
}

void UdpListener::run() { do_receive(); }

void UdpListener::stop() {
  net::post(socket_.get_executor(), [self = shared_from_this()] {
    beast::error_code ec;
    self->socket_.close(ec);
  });
}

void UdpListener::do_receive() {
  socket_.async_receive_from(net::buffer(buffer_), sender_,
                             beast::bind_front_handler(&UdpListener::on_receive, shared_from_this()));
}

void UdpListener::on_receive(beast::error_code ec, std::size_t bytes) {
  if (ec == net::error::operation_aborted) return;
  if (ec) {
    fail(ec, "udp receive");
    return do_receive();
  }
  const auto read_at = std::chrono::steady_clock::now();
  auto parsed = protocol::parse_datagram(std::span<const std::byte>(buffer_.data(), bytes));
  if (!parsed) {
    state_.metrics().drop(drop_reason(parsed.error.code));
    return do_receive();
  }
  auto& batch = *parsed.value;
  if (!state_.phone_token_for({batch.token}, batch.user)) {  // a phone token, and one that may stream for the user
    state_.metrics().drop(DropReason::unauthorized);
    return do_receive();
  }
  auto it = sessions_.find(batch.user);
  if (it == sessions_.end()) {
    auto session = state_.session(batch.user, true);
    if (!session) return do_receive();  // max-users: counted by session()
    it = sessions_.emplace(batch.user, std::move(session)).first;
  }
  // The ack comes from the store's thread: hop onto this socket's strand to send it.
  std::weak_ptr<UdpListener> weak = shared_from_this();
  it->second->ingest({std::move(batch), Transport::udp, read_at, [weak, to = sender_](const protocol::Reply& reply) {
                        auto self = weak.lock();
                        if (!self) return;
                        std::string text = protocol::serialize_reply(reply);
                        net::post(self->socket_.get_executor(), [self, to, text = std::move(text)]() mutable {
                          self->send_reply(to, std::move(text));
                        });
                      }});
  do_receive();
}

void UdpListener::send_reply(const net::ip::udp::endpoint& to, std::string text) {
  constexpr std::size_t kMaxRepliesInFlight = 4096;
  if (!socket_.is_open() || replies_in_flight_ >= kMaxRepliesInFlight) {
    state_.metrics().drop(DropReason::ack_not_sent);
    return;
  }
  ++replies_in_flight_;
  auto datagram = std::make_shared<const std::vector<std::byte>>(protocol::seal_datagram(text));
  socket_.async_send_to(net::buffer(*datagram), to,
                        [self = shared_from_this(), datagram](beast::error_code ec, std::size_t) {
                          --self->replies_in_flight_;
                          if (ec) self->state_.metrics().drop(DropReason::ack_not_sent);
                        });
}

}  // namespace pdr::server

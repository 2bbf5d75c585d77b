#include "server/hyperimu_listener.hpp"

#include "server/app_ingest.hpp"
#include "server/shared_state.hpp"

namespace pdr::server {

namespace {

std::string device_of(const tcp::socket& socket) {
  beast::error_code ec;
  const auto peer = socket.remote_endpoint(ec);
  return protocol::sanitize_id("hyperimu-" + (ec ? std::string("unknown") : peer.address().to_string()));
}

}  // namespace

HyperImuConnection::HyperImuConnection(SharedState& state, tcp::socket&& socket)
    : state_(state),
      stream_(std::move(socket)),
      device_(device_of(stream_.socket())),
      format_(protocol::parse_hyperimu_format(hyperimu_format_for(state.config(), device_))) {
  beast::error_code ec;
  const auto peer = stream_.socket().remote_endpoint(ec);
  user_ = user_for_device(state_.config(), device_);
  app_session_ = "tcp-" + std::to_string(ec ? 0 : peer.port());
  state_.metrics().connections.fetch_add(1, std::memory_order_relaxed);
}

HyperImuConnection::~HyperImuConnection() {
  state_.app_ingest().end_session(device_);
  state_.metrics().connections.fetch_sub(1, std::memory_order_relaxed);
}

void HyperImuConnection::run() {
  // HyperIMU cannot present a token: beyond loopback, only phones listed in device-users.
  beast::error_code ec;
  const bool loopback = stream_.socket().local_endpoint(ec).address().is_loopback();
  if (!loopback && !device_listed(state_.config(), device_)) {
    state_.metrics().drop(DropReason::unauthorized);
    return;
  }
  net::dispatch(stream_.get_executor(), beast::bind_front_handler(&HyperImuConnection::do_read, shared_from_this()));
}

void HyperImuConnection::do_read() {
  stream_.expires_after(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(state_.config().read_timeout_s)));
  stream_.async_read_some(net::buffer(buffer_),
                          beast::bind_front_handler(&HyperImuConnection::on_read, shared_from_this()));
}

void HyperImuConnection::on_read(beast::error_code ec, std::size_t bytes) {
  if (ec) return fail(ec, "hyperimu read");
  readings_.clear();
  std::uint64_t bad = 0;
  const auto overlong_before = lines_.overlong();
  const std::int64_t period_ns = static_cast<std::int64_t>(state_.config().hyperimu_sampling_ms) * 1'000'000;
  std::string chunk_problem;  // of the chunk's first line refused
  lines_.feed(std::string_view(buffer_.data(), bytes), [&](std::string_view line) {
    const auto untimed_ns = static_cast<std::int64_t>(line_count_++) * period_ns;
    if (protocol::parse_hyperimu_line(line, format_, untimed_ns, readings_)) return;
    ++bad;
    if (chunk_problem.empty()) chunk_problem = protocol::hyperimu_line_problem(line, format_);
  });
  const auto overlong = lines_.overlong() - overlong_before;
  if (overlong && chunk_problem.empty()) {
    chunk_problem = "a line longer than " + std::to_string(protocol::LineSplitter::kMaxLineBytes) + " bytes";
  }
  bad += overlong;
  if (bad) {
    state_.devices().refused(device_, user_, Transport::hyperimu, bad, chunk_problem);
    state_.metrics().drop(DropReason::bad_reading, bad);
  }
  if (!readings_.empty() && state_.app_ingest().ingest({Transport::hyperimu, user_, device_, app_session_, readings_,
                                                        std::nullopt, ""}) == AppIngest::Outcome::refused) {
    return;  // max-users: the connection is closed
  }
  do_read();
}

}  // namespace pdr::server

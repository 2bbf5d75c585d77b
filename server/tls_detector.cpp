#include "server/tls_detector.hpp"

#include "server/clock.hpp"
#include "server/config.hpp"
#include "server/http_session.hpp"
#include "server/shared_state.hpp"

namespace pdr::server {

std::shared_ptr<net::ssl::context> load_tls_context(const std::string& certificate_file, const std::string& key_file) {
  // TLS 1.2 and 1.3 only: what current phones and browsers speak.
  auto context = std::make_shared<net::ssl::context>(net::ssl::context::tls_server);
  context->set_options(net::ssl::context::default_workarounds | net::ssl::context::no_sslv2 |
                       net::ssl::context::no_sslv3 | net::ssl::context::no_tlsv1 | net::ssl::context::no_tlsv1_1 |
                       net::ssl::context::single_dh_use);
  beast::error_code ec;
  context->use_certificate_chain_file(certificate_file, ec);
  if (ec) throw ConfigError("tls-certificate " + certificate_file + ": " + ec.message());
  context->use_private_key_file(key_file, net::ssl::context::pem, ec);
  // OpenSSL checks the key against the certificate: "key values mismatch" when it is another's.
  if (ec) throw ConfigError("tls-key " + key_file + ": " + ec.message());
  return context;
}

TlsDetector::TlsDetector(SharedState& state, tcp::socket&& socket, std::shared_ptr<net::ssl::context> context)
    : state_(state), stream_(std::move(socket)), context_(std::move(context)) {}

void TlsDetector::run() {
  net::dispatch(stream_.get_executor(), [self = shared_from_this()] {
    self->stream_.expires_after(seconds(self->state_.config().read_timeout_s));
    beast::async_detect_ssl(self->stream_, self->buffer_,
                            beast::bind_front_handler(&TlsDetector::on_detect, self->shared_from_this()));
  });
}

void TlsDetector::on_detect(beast::error_code ec, bool tls) {
  if (ec) return fail(ec, "tls detect");
  if (!tls) return std::make_shared<HttpSession>(state_, HttpStream(std::move(stream_)), std::move(buffer_))->run();
  tls_.emplace(std::move(stream_), *context_);
  tls_->async_handshake(net::ssl::stream_base::server, buffer_.data(),
                        beast::bind_front_handler(&TlsDetector::on_handshake, shared_from_this()));
}

void TlsDetector::on_handshake(beast::error_code ec, std::size_t used) {
  if (ec) {
    // A client that does not trust the certificate ends here: worth a line in the log.
    state_.metrics().drop(DropReason::tls_handshake);
    return fail(ec, "tls handshake");
  }
  buffer_.consume(used);
  std::make_shared<HttpSession>(state_, HttpStream(std::in_place_type<TlsStream>, std::move(*tls_)), std::move(buffer_))
      ->run();
}

}  // namespace pdr::server

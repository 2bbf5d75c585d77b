#pragma once
// TLS on the HTTP port: a connection whose first bytes are a TLS ClientHello gets the
// handshake, then an HttpSession over TLS (HTTPS, WSS); any other connection is plain HTTP.
// Apps that cannot trust a self-signed certificate keep working over plain HTTP.

#include <memory>
#include <optional>
#include <string>

#include "server/net.hpp"

namespace boost::asio::ssl {
class context;
}

namespace pdr::server {

class SharedState;

/// The server's TLS context from PEM files: the certificate chain and its unencrypted private
/// key. Throws ConfigError naming the file that cannot be used, and why.
std::shared_ptr<net::ssl::context> load_tls_context(const std::string& certificate_file, const std::string& key_file);

class TlsDetector : public std::enable_shared_from_this<TlsDetector> {
 public:
  TlsDetector(SharedState& state, tcp::socket&& socket, std::shared_ptr<net::ssl::context> context);
  void run();

 private:
  void on_detect(beast::error_code ec, bool tls);
  void on_handshake(beast::error_code ec, std::size_t used);

  SharedState& state_;
  beast::tcp_stream stream_;
  std::shared_ptr<net::ssl::context> context_;
  std::optional<TlsStream> tls_;
  beast::flat_buffer buffer_;
};

}  // namespace pdr::server

// The real pdrd with tls-certificate and tls-key: HTTPS and WSS on its one port beside plain
// HTTP and WS, with a self-signed certificate the test makes (Debian's openssl) and that its
// clients trust; a client that does not trust it is refused and counted, and pdrd goes on.
#include <gtest/gtest.h>

#include <boost/asio/ssl/host_name_verification.hpp>
#include <nlohmann/json.hpp>

#include "server/net.hpp"
#include "tests/support/daemon_fixture.hpp"
#include "tests/support/run_binary.hpp"

using namespace std::chrono_literals;
using namespace pdr::test;
namespace net = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using pdr::server::TlsStream;

namespace {

struct Certificate {
  std::string certificate, key;
};

// A self-signed certificate for 127.0.0.1, valid for two days.
Certificate make_certificate(const std::filesystem::path& dir) {
  const Certificate files{(dir / "cert.pem").string(), (dir / "key.pem").string()};
  const auto run = run_binary("openssl",
                              "req -x509 -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes -days 2 "
                              "-subj /CN=pdrd-test -addext subjectAltName=IP:127.0.0.1 -keyout " +
                                  files.key + " -out " + files.certificate);
  if (run.exit_code != 0) throw std::runtime_error("openssl req failed: " + run.out);
  return files;
}

std::vector<std::string> tls_flags(const Certificate& c) {
  return {"--tls-certificate=" + c.certificate, "--tls-key=" + c.key};
}

// A client context that trusts `ca_file` only (empty: nothing).
std::unique_ptr<net::ssl::context> client_context(const std::string& ca_file) {
  auto context = std::make_unique<net::ssl::context>(net::ssl::context::tls_client);
  if (!ca_file.empty()) context->load_verify_file(ca_file);
  context->set_verify_mode(net::ssl::verify_peer);
  return context;
}

// Connects to pdrd and completes the TLS handshake, checking that the certificate is
// 127.0.0.1's; throws boost::system::system_error.
void connect(TlsStream& stream, std::uint16_t port) {
  beast::get_lowest_layer(stream).connect(net::ip::tcp::endpoint(net::ip::make_address(kHost), port));
  stream.set_verify_callback(net::ssl::host_name_verification(kHost));
  stream.handshake(net::ssl::stream_base::client);
}

http::response<http::string_body> https_get(std::uint16_t port, const std::string& ca_file, const std::string& target) {
  net::io_context io;
  auto context = client_context(ca_file);
  TlsStream stream(io, *context);
  connect(stream, port);
  http::request<http::string_body> req(http::verb::get, target, 11);
  req.set(http::field::host, kHost);
  req.set(http::field::authorization, std::string("Bearer ") + kDashboardToken);
  http::write(stream, req);
  beast::flat_buffer buffer;
  http::response<http::string_body> res;
  http::read(stream, buffer, res);
  return res;
}

}  // namespace

TEST(ServerTlsTest, HttpsWssAndPlainHttpShareThePort) {
  const auto dir = fresh_dir("pdrd-tls");
  const auto certificate = make_certificate(dir);
  Daemon daemon(dir, tls_flags(certificate));

  const auto health = https_get(daemon.http_port, certificate.certificate, "/healthz");
  EXPECT_EQ(health.result_int(), 200);
  EXPECT_EQ(health[http::field::server], "pdrd");

  // A dashboard subscribes over WSS, a phone streams over WSS: acks, then positions.
  net::io_context io;
  auto context = client_context(certificate.certificate);
  websocket::stream<TlsStream> dashboard(io, *context), phone(io, *context);
  connect(dashboard.next_layer(), daemon.http_port);
  dashboard.handshake(kHost, std::string("/v1/subscribe?token=") + kDashboardToken);
  connect(phone.next_layer(), daemon.http_port);
  phone.handshake(kHost, std::string("/v1/ingest?token=") + kPhoneToken);
  beast::flat_buffer buffer;
  for (const auto& batch : make_batches("tess", walk(20))) {
    phone.write(net::buffer(pdr::protocol::serialize_batch(batch)));
    phone.read(buffer);
    const auto reply = pdr::protocol::parse_reply(beast::buffers_to_string(buffer.data()));
    buffer.consume(buffer.size());
    ASSERT_TRUE(reply && reply.value->ack) << "batch " << batch.seq << " not acknowledged";
    EXPECT_EQ(reply.value->ack->seq, batch.seq);
  }
  bool position = false;
  while (!position) {
    dashboard.read(buffer);
    const auto event = nlohmann::json::parse(beast::buffers_to_string(buffer.data()));
    buffer.consume(buffer.size());
    position = event.at("type") == "position" && event.at("user") == "tess";
  }
  phone.close(websocket::close_code::normal);
  dashboard.close(websocket::close_code::normal);

  // Plain HTTP on the same port, and the track that came over WSS.
  EXPECT_EQ(daemon.get("/healthz").status, 200);
  EXPECT_FALSE(stored_track(daemon, "tess").empty());
}

TEST(ServerTlsTest, AClientThatDoesNotTrustTheCertificateIsRefusedAndCounted) {
  const auto dir = fresh_dir("pdrd-tls-untrusted");
  Daemon daemon(dir, tls_flags(make_certificate(dir)));
  EXPECT_THROW(https_get(daemon.http_port, "", "/healthz"), boost::system::system_error);
  // The refusal is the client's; pdrd sees the handshake fail, counts it and goes on.
  for (int i = 0; i < 100 && metric(daemon, "pdrd_drops_total{reason=\"tls_handshake\"}") == 0; ++i) {
    std::this_thread::sleep_for(20ms);
  }
  EXPECT_EQ(metric(daemon, "pdrd_drops_total{reason=\"tls_handshake\"}"), 1u);
  EXPECT_EQ(daemon.get("/healthz").status, 200);
}

TEST(ServerTlsTest, AMissingOrMismatchedKeyStopsPdrdAtStartNamingTheFile) {
  const auto dir = fresh_dir("pdrd-tls-bad");
  const auto first = make_certificate(dir);
  std::filesystem::create_directories(dir / "other");
  const auto second = make_certificate(dir / "other");
  const std::string pdrd = PDRD_BINARY;
  const std::string common = " --port=0 --udp-port=0 --data-dir=" + (dir / "db").string();

  const auto missing = run_binary(
      pdrd, "--tls-certificate=" + first.certificate + " --tls-key=" + (dir / "no-such-key.pem").string() + common);
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.out.find("tls-key " + (dir / "no-such-key.pem").string()), std::string::npos) << missing.out;

  const auto mismatched =
      run_binary(pdrd, "--tls-certificate=" + first.certificate + " --tls-key=" + second.key + common);
  EXPECT_EQ(mismatched.exit_code, 2);
  EXPECT_NE(mismatched.out.find("tls-key " + second.key + ": key values mismatch"), std::string::npos)
      << mismatched.out;

  const auto half = run_binary(pdrd, "--tls-certificate=" + first.certificate + common);
  EXPECT_EQ(half.exit_code, 2);
  EXPECT_NE(half.out.find("set both, or neither"), std::string::npos) << half.out;
}

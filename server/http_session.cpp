#include "server/http_session.hpp"

#include <algorithm>

#include "protocol/sensor_logger.hpp"
#include "server/clock.hpp"
#include "server/dashboard_connection.hpp"
#include "server/phone_connection.hpp"
#include "server/rest_api.hpp"
#include "server/rest_sites.hpp"
#include "server/sensor_logger_endpoint.hpp"
#include "server/shared_state.hpp"
#include "server/static_files.hpp"

namespace pdr::server {

HttpSession::HttpSession(SharedState& state, HttpStream&& stream, beast::flat_buffer&& buffer)
    : state_(state), stream_(std::move(stream)), buffer_(std::move(buffer)) {
  state_.metrics().connections.fetch_add(1, std::memory_order_relaxed);
}

HttpSession::~HttpSession() { state_.metrics().connections.fetch_sub(1, std::memory_order_relaxed); }

void HttpSession::run() {
  net::dispatch(tcp_layer(stream_).get_executor(),
                beast::bind_front_handler(&HttpSession::do_read, shared_from_this()));
}

void HttpSession::do_read() {
  // A fresh parser per request: its body limit and header limit apply to each one.
  parser_.emplace();
  // Beast checks a Content-Length against the limit as the header completes: the largest
  // limit here, the one of the request's path in on_header.
  parser_->body_limit(std::max<std::uint64_t>(
      {state_.config().http_body_limit_bytes, protocol::kMaxSensorLoggerBodyBytes, kMaxSiteBodyBytes}));
  parser_->header_limit(16 * 1024);
  tcp_layer(stream_).expires_after(seconds(state_.config().read_timeout_s));
  std::visit(
      [this](auto& s) {
        http::async_read_header(s, buffer_, *parser_,
                                beast::bind_front_handler(&HttpSession::on_header, shared_from_this()));
      },
      stream_);
}

void HttpSession::on_header(beast::error_code ec, std::size_t bytes) {
  if (ec) return on_read(ec, bytes);
  // Sensor Logger's pushes and sites are larger than REST bodies: their own limits, known by the path.
  const std::string target(parser_->get().target());
  const std::string path = target.substr(0, target.find('?'));
  const std::uint64_t limit = path == kSensorLoggerPath        ? protocol::kMaxSensorLoggerBodyBytes
                              : path.rfind(kSitesPath, 0) == 0 ? kMaxSiteBodyBytes
                                                               : state_.config().http_body_limit_bytes;
  if (parser_->content_length().value_or(0) > limit) return on_read(http::error::body_limit, bytes);
  parser_->body_limit(limit);  // what is left of a chunked body
  std::visit(
      [this](auto& s) {
        http::async_read(s, buffer_, *parser_, beast::bind_front_handler(&HttpSession::on_read, shared_from_this()));
      },
      stream_);
}

void HttpSession::on_read(beast::error_code ec, std::size_t) {
  if (ec == http::error::end_of_stream) return do_close();
  if (ec == http::error::body_limit || ec == http::error::header_limit) {
    state_.metrics().drop(DropReason::too_large);
    const bool header = ec == http::error::header_limit;
    response_ = std::make_shared<http::response<http::string_body>>(
        header ? http::status::request_header_fields_too_large : http::status::payload_too_large, 11);
    response_->set(http::field::content_type, "application/json");
    response_->body() = header ? R"({"error":"too_large","detail":"request header fields larger than 16 KiB"})"
                               : R"({"error":"too_large","detail":"request body larger than the configured limit"})";
    response_->prepare_payload();
    return write(false);
  }
  if (ec) return fail(ec, "http read");

  if (websocket::is_upgrade(parser_->get())) return upgrade();

  auto& req = parser_->get();
  const std::string target(req.target());
  if (const auto* file = find_static_file(target.substr(0, target.find('?')))) {
    response_ = static_response(req, *file);
    return write(response_->keep_alive());
  }
  const unsigned version = req.version();
  const bool keep_alive = req.keep_alive(), head = req.method() == http::verb::head;
  HttpRequest request{std::string(req.method_string()), std::string(req.target()), req.body(),
                      std::string(req[http::field::authorization]),
                      [self = shared_from_this(), version, keep_alive, head](HttpResponse later) {
                        net::post(tcp_layer(self->stream_).get_executor(),
                                  [self, later = std::move(later), version, keep_alive, head]() mutable {
                                    self->respond(std::move(later), version, keep_alive, head);
                                  });
                      }};
  const bool push = request.target.substr(0, request.target.find('?')) == kSensorLoggerPath;
  HttpResponse answer = push ? handle_sensor_logger_push(state_, request) : handle_request(state_, request);
  if (answer.status == kAnsweredLater) return;  // the read resumes after that answer is written
  if (!push && answer.status == 400) state_.metrics().drop(DropReason::bad_request);  // pushes count their own
  respond(std::move(answer), version, keep_alive, head);
}

void HttpSession::respond(HttpResponse answer, unsigned version, bool keep_alive, bool head) {
  response_ = std::make_shared<http::response<http::string_body>>(static_cast<http::status>(answer.status), version);
  response_->set(http::field::server, "pdrd");
  response_->set(http::field::content_type, answer.content_type);
  for (const auto& [name, value] : answer.headers) response_->set(name, value);
  response_->keep_alive(keep_alive);
  response_->body() = std::move(answer.body);
  response_->prepare_payload();
  if (head) response_->body().clear();  // Content-Length stays the GET's (RFC 9110 9.3.2)
  write(response_->keep_alive());
}

void HttpSession::write(bool keep_alive) {
  std::visit(
      [this, keep_alive](auto& s) {
        http::async_write(s, *response_,
                          beast::bind_front_handler(&HttpSession::on_write, shared_from_this(), keep_alive));
      },
      stream_);
}

void HttpSession::upgrade() {
  auto req = parser_->release();
  const std::string target(req.target());
  const std::string path = target.substr(0, target.find('?'));
  const auto tokens = request_tokens(std::string(req[http::field::authorization]), target);
  const bool phone = path == "/v1/ingest";
  if (!phone && path != "/v1/subscribe") {
    return respond(json_error(404, "not_found", "WebSocket endpoints: /v1/ingest, /v1/subscribe"), req.version(), false,
                   false);
  }
  if (!state_.authorized(phone ? Role::phone : Role::dashboard, tokens)) {
    // Refuse before the handshake: an HTTP error the client can read.
    state_.metrics().drop(DropReason::unauthorized);
    return respond(refuse_credentials(state_, tokens, phone ? "phone token required" : "dashboard token required"),
                   req.version(), false, false);
  }
  tcp_layer(stream_).expires_never();  // the websocket stream sets its own timeouts
  std::shared_ptr<WebSocketConnection> connection;
  if (phone) {
    connection = std::make_shared<PhoneConnection>(state_, std::move(stream_), tokens);
  } else {
    connection = std::make_shared<DashboardConnection>(state_, std::move(stream_), target);
  }
  connection->run(std::move(req));
}

void HttpSession::on_write(bool keep_alive, beast::error_code ec, std::size_t) {
  if (ec) return fail(ec, "http write");
  response_.reset();
  if (!keep_alive) return do_close();
  do_read();
}

void HttpSession::do_close() {
  tcp_layer(stream_).expires_after(kLingerTime);
  if (auto* tls = std::get_if<TlsStream>(&stream_)) {
    // TLS ends with close_notify both ways; the peer's answer bounds the wait as the drain does.
    return tls->async_shutdown([self = shared_from_this()](beast::error_code) {});
  }
  beast::error_code ec;
  tcp_layer(stream_).socket().shutdown(tcp::socket::shutdown_send, ec);
  // Lingering close: a peer still sending a body we refused (413) would get a reset that
  // can destroy our answer in its receive buffer. Read and discard until it closes, for a
  // bounded time.
  drain();
}

void HttpSession::drain() {
  tcp_layer(stream_).async_read_some(net::buffer(drain_buffer_),
                                     [self = shared_from_this()](beast::error_code ec, std::size_t) {
                                       if (!ec) self->drain();
                                     });
}

}  // namespace pdr::server

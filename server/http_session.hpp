#pragma once
// One HTTP connection, plain or TLS: reads requests (with a timeout and a body limit), answers them with
// handle_request (Sensor Logger's pushes: handle_sensor_logger_push), and hands WebSocket
// upgrades on /v1/ingest and /v1/subscribe over.

#include <array>
#include <chrono>
#include <memory>
#include <optional>

#include "server/net.hpp"
#include "server/rest_api.hpp"

namespace pdr::server {

class SharedState;

class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  /// `buffer`: what was read of the connection before (TlsDetector's look at its first bytes).
  HttpSession(SharedState& state, HttpStream&& stream, beast::flat_buffer&& buffer = {});
  ~HttpSession();
  void run();

 private:
  void do_read();
  void on_header(beast::error_code ec, std::size_t bytes);
  void on_read(beast::error_code ec, std::size_t bytes);
  void upgrade();
  // Writes `answer` (fields, then the body unless `head`), then reads the next request or closes.
  void respond(HttpResponse answer, unsigned version, bool keep_alive, bool head);
  void write(bool keep_alive);  // response_
  void on_write(bool keep_alive, beast::error_code ec, std::size_t bytes);
  void do_close();
  void drain();

  SharedState& state_;
  HttpStream stream_;
  beast::flat_buffer buffer_;
  static constexpr std::chrono::seconds kLingerTime{2};
  std::array<char, 4096> drain_buffer_;  // what a closing peer still sends, discarded
  std::optional<http::request_parser<http::string_body>> parser_;
  std::shared_ptr<http::response<http::string_body>> response_;  // the one write in flight
};

}  // namespace pdr::server

#include "server/static_files.hpp"

#include <array>
#include <utility>

namespace pdr::server {

namespace {

constexpr std::string_view kPrefix = "/dashboard/";

// Beast 1.74 speaks boost::string_view.
beast::string_view view(std::string_view s) { return {s.data(), s.size()}; }

}  // namespace

const EmbeddedFile* find_static_file(std::string_view path) {
  std::string_view name;
  if (path == "/" || path == "/dashboard" || path == kPrefix) {
    name = "index.html";
  } else if (path.starts_with(kPrefix)) {
    name = path.substr(kPrefix.size());
  } else {
    return nullptr;
  }
  for (const auto& file : embedded_files()) {
    if (file.name == name) return &file;
  }
  return nullptr;
}

std::string_view content_type_of(std::string_view name) {
  static constexpr std::array<std::pair<std::string_view, std::string_view>, 5> types{{
      {".html", "text/html; charset=utf-8"},
      {".js", "text/javascript; charset=utf-8"},
      {".css", "text/css; charset=utf-8"},
      {".svg", "image/svg+xml"},
      {".png", "image/png"},
  }};
  for (const auto& [extension, type] : types) {
    if (name.ends_with(extension)) return type;
  }
  return "application/octet-stream";
}

std::shared_ptr<http::response<http::string_body>> static_response(const http::request<http::string_body>& req,
                                                                   const EmbeddedFile& file) {
  auto res = std::make_shared<http::response<http::string_body>>(http::status::ok, req.version());
  res->set(http::field::server, "pdrd");
  res->keep_alive(req.keep_alive());
  const bool head = req.method() == http::verb::head;
  if (req.method() != http::verb::get && !head) {
    res->result(http::status::method_not_allowed);
    res->set(http::field::allow, "GET, HEAD");
    res->set(http::field::content_type, "application/json");
    res->body() = R"({"error":"method_not_allowed","detail":"GET only"})";
    res->prepare_payload();
    return res;
  }
  res->set(http::field::etag, view(file.etag));
  res->set(http::field::cache_control, "no-cache");
  res->set("X-Content-Type-Options", "nosniff");
  // The page's token is in its URL: never send it on as a referrer.
  res->set("Referrer-Policy", "no-referrer");
  res->set("Content-Security-Policy",
           "default-src 'self'; connect-src 'self'; img-src 'self' data:; frame-ancestors 'none'");
  if (req[http::field::if_none_match] == view(file.etag)) {
    res->result(http::status::not_modified);
    return res;
  }
  res->set(http::field::content_type, view(content_type_of(file.name)));
  if (head) {
    res->content_length(file.body.size());
  } else {
    res->body() = std::string(file.body);
    res->prepare_payload();
  }
  return res;
}

}  // namespace pdr::server

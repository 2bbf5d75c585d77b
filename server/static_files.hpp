#pragma once
// The web dashboard (clients/dashboard/), compiled into pdrd: cmake/embed_files.cmake turns
// the files into a generated source at build time, so an installed pdrd serves it with no
// path to configure. Served at / and /dashboard/; no token is needed for the page itself
// (it holds no data: it asks for the token, then calls the REST API and /v1/subscribe).

#include <memory>
#include <span>
#include <string_view>

#include "server/net.hpp"

namespace pdr::server {

struct EmbeddedFile {
  std::string_view name;  // "index.html"
  std::string_view body;
  std::string_view etag;  // quoted, from the content's SHA-256
};

/// Every embedded file, by name (generated: generated/dashboard_files.cpp in the build folder).
std::span<const EmbeddedFile> embedded_files();

/// The file served at `path` (no query): "/", "/dashboard" and "/dashboard/" are
/// index.html, "/dashboard/NAME" is NAME; nullptr for any other path.
const EmbeddedFile* find_static_file(std::string_view path);

/// "text/html; charset=utf-8" etc., from the name's extension.
std::string_view content_type_of(std::string_view name);

/// The answer to `req` for `file`: 200 (GET, HEAD) or 304 when If-None-Match has its ETag;
/// 405 for other methods. Revalidated on every load (no-cache + ETag) so that a new pdrd's
/// dashboard shows at once, with a strict Content-Security-Policy (same origin only).
std::shared_ptr<http::response<http::string_body>> static_response(const http::request<http::string_body>& req,
                                                                   const EmbeddedFile& file);

}  // namespace pdr::server

// The dashboard's files as pdrd serves them (server/static_files): routes, content types,
// revalidation, and that the page needs nothing from outside the daemon.
#include "server/static_files.hpp"

#include <gtest/gtest.h>

#include <regex>
#include <set>

namespace {

using pdr::server::find_static_file;
namespace beast = pdr::server::beast;
namespace http = pdr::server::http;

// Beast 1.74 speaks boost::string_view.
beast::string_view bv(std::string_view s) { return {s.data(), s.size()}; }

http::request<http::string_body> request(http::verb method, std::string_view target) {
  return {method, bv(target), 11};
}

TEST(StaticFilesTest, ServesTheDashboardAtRootAndUnderDashboard) {
  const auto* index = find_static_file("/");
  ASSERT_NE(index, nullptr);
  EXPECT_EQ(index->name, "index.html");
  EXPECT_EQ(find_static_file("/dashboard"), index);
  EXPECT_EQ(find_static_file("/dashboard/"), index);
  for (const char* name : {"app.js", "style.css", "index.html", "favicon.svg"}) {
    const auto* file = find_static_file(std::string("/dashboard/") + name);
    ASSERT_NE(file, nullptr) << name;
    EXPECT_EQ(file->name, name);
    EXPECT_FALSE(file->body.empty()) << name;
  }
  for (const char* path : {"/dashboard/missing.js", "/dashboard/../CMakeLists.txt", "/dashboard//app.js", "/app.js",
                           "/v1/sessions", "/index.html", ""}) {
    EXPECT_EQ(find_static_file(path), nullptr) << path;
  }
}

TEST(StaticFilesTest, ContentTypesComeFromTheExtension) {
  EXPECT_EQ(pdr::server::content_type_of("index.html"), "text/html; charset=utf-8");
  EXPECT_EQ(pdr::server::content_type_of("app.js"), "text/javascript; charset=utf-8");
  EXPECT_EQ(pdr::server::content_type_of("style.css"), "text/css; charset=utf-8");
  EXPECT_EQ(pdr::server::content_type_of("favicon.svg"), "image/svg+xml");
  EXPECT_EQ(pdr::server::content_type_of("notes"), "application/octet-stream");
}

// Everything the page loads is embedded: no CDN, no other origin.
TEST(StaticFilesTest, ThePageReferencesOnlyEmbeddedFiles) {
  const auto* index = find_static_file("/");
  ASSERT_NE(index, nullptr);
  const std::string html(index->body);
  const std::regex ref_re("(?:src|href)=\"([^\"]*)\"");
  std::size_t refs = 0;
  for (auto it = std::sregex_iterator(html.begin(), html.end(), ref_re); it != std::sregex_iterator(); ++it) {
    EXPECT_NE(find_static_file((*it)[1].str()), nullptr) << (*it)[1];
    ++refs;
  }
  EXPECT_GE(refs, 3u);  // script, stylesheet, icon
  for (const auto& file : pdr::server::embedded_files()) {
    const std::string body(file.body);
    EXPECT_EQ(body.find("https://"), std::string::npos) << file.name;
    EXPECT_EQ(body.find("//cdn"), std::string::npos) << file.name;
  }
}

TEST(StaticFilesTest, AnswersGetHeadAndRevalidation) {
  const auto& file = *find_static_file("/dashboard/app.js");
  const auto get = pdr::server::static_response(request(http::verb::get, "/dashboard/app.js"), file);
  EXPECT_EQ(get->result(), http::status::ok);
  EXPECT_EQ(get->body(), file.body);
  EXPECT_EQ((*get)[http::field::content_type], "text/javascript; charset=utf-8");
  EXPECT_EQ((*get)[http::field::cache_control], "no-cache");
  EXPECT_EQ((*get)[http::field::etag], bv(file.etag));
  EXPECT_EQ((*get)[http::field::content_length], std::to_string(file.body.size()));
  EXPECT_NE((*get)["Content-Security-Policy"].find("default-src 'self'"), std::string::npos);

  auto conditional = request(http::verb::get, "/dashboard/app.js");
  conditional.set(http::field::if_none_match, bv(file.etag));
  const auto not_modified = pdr::server::static_response(conditional, file);
  EXPECT_EQ(not_modified->result(), http::status::not_modified);
  EXPECT_TRUE(not_modified->body().empty());
  conditional.set(http::field::if_none_match, "\"stale-etag\"");
  EXPECT_EQ(pdr::server::static_response(conditional, file)->result(), http::status::ok);

  const auto head = pdr::server::static_response(request(http::verb::head, "/dashboard/app.js"), file);
  EXPECT_EQ(head->result(), http::status::ok);
  EXPECT_TRUE(head->body().empty());
  EXPECT_EQ((*head)[http::field::content_length], std::to_string(file.body.size()));

  const auto post = pdr::server::static_response(request(http::verb::post, "/"), file);
  EXPECT_EQ(post->result(), http::status::method_not_allowed);
  EXPECT_EQ((*post)[http::field::allow], "GET, HEAD");
}

TEST(StaticFilesTest, EveryFileHasADistinctQuotedEtag) {
  std::set<std::string_view> etags;
  for (const auto& file : pdr::server::embedded_files()) {
    EXPECT_TRUE(file.etag.size() > 2 && file.etag.front() == '"' && file.etag.back() == '"') << file.name;
    etags.insert(file.etag);
  }
  EXPECT_EQ(etags.size(), pdr::server::embedded_files().size());
}

}  // namespace

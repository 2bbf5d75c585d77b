#pragma once
// The sites pdrd knows (core/site.hpp), by id: loaded from the store and pdrd.conf's site files
// at start, changed over PUT/DELETE /v1/sites/{id}. Any thread; a session keeps the
// shared_ptr it looked up, so a site replaced meanwhile is freed when the last user lets go.

#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "core/site.hpp"
#include "server/config.hpp"
#include "server/store.hpp"

namespace pdr::server {

struct RegisteredSite {
  std::string id;
  Site site;
  std::string json;  // protocol::SiteDocument's, as stored and served
};

class SiteRegistry {
 public:
  /// The store's sites, then config.sites' files over them (stored too). Throws ConfigError
  /// naming a file that cannot be read or is not a site; a stored site that no longer parses
  /// is logged and skipped.
  SiteRegistry(Store& store, const Config& config);

  std::shared_ptr<const RegisteredSite> find(const std::string& id) const;
  std::vector<std::shared_ptr<const RegisteredSite>> all() const;
  /// Parses `text` (protocol/site_json.hpp; plans inline), stores and registers it; throws
  /// protocol::FormatError for a document that is not a site, StoreError when it cannot be stored.
  std::shared_ptr<const RegisteredSite> put(const std::string& id, const std::string& text);
  /// false when there was no such site.
  bool remove(const std::string& id);

 private:
  Store& store_;
  mutable std::mutex mutex_;
  std::map<std::string, std::shared_ptr<const RegisteredSite>> sites_;
};

}  // namespace pdr::server

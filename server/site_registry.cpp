#include "server/site_registry.hpp"

#include <spdlog/spdlog.h>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "protocol/recording_formats.hpp"
#include "protocol/site_json.hpp"

namespace pdr::server {

namespace {

std::string read_text(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw ConfigError("sites: cannot read " + file.string());
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::shared_ptr<const RegisteredSite> registered(const std::string& id, protocol::SiteDocument doc) {
  return std::make_shared<const RegisteredSite>(RegisteredSite{id, std::move(doc.site), doc.json.dump()});
}

}  // namespace

SiteRegistry::SiteRegistry(Store& store, const Config& config) : store_(store) {
  for (const auto& [id, json] : store_.sites()) {
    try {
      sites_[id] = registered(id, protocol::parse_site(json, "stored site " + id, {}));
    } catch (const protocol::FormatError& e) {
      spdlog::error("site {} in the store is skipped: {}", id, e.what());
    }
  }
  for (const auto& entry : config.sites) {
    const auto eq = entry.find('=');
    const std::string id = entry.substr(0, eq);
    const std::filesystem::path file = entry.substr(eq + 1);
    // A plan_file is beside the site file.
    const auto read_plan = [&](const std::string& name) { return read_text(file.parent_path() / name); };
    try {
      auto site = registered(id, protocol::parse_site(read_text(file), file.string(), read_plan));
      store_.put_site(id, site->json);
      sites_[id] = std::move(site);
    } catch (const protocol::FormatError& e) {
      throw ConfigError(std::string("sites: ") + e.what());
    }
  }
  if (!config.default_site.empty() && !sites_.count(config.default_site)) {
    spdlog::warn("default-site {} is not a known site (yet): users are placed once it is PUT", config.default_site);
  }
}

std::shared_ptr<const RegisteredSite> SiteRegistry::find(const std::string& id) const {
  std::lock_guard lock(mutex_);
  const auto it = sites_.find(id);
  return it == sites_.end() ? nullptr : it->second;
}

std::vector<std::shared_ptr<const RegisteredSite>> SiteRegistry::all() const {
  std::lock_guard lock(mutex_);
  std::vector<std::shared_ptr<const RegisteredSite>> out;
  for (const auto& [id, site] : sites_) out.push_back(site);
  return out;
}

std::shared_ptr<const RegisteredSite> SiteRegistry::put(const std::string& id, const std::string& text) {
  auto site = registered(id, protocol::parse_site(text, "site " + id, {}));
  store_.put_site(id, site->json);
  std::lock_guard lock(mutex_);
  sites_[id] = site;
  return site;
}

bool SiteRegistry::remove(const std::string& id) {
  const bool stored = store_.delete_site(id);
  std::lock_guard lock(mutex_);
  return sites_.erase(id) > 0 || stored;
}

}  // namespace pdr::server

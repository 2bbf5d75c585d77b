#include "server/shared_state.hpp"

#include "server/app_ingest.hpp"

#include <algorithm>
#include <fstream>
#include <sstream>

namespace pdr::server {

namespace {

// Throws ConfigError naming the file when the model cannot be read or parsed.
PipelineSettings load_pipeline_settings(const Config& config) {
  PipelineSettings settings;
  settings.floors.floor_height_m = config.floor_height_m;
  settings.fixes.take_inconsistent = config.take_inconsistent_fixes;
  if (config.mode_model.empty()) return settings;
  std::ifstream in(config.mode_model, std::ios::binary);
  if (!in) throw ConfigError("mode-model: cannot read '" + config.mode_model + "'");
  std::ostringstream text;
  text << in.rdbuf();
  try {
    settings.mode_model = std::make_shared<const ModeModel>(parse_mode_model(text.str()));
  } catch (const ModeModelError& e) {
    throw ConfigError("mode-model: " + config.mode_model + ": " + e.what());
  }
  return settings;
}

}  // namespace

SharedState::SharedState(Config config, Store& store, IoContexts& io)
    : config_(std::move(config)),
      pipeline_settings_(load_pipeline_settings(config_)),
      store_(store),
      io_(io),
      sites_(store, config_),
      app_ingest_(std::make_unique<AppIngest>(*this)) {}

SharedState::~SharedState() = default;

std::shared_ptr<UserSession> SharedState::session(const std::string& user, bool create, boost::asio::io_context* home) {
  std::lock_guard lock(sessions_mutex_);
  if (auto it = sessions_.find(user); it != sessions_.end()) return it->second;
  if (!create) return nullptr;
  if (sessions_.size() >= config_.max_known_users) {
    metrics_.drop(DropReason::too_many_users);
    return nullptr;
  }
  auto s = std::make_shared<UserSession>(*this, user, home ? *home : io_.next());
  sessions_.emplace(user, s);
  metrics_.users_known.fetch_add(1, std::memory_order_relaxed);
  return s;
}

std::vector<std::shared_ptr<UserSession>> SharedState::sessions() {
  std::lock_guard lock(sessions_mutex_);
  std::vector<std::shared_ptr<UserSession>> out;
  out.reserve(sessions_.size());
  for (const auto& [user, s] : sessions_) out.push_back(s);
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a->user() < b->user(); });
  return out;
}

std::optional<std::string> SharedState::admit_live(bool force, const std::string& token) {
  std::lock_guard lock(live_mutex_);
  auto& live = metrics_.sessions_live;
  const auto it = live_by_token_.find(token);
  const std::size_t of_token = it == live_by_token_.end() ? 0 : it->second;
  const std::size_t per_token = config_.max_users_per_token ? config_.max_users_per_token : config_.max_users;
  std::optional<std::string> refusal;
  if (live.load(std::memory_order_relaxed) >= static_cast<std::int64_t>(config_.max_users)) {
    refusal = "max-users users are streaming; try again later";
  } else if (of_token >= per_token) {
    refusal = "max-users-per-token users are streaming with this token; try again later";
  }
  if (refusal && !force) {
    metrics_.drop(DropReason::too_many_users);
    return refusal;
  }
  ++live_by_token_[token];
  live.fetch_add(1, std::memory_order_relaxed);
  return std::nullopt;
}

void SharedState::release_live(const std::string& token) {
  std::lock_guard lock(live_mutex_);
  if (const auto it = live_by_token_.find(token); it != live_by_token_.end() && --it->second == 0) {
    live_by_token_.erase(it);
  }
  metrics_.sessions_live.fetch_sub(1, std::memory_order_relaxed);
}

void SharedState::subscribe(const std::shared_ptr<Subscriber>& subscriber) {
  auto current = subscribers_.load();
  for (;;) {
    auto next = std::make_shared<SubscriberList>();
    for (const auto& w : *current) {
      if (!w.expired()) next->push_back(w);
    }
    next->push_back(subscriber);
    if (subscribers_.compare_exchange_weak(current, std::shared_ptr<const SubscriberList>(std::move(next)))) break;
  }
  metrics_.subscribers.fetch_add(1, std::memory_order_relaxed);
}

void SharedState::unsubscribe(const Subscriber* subscriber) {
  auto current = subscribers_.load();
  for (;;) {
    auto next = std::make_shared<SubscriberList>();
    for (const auto& w : *current) {
      auto s = w.lock();
      if (s && s.get() != subscriber) next->push_back(w);
    }
    if (subscribers_.compare_exchange_weak(current, std::shared_ptr<const SubscriberList>(std::move(next)))) break;
  }
  metrics_.subscribers.fetch_sub(1, std::memory_order_relaxed);
}

void SharedState::publish(const std::string& user, bool is_position,
                          const std::shared_ptr<const std::string>& message) {
  const auto list = subscribers_.load();
  for (const auto& w : *list) {
    if (auto s = w.lock(); s && s->wants(user)) s->deliver(user, is_position, message);
  }
}

void SharedState::forget_everywhere(const std::string& user) {
  for (const auto& w : *subscribers_.load()) {
    if (auto s = w.lock()) s->forget(user);
  }
}

bool SharedState::authorized(Role role, std::string_view token) const {
  if (!config_.admin_token.empty() && token == config_.admin_token) return true;
  auto in = [&](const std::vector<std::string>& tokens) {
    return tokens.empty() || std::find(tokens.begin(), tokens.end(), token) != tokens.end();
  };
  switch (role) {
    case Role::phone: return in(config_.phone_tokens);
    case Role::dashboard: return in(config_.dashboard_tokens);
    case Role::admin: return config_.admin_token.empty();
  }
  return false;
}

bool SharedState::authorized(Role role, const std::vector<std::string>& tokens) const {
  return std::any_of(tokens.begin(), tokens.end(), [&](const std::string& t) { return authorized(role, t); });
}

std::optional<std::string> SharedState::phone_token_for(const std::vector<std::string>& tokens,
                                                        const std::string& user) const {
  const auto& bound = config_.phone_token_users;
  const auto it = std::find_if(tokens.begin(), tokens.end(), [&](const std::string& token) {
    if (!authorized(Role::phone, token)) return false;
    if (!config_.admin_token.empty() && token == config_.admin_token) return true;
    bool listed = false;
    for (const auto& entry : bound) {
      const auto eq = entry.find('=');
      if (entry.compare(0, eq, token) != 0) continue;
      listed = true;
      if (entry.compare(eq + 1, std::string::npos, user) == 0) return true;
    }
    return !listed;
  });
  return it == tokens.end() ? std::nullopt : std::optional<std::string>(*it);
}

void SharedState::park_all(std::function<void()> done) {
  app_ingest_->end_all();  // what the adapters still hold reaches the sessions before they park
  auto all = sessions();
  if (all.empty()) return done();
  auto remaining = std::make_shared<std::atomic<std::size_t>>(all.size());
  auto shared_done = std::make_shared<std::function<void()>>(std::move(done));
  for (const auto& s : all) {
    s->park([remaining, shared_done] {
      if (remaining->fetch_sub(1) == 1) (*shared_done)();
    });
  }
}

void SharedState::add_connection(const std::shared_ptr<Connection>& connection) {
  std::lock_guard lock(connections_mutex_);
  // Forget closed connections now and then, so the list stays the size of the open ones.
  if (connections_.size() >= 64 && connections_.size() == connections_.capacity()) {
    std::erase_if(connections_, [](const auto& c) { return c.expired(); });
  }
  connections_.push_back(connection);
}

std::size_t SharedState::shut_down_connections() {
  std::vector<std::shared_ptr<Connection>> open;
  {
    std::lock_guard lock(connections_mutex_);
    for (const auto& weak : connections_) {
      if (auto c = weak.lock()) open.push_back(std::move(c));
    }
  }
  for (const auto& c : open) c->shut_down();
  return open.size();
}

std::size_t SharedState::open_connections() {
  std::lock_guard lock(connections_mutex_);
  return static_cast<std::size_t>(
      std::count_if(connections_.begin(), connections_.end(), [](const auto& c) { return !c.expired(); }));
}

void SharedState::drop_sessions() {
  app_ingest_->forget_devices();
  std::lock_guard lock(sessions_mutex_);
  sessions_.clear();
}

}  // namespace pdr::server

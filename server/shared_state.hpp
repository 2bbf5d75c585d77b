#pragma once
// What every connection and session shares: settings, store, metrics, the users' sessions
// and the dashboard subscribers. The hot path takes no lock here: a connection looks its
// user's session up once and keeps it; publishing reads an immutable subscriber list.

#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "core/pipeline.hpp"
#include "server/config.hpp"
#include "server/device_registry.hpp"
#include "server/io_contexts.hpp"
#include "server/metrics.hpp"
#include "server/site_registry.hpp"
#include "server/store.hpp"
#include "server/user_session.hpp"

namespace pdr::server {

/// A dashboard connection, as the sessions see it.
class Subscriber {
 public:
  virtual ~Subscriber() = default;
  /// Fixed at subscription: safe from any thread.
  virtual bool wants(const std::string& user) const = 0;
  /// Any thread. Positions of one user may replace each other in the subscriber's queue.
  virtual void deliver(const std::string& user, bool is_position, std::shared_ptr<const std::string> message) = 0;
  /// Any thread: the user's data was deleted; a subscriber that keeps some elsewhere drops it.
  virtual void forget(const std::string& user) { (void)user; }
};

/// A connection that closes politely when the daemon stops (WebSocket: a close frame).
class Connection {
 public:
  virtual ~Connection() = default;
  /// Any thread: finish what is queued, then close.
  virtual void shut_down() = 0;
};

enum class Role { phone, dashboard, admin };

class AppIngest;

class SharedState {
 public:
  SharedState(Config config, Store& store, IoContexts& io);
  ~SharedState();

  const Config& config() const { return config_; }
  /// What every user's pipeline is built with (the mode model is loaded once, shared).
  const PipelineSettings& pipeline_settings() const { return pipeline_settings_; }
  Store& store() { return store_; }
  Metrics& metrics() { return metrics_; }
  /// What each device's stream brought and what was refused, and why (GET /v1/devices).
  DeviceRegistry& devices() { return devices_; }
  IoContexts& io() { return io_; }
  /// The sites, by id (GET/PUT /v1/sites).
  SiteRegistry& sites() { return sites_; }
  std::chrono::steady_clock::time_point started() const { return started_; }
  /// Where the phone-app adapters hand their readings over (server/app_ingest.hpp).
  AppIngest& app_ingest() { return *app_ingest_; }

  /// The user's session, created on first use; null when `create` is false and there is
  /// none, or when max-known-users is reached (counted as a drop). A session created runs on
  /// `home` (the asking connection's io_context: its batches stay on one thread), or on the
  /// next io_context when there is none.
  std::shared_ptr<UserSession> session(const std::string& user, bool create, boost::asio::io_context* home = nullptr);
  std::vector<std::shared_ptr<UserSession>> sessions();
  /// Any thread. Counts one more user with a pipeline in memory, made live by a batch that
  /// came with `token`, unless max-users are live already, or max-users-per-token of that
  /// token, and `force` is false: then it is counted as a too_many_users drop and the refusal
  /// is said in words. release_live(token) when it is freed.
  std::optional<std::string> admit_live(bool force, const std::string& token);
  void release_live(const std::string& token);

  void subscribe(const std::shared_ptr<Subscriber>& subscriber);
  void unsubscribe(const Subscriber* subscriber);
  /// Hands one serialized event to every subscriber that wants the user's events.
  void publish(const std::string& user, bool is_position, const std::shared_ptr<const std::string>& message);
  /// Tells every subscriber that the user's data was deleted.
  void forget_everywhere(const std::string& user);

  /// True when `token` grants `role` (admin grants everything, as do empty token lists).
  bool authorized(Role role, std::string_view token) const;
  /// True when any of the request's tokens (rest_api.hpp's request_tokens) grants `role`.
  bool authorized(Role role, const std::vector<std::string>& tokens) const;
  /// The first of the phone `tokens` that may stream for `user`, if any: phone-token-users
  /// binds a token to the users listed with it; a token not listed there (or the admin's) may
  /// stream for anyone.
  std::optional<std::string> phone_token_for(const std::vector<std::string>& tokens, const std::string& user) const;

  /// Parks every session (snapshots into the store) and calls `done` when all are saved.
  void park_all(std::function<void()> done);
  /// Registers a connection for shut_down_connections(); at connect, never per message.
  void add_connection(const std::shared_ptr<Connection>& connection);
  /// Tells every open connection to close; returns how many were still open.
  std::size_t shut_down_connections();
  /// Connections registered and not yet destroyed.
  std::size_t open_connections();

  /// Forgets every session; after the io_context stopped, before it is destroyed.
  void drop_sessions();

 private:
  using SubscriberList = std::vector<std::weak_ptr<Subscriber>>;

  const Config config_;
  const PipelineSettings pipeline_settings_;
  Store& store_;
  IoContexts& io_;
  Metrics metrics_;
  DeviceRegistry devices_;
  SiteRegistry sites_;
  const std::chrono::steady_clock::time_point started_ = std::chrono::steady_clock::now();

  std::unique_ptr<AppIngest> app_ingest_;

  std::mutex sessions_mutex_;  // session lookup and creation only, never per sample
  std::unordered_map<std::string, std::shared_ptr<UserSession>> sessions_;

  std::mutex connections_mutex_;                                // connect and shutdown only
  std::mutex live_mutex_;                                       // a session made live or freed, never per batch
  std::unordered_map<std::string, std::size_t> live_by_token_;  // tokens with a live user only
  std::vector<std::weak_ptr<Connection>> connections_;

  // Copy on write: publishers load it without locking; (un)subscribing swaps a new list.
  std::atomic<std::shared_ptr<const SubscriberList>> subscribers_{std::make_shared<const SubscriberList>()};
};

}  // namespace pdr::server

#pragma once
// One user's session: their Pipeline, on its own strand. Batches from any transport (one
// phone may switch from WebSocket to UDP mid-walk) are put in sequence order, fed to the
// pipeline, and their events published and stored. Every member is touched only on the
// strand, except status(), which any thread may read.

#include <atomic>
#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/strand.hpp>
#include <chrono>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "core/matched_walk.hpp"
#include "core/pipeline.hpp"
#include "protocol/wire_messages.hpp"
#include "server/sequencer.hpp"
#include "server/store.hpp"
#include "server/stream_clock.hpp"

namespace pdr::server {

class SharedState;

// The native protocol's two, and the phone-app adapters (server/app_ingest.hpp).
enum class Transport { websocket, udp, sensor_logger, hyperimu, sensor_server };
std::string_view to_string(Transport transport);

/// A batch as a transport hands it over.
struct ReceivedBatch {
  protocol::IngestBatch batch;
  Transport transport = Transport::websocket;
  std::chrono::steady_clock::time_point read_at;
  /// Called once with the phone's answer: the ack once the batch is committed (or known as a
  /// duplicate), else the error that refused it (store_failed, user_busy, ...). Never for a
  /// copy of a batch still held for reordering: the held one is answered. May be empty (the
  /// phone-app adapters). Runs on the store's writer thread or the session's strand.
  std::function<void(const protocol::Reply&)> on_reply;
};

/// What REST and /v1/sessions show of a session, published after every batch.
struct SessionStatus {
  std::string user;
  bool live = false;  // pipeline in memory (false: idle, saved in the store)
  std::string device;
  std::string phone_session;
  std::string transport;  // of the last batch
  std::uint64_t next_seq = 0;
  Sequencer<int>::Counters sequence;  // of the current phone session
  std::uint64_t samples_in = 0;
  std::uint64_t samples_dropped = 0;  // by the pipeline (NaN, time going backwards...)
  std::uint64_t positions = 0;
  std::optional<std::string> last_position;  // push event JSON
  std::optional<MotionMode> mode;
  std::int64_t calibration_revision = 0;  // applied to the live pipeline; 0 = none
  double last_seen_unix_s = 0;
  std::string site;  // the site the user walks in (server/site_registry.hpp); empty: none
  // The magnetometer's calibration as the live pipeline has it (core/pipeline.hpp's
  // Diagnostics); unset while the session is idle.
  std::optional<Pipeline::Diagnostics> pipeline;
};

class UserSession : public std::enable_shared_from_this<UserSession> {
  using Clock = std::chrono::steady_clock;

 public:
  /// Runs on `io` (on a strand of it).
  UserSession(SharedState& state, std::string user, boost::asio::io_context& io);

  const std::string& user() const { return user_; }

  /// Any thread. On an io thread with the session's strand idle, the batch is processed at
  /// once, inside the call (no hand-off to another thread, and no wake-up of one): the caller
  /// must not hold a lock that the session's work needs (it needs none of the callers').
  void ingest(ReceivedBatch batch);
  /// Any thread. `calibration` was parsed (so validated) and stored as `revision`.
  void apply_calibration(UserCalibration calibration, std::int64_t revision);
  /// Any thread. Starts the walk over (saved at once); with a `site`, in that site from now on.
  void reset(const StartState& start, const std::optional<std::string>& site = std::nullopt);
  /// Any thread. Gives the walk a position fix (Pipeline::apply_fix), in `site` where one is
  /// given (the user walks there from now on); its position is pushed and stored, then `done`
  /// has what the fix did and whether the store committed it.
  void fix(const PositionFix& fix, const std::optional<std::string>& site,
           std::function<void(FixOutcome, bool committed)> done);
  /// Any thread. The phone's own location (an app's GNSS or network fix, WGS-84, its accuracy
  /// a 1-sigma radius in metres), taken as a fix in the user's site (else geo-origin) at most
  /// once per kLocationFixInterval, while the phone streams; left where nothing places degrees.
  void phone_location(const GeoPoint& where, double accuracy_m);
  /// A phone reports its location about once a second; a fix that often would flood the
  /// track with fixes that say the same.
  static constexpr std::chrono::seconds kLocationFixInterval{10};
  /// Any thread: releases held batches, saves the snapshot and the whole pipeline state (for a
  /// restart to resume the same walk), frees the pipeline; then `done`.
  void park(std::function<void()> done);
  /// Any thread: forgets the walk without saving it (batches held for reordering are refused,
  /// `user_deleted`), then has the store delete everything it holds of the user, in order after
  /// what the session submitted before; `done(committed)` once that transaction ran. A batch
  /// after it starts a new walk, as for a user never seen.
  void forget(std::function<void(bool committed)> done);
  /// Any thread. Forgotten, and nothing has come for the user since: as unknown as a user
  /// never met.
  bool forgotten() const { return forgotten_.load(std::memory_order_relaxed); }
  /// Any thread. Starts a calibration turn (protocol/WIRE_PROTOCOL.md): the raw magnetometer
  /// readings of the batches processed from now on are kept, at most kMaxTurnReadings.
  void start_calibration_turn();
  /// Any thread. Ends the turn and gives its readings; nullopt when none was started.
  std::optional<std::vector<Eigen::Vector3d>> finish_calibration_turn();
  static constexpr std::size_t kMaxTurnReadings = 60000;  // ten minutes at 100 Hz

  std::shared_ptr<const SessionStatus> status() const { return status_.load(); }

 private:
  using Batch = std::shared_ptr<ReceivedBatch>;

  void on_ingest(Batch batch);
  /// Whether the batch's phone session may stream for the user now (section "one phone per
  /// user" of protocol/WIRE_PROTOCOL.md); answers the batch itself when not.
  bool admit_phone_session(const Batch& batch, Clock::time_point now);
  void process(const Batch& batch);
  Store::Write publish_events();
  /// Answers the batch with an error (and counts it against its device).
  void refuse(const Batch& batch, std::string code, std::string detail);
  void ack_duplicate(const Batch& batch);
  /// The phone's answer once the store has run the batch's transaction (or given it up).
  static void answer_commit(const Batch& batch, bool duplicate, bool committed);
  void activate();
  void admin_touch();
  /// On the strand, the pipeline live: applies the fix, publishes and stores its position.
  void take_fix(const PositionFix& fix, std::function<void(FixOutcome, bool committed)> done);
  void enter_site(const std::optional<std::string>& site);
  bool resume_whole_state();
  void apply_stored_calibration();
  /// `whole`: with the whole pipeline state (a clean stop), not only the snapshot.
  void deactivate(bool whole);
  void save_snapshot(bool whole);
  StoredSnapshot snapshot(bool whole) const;
  PhoneCursor cursor() const;
  void switch_phone(const std::string& device);
  std::optional<LearntHardIron> learnt_hard_iron() const;
  void arm_idle_timer();
  void publish_status();

  SharedState& state_;
  const std::string user_;
  boost::asio::strand<boost::asio::io_context::executor_type> strand_;
  boost::asio::steady_timer idle_timer_;

  std::unique_ptr<Pipeline> pipeline_;  // null while idle
  std::string live_token_;              // the phone token it was made live with (admit_live)
  std::string phone_session_;
  std::string device_;
  Clock::time_point last_batch_at_;  // of the phone session streaming
  // The phone session taken over last, and where it ended: its re-sent batches are duplicates.
  std::string previous_session_;
  std::uint64_t previous_next_seq_ = 0;
  Transport transport_ = Transport::websocket;
  Sequencer<Batch> sequencer_;
  std::int64_t calibration_revision_ = 0;
  std::optional<std::string> last_position_;
  std::optional<MotionMode> mode_;
  std::uint64_t positions_ = 0;
  Clock::time_point last_activity_;
  double last_seen_unix_s_ = 0;
  Clock::time_point last_snapshot_;
  bool whole_state_stored_ = false;    // the store holds this walk's whole state (not yet stale)
  std::vector<Batch> ready_;           // scratch, reused
  std::vector<PipelineEvent> events_;  // scratch, reused
  StreamClock clock_;                  // the phone session's sensor clock to UTC
  // The site the user walks in: default-site, else the one a reset or fix named, or the one of
  // the last position stored (a restart keeps it), which site_known_ says is already taken.
  std::string site_;
  bool site_known_ = false;
  // Map matching on the plan of the user's floor in their site (map-match); its particles are
  // freed while the session is idle, and a restart starts them at the last stored position.
  MatchedWalk matched_;
  std::optional<Clock::time_point> last_location_fix_;  // of phone_location()

  std::atomic<std::shared_ptr<const SessionStatus>> status_;
  std::atomic<bool> forgotten_{false};

  // The calibration turn: read on the strand, started and ended by REST on any thread.
  std::atomic<bool> turn_active_{false};
  std::mutex turn_mutex_;
  std::vector<Eigen::Vector3d> turn_readings_;
};

}  // namespace pdr::server

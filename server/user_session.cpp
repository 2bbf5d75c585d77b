#include "server/user_session.hpp"

#include <spdlog/spdlog.h>
#include <algorithm>
#include <boost/asio/dispatch.hpp>
#include <boost/asio/post.hpp>
#include <limits>

#include "protocol/pipeline_snapshot_json.hpp"
#include "protocol/user_calibration_json.hpp"
#include "server/clock.hpp"
#include "server/shared_state.hpp"

namespace pdr::server {

namespace net = boost::asio;
using Clock = std::chrono::steady_clock;

std::string_view to_string(Transport transport) {
  switch (transport) {
    case Transport::udp: return "udp";
    case Transport::sensor_logger: return "sensor_logger";
    case Transport::hyperimu: return "hyperimu";
    case Transport::sensor_server: return "sensor_server";
    case Transport::websocket: break;
  }
  return "websocket";
}

namespace {

MapMatcherSettings matcher_settings(const Config& config) {
  MapMatcherSettings settings;
  settings.take_inconsistent_fixes = config.take_inconsistent_fixes;
  return settings;
}

}  // namespace

UserSession::UserSession(SharedState& state, std::string user, net::io_context& io)
    : state_(state),
      user_(std::move(user)),
      strand_(net::make_strand(io)),
      idle_timer_(strand_),
      sequencer_(state.config().reorder_window, state.config().max_seq_jump),
      site_(state.config().default_site),
      matched_(matcher_settings(state.config())) {
  auto initial = std::make_shared<SessionStatus>();
  initial->user = user_;
  initial->site = site_;
  status_.store(std::move(initial));
}

void UserSession::ingest(ReceivedBatch batch) {
  net::dispatch(strand_, [self = shared_from_this(), b = std::make_shared<ReceivedBatch>(std::move(batch))]() mutable {
    self->on_ingest(std::move(b));
  });
}

void UserSession::ack_duplicate(const Batch& batch) {
  state_.metrics().drop(DropReason::duplicate);
  if (!batch->on_reply) return;
  // Answered once the store has committed what was submitted before: the first copy may
  // have been processed but not yet committed, and an ack means committed.
  state_.store().submit(
      {user_, {}, std::nullopt, std::nullopt, [batch](bool ok) { answer_commit(batch, true, ok); }, std::nullopt});
}

void UserSession::answer_commit(const Batch& batch, bool duplicate, bool committed) {
  if (!batch->on_reply) return;
  const auto& b = batch->batch;
  if (committed) {
    batch->on_reply({protocol::Ack{b.session, b.seq, duplicate}, "", "", std::nullopt});
  } else {
    batch->on_reply({std::nullopt, "store_failed", "not stored; send it again", b.seq});
  }
}

void UserSession::refuse(const Batch& batch, std::string code, std::string detail) {
  state_.devices().refused(batch->batch.device, user_, batch->transport, batch->batch.samples.size(),
                           code + ": " + detail);
  if (batch->on_reply) batch->on_reply({std::nullopt, std::move(code), std::move(detail), batch->batch.seq});
}

void UserSession::on_ingest(Batch batch) {
  const auto now = Clock::now();
  forgotten_.store(false, std::memory_order_relaxed);
  if (!pipeline_) {
    if (auto refusal = state_.admit_live(false, batch->batch.token)) return refuse(batch, "too_many_users", *refusal);
    live_token_ = batch->batch.token;
    activate();
  }
  last_activity_ = now;
  last_seen_unix_s_ = unix_now_s();
  const auto& b = batch->batch;
  if (b.session != phone_session_ && !admit_phone_session(batch, now)) return publish_status();
  // While the store cannot commit (a full disk), a new batch is refused before it changes
  // anything: what is processed must be what gets stored. A duplicate is still answered.
  if (state_.store().failing() && b.seq >= sequencer_.next_seq()) {
    state_.metrics().drop(DropReason::store_failed);
    return refuse(batch, "store_failed", "the server cannot store batches now (disk full?); send it again later");
  }
  if (!device_.empty() && b.device != device_) switch_phone(b.device);
  device_ = b.device;
  transport_ = batch->transport;
  const auto lost_before = sequencer_.counters().lost;
  const std::uint64_t seq = b.seq;
  ready_.clear();
  // Only UDP loses or reorders batches; the adapters number theirs without gaps, in order.
  const bool reliable = batch->transport != Transport::udp;
  switch (sequencer_.offer(seq, batch, reliable, ready_)) {
    case Sequencer<Batch>::Verdict::released:
    case Sequencer<Batch>::Verdict::held: last_batch_at_ = now; break;
    case Sequencer<Batch>::Verdict::held_again: break;  // the copy held is answered once committed
    case Sequencer<Batch>::Verdict::duplicate: ack_duplicate(batch); break;
    case Sequencer<Batch>::Verdict::refused:
      state_.metrics().drop(DropReason::seq_jump);
      refuse(batch, "seq_out_of_window",
             "seq " + std::to_string(seq) + " is more than max-seq-jump (" +
                 std::to_string(state_.config().max_seq_jump) + ") past the next expected, " +
                 std::to_string(sequencer_.next_seq()) + "; start a new session");
      break;
  }
  state_.metrics().drop(DropReason::lost, sequencer_.counters().lost - lost_before);
  for (const auto& r : ready_) process(r);
  ready_.clear();
  publish_status();
}

bool UserSession::admit_phone_session(const Batch& batch, Clock::time_point now) {
  const auto& b = batch->batch;
  if (!previous_session_.empty() && b.session == previous_session_ && b.seq < previous_next_seq_) {
    ack_duplicate(batch);
    return false;
  }
  const bool quiet = phone_session_.empty() || now - last_batch_at_ >= seconds(state_.config().phone_takeover_s);
  if (!quiet && b.device != device_) {
    state_.metrics().drop(DropReason::phone_conflict);
    refuse(batch, "user_busy",
           "another phone (device " + device_ + ") is streaming for user " + user_ + "; this one may take over " +
               "once it has been quiet for phone-takeover-s");
    return false;
  }
  // A new phone session numbers its batches afresh; the walk (the pipeline) goes on.
  std::vector<Batch> leftover;
  sequencer_.flush(leftover);
  for (const auto& old : leftover) process(old);
  if (!phone_session_.empty()) {
    spdlog::info("session {}: phone session {} (device {}) takes over from {} (device {})", user_, b.session, b.device,
                 phone_session_, device_);
    previous_session_ = phone_session_;
    previous_next_seq_ = sequencer_.next_seq();
  }
  phone_session_ = b.session;
  clock_.reset();
  sequencer_ = Sequencer<Batch>(state_.config().reorder_window, state_.config().max_seq_jump);
  return true;
}

void UserSession::process(const Batch& batch) {
  events_.clear();
  if (!batch->batch.samples.empty()) {
    double newest_s = -std::numeric_limits<double>::infinity();
    for (const RawSample& s : batch->batch.samples) newest_s = std::max(newest_s, s.t_s);
    const double waited_s = std::chrono::duration<double>(Clock::now() - batch->read_at).count();
    clock_.on_batch(newest_s, unix_now_s() - waited_s);
  }
  for (const RawSample& s : batch->batch.samples) pipeline_->push(s);
  if (turn_active_.load(std::memory_order_relaxed)) {
    std::lock_guard lock(turn_mutex_);
    for (const RawSample& s : batch->batch.samples) {
      if (s.sensor == SensorType::Magnetometer && turn_readings_.size() < kMaxTurnReadings) {
        turn_readings_.push_back(s.value);
      }
    }
  }
  pipeline_->poll(events_);
  auto& metrics = state_.metrics();
  metrics.samples_in.fetch_add(batch->batch.samples.size(), std::memory_order_relaxed);
  if (batch->transport == Transport::websocket || batch->transport == Transport::udp) {  // apps: AppIngest counts
    state_.devices().accepted(batch->batch.device, user_, batch->transport, batch->batch.samples.size());
  }
  (batch->transport == Transport::udp         ? metrics.batches_udp
   : batch->transport == Transport::websocket ? metrics.batches_websocket
                                              : metrics.batches_app)
      .fetch_add(1, std::memory_order_relaxed);
  Store::Write write = publish_events();
  metrics.ingest_latency.record(Clock::now() - batch->read_at);
  write.on_commit = [&metrics, batch](bool ok) {
    if (!ok) metrics.drop(DropReason::store_failed);
    metrics.commit_latency.record(Clock::now() - batch->read_at);
    answer_commit(batch, false, ok);
  };
  state_.store().submit(std::move(write));
}

void UserSession::enter_site(const std::optional<std::string>& site) {
  if (!site) return;
  if (*site != site_) matched_.restart();  // another frame, other plans
  site_ = *site;
  site_known_ = true;
}

// The admin acts on the walk: it is live from now, whatever max-users says.
void UserSession::admin_touch() {
  last_activity_ = Clock::now();
  if (pipeline_) return;
  state_.admit_live(true, "");
  live_token_.clear();
  activate();
}

void UserSession::fix(const PositionFix& fix, const std::optional<std::string>& site,
                      std::function<void(FixOutcome, bool committed)> done) {
  net::post(strand_, [self = shared_from_this(), fix, site, done = std::move(done)]() mutable {
    self->admin_touch();
    // Another site is another frame: the walk is placed anew, on this fix.
    if (site && *site != self->site_) self->pipeline_->reset(StartState{});
    self->enter_site(site);
    self->take_fix(fix, std::move(done));
  });
}

void UserSession::take_fix(const PositionFix& fix, std::function<void(FixOutcome, bool committed)> done) {
  events_.clear();
  const FixOutcome outcome = pipeline_->apply_fix(fix);
  pipeline_->poll(events_);
  Store::Write write = publish_events();
  if (done) write.on_commit = [outcome, done = std::move(done)](bool ok) { done(outcome, ok); };
  state_.store().submit(std::move(write));
  publish_status();
}

void UserSession::phone_location(const GeoPoint& where, double accuracy_m) {
  net::post(strand_, [self = shared_from_this(), where, accuracy_m] {
    if (!self->pipeline_) return;  // only while the phone streams
    const auto now = Clock::now();
    if (self->last_location_fix_ && now - *self->last_location_fix_ < kLocationFixInterval) return;
    const auto site = self->site_.empty() ? nullptr : self->state_.sites().find(self->site_);
    const auto origin = site ? std::optional<GeoPoint>(site->site.origin) : self->state_.config().geo_origin;
    if (!origin) return;  // nowhere to put degrees
    PositionFix fix;
    fix.east_north_m = to_local(*origin, where);
    fix.sigma_m = accuracy_m;
    self->last_location_fix_ = now;
    self->take_fix(fix, nullptr);
  });
}

// The events in events_ to the subscribers, and a store write with their positions, the
// snapshot when it is due, and the cursor.
Store::Write UserSession::publish_events() {
  auto& metrics = state_.metrics();
  metrics.events_out.fetch_add(events_.size(), std::memory_order_relaxed);
  Store::Write write{user_, {}, std::nullopt, std::nullopt, nullptr, std::nullopt};
  std::shared_ptr<const RegisteredSite> site;  // looked up once per batch, never per position
  bool site_looked_up = false;
  for (PipelineEvent& e : events_) {
    auto* position = std::get_if<PositionEvent>(&e);
    if (position) {
      position->t_unix_s = clock_.unix_s(position->t_s);
      if (!site_looked_up && !site_.empty()) site = state_.sites().find(site_);
      site_looked_up = true;
      if (site) {
        if (state_.config().map_match) {
          const SiteFloor* floor = site->site.floor(position->floor);
          matched_.set_plan(floor ? floor->plan : nullptr);
          matched_.match(*position, pipeline_->placed());
        }
        position->geo = to_geographic(site->site.origin, {position->east_m, position->north_m});
        position->site = site_;
      }
    }
    auto message = std::make_shared<const std::string>(protocol::serialize_event(user_, e));
    if (position) {
      write.track.push_back({0, position->t_s, *message, position->t_unix_s});
      last_position_ = *message;
      mode_ = position->mode;
      ++positions_;
    } else if (const auto* change = std::get_if<ModeChangeEvent>(&e)) {
      mode_ = change->to;
    }
    state_.publish(user_, position != nullptr, message);
  }

  // The snapshot goes with every new position, so that after a crash the walk resumes from
  // the last position stored, not from one up to snapshot-interval-s older.
  // The first one after a resume also deletes the whole state the stop saved: the walk has
  // moved on from it.
  if (!write.track.empty() || whole_state_stored_ ||
      Clock::now() - last_snapshot_ >= seconds(state_.config().snapshot_interval_s)) {
    write.snapshot = snapshot(false);
    write.learnt = learnt_hard_iron();
    whole_state_stored_ = false;
    last_snapshot_ = Clock::now();
  }
  write.cursor = cursor();
  return write;
}

// The hard iron learnt from the gyroscope is the phone's own: the one of the phone that
// stopped is kept, and the one that streams now starts from what it taught in an earlier
// session, or from nothing.
void UserSession::switch_phone(const std::string& device) {
  if (auto learnt = learnt_hard_iron()) state_.store().submit({user_, {}, std::nullopt, std::nullopt, nullptr, learnt});
  std::optional<Eigen::Vector3d> known;
  try {
    if (const auto l = state_.store().learnt_hard_iron(user_, device)) {
      known = Eigen::Vector3d(l->offset_ut[0], l->offset_ut[1], l->offset_ut[2]);
    }
    pipeline_->switch_phone(known);
  } catch (const std::exception& e) {
    spdlog::warn("session {}: hard iron of device {} not used: {}", user_, device, e.what());
    pipeline_->switch_phone(std::nullopt);
  }
}

std::optional<LearntHardIron> UserSession::learnt_hard_iron() const {
  const auto learnt = pipeline_->learnt_hard_iron();
  if (!learnt || device_.empty()) return std::nullopt;
  return LearntHardIron{device_, {learnt->x(), learnt->y(), learnt->z()}, 0};
}

PhoneCursor UserSession::cursor() const {
  const auto& c = sequencer_.counters();
  return {phone_session_, device_, sequencer_.next_seq(), c.released, c.duplicates, c.lost, c.reordered, positions_};
}

StoredSnapshot UserSession::snapshot(bool whole) const {
  StoredSnapshot s{nlohmann::json{{"pipeline", protocol::to_json(pipeline_->snapshot())}}.dump(), std::nullopt,
                   calibration_revision_};
  if (whole) s.state = pipeline_->state();
  return s;
}

void UserSession::activate() {
  pipeline_ = std::make_unique<Pipeline>(state_.pipeline_settings());
  // The cold path: what the store knows of this user from earlier sessions or runs. Each part
  // on its own, so that one that cannot be used loses nothing of the others.
  if (!resume_whole_state()) {
    bool resumed = false;
    try {
      if (auto saved = state_.store().snapshot(user_)) {
        pipeline_->restore(protocol::parse_pipeline_snapshot(nlohmann::json::parse(*saved).at("pipeline")));
        resumed = true;
      }
    } catch (const std::exception& e) {
      // A snapshot from an incompatible pipeline version must not lock the user out.
      spdlog::warn("session {}: walk starts afresh, stored pipeline state unusable: {}", user_, e.what());
      pipeline_ = std::make_unique<Pipeline>(state_.pipeline_settings());
    }
    // A new walk in a site starts on the site's default floor.
    const auto site = resumed || site_.empty() ? nullptr : state_.sites().find(site_);
    if (site) {
      StartState start;
      start.floor = site->site.default_floor;
      pipeline_->reset(start);
    }
    apply_stored_calibration();
  }
  try {
    if (auto c = state_.store().cursor(user_)) {
      phone_session_ = c->phone_session;
      device_ = c->device;
      sequencer_ = Sequencer<Batch>(state_.config().reorder_window, state_.config().max_seq_jump);
      sequencer_.resume_at(c->next_seq, {c->released, c->duplicates, c->lost, c->reordered});
      positions_ = c->positions;
      if (!last_position_) {
        if (const auto last = state_.store().last_point(user_)) last_position_ = last->event_json;
      }
      if (!site_known_ && last_position_) {
        const auto stored = protocol::parse_event(*last_position_);
        const auto* position = stored ? std::get_if<PositionEvent>(&stored.value->event) : nullptr;
        if (position && !position->site.empty()) site_ = position->site;
        // A matched walk goes on where it was matched to.
        if (position && position->unmatched_en) {
          matched_.resume_at({position->east_m, position->north_m}, position->position_sigma_m);
        }
        site_known_ = true;
      }
    }
  } catch (const std::exception& e) {
    spdlog::error("session {}: stored phone session unreadable: {}", user_, e.what());
  }
  last_snapshot_ = Clock::now();
  last_activity_ = Clock::now();
  arm_idle_timer();
}

// A clean stop saved the whole pipeline: made with the calibration it had then (the one
// stored, unless it was replaced since), the walk goes on exactly where it stopped.
bool UserSession::resume_whole_state() {
  try {
    const auto saved = state_.store().pipeline_state(user_);
    if (!saved) return false;
    const auto calibration = state_.store().calibration(user_);
    if ((calibration ? calibration->revision : 0) != saved->calibration_revision) return false;
    if (calibration)
      pipeline_->apply_calibration(protocol::parse_user_calibration(nlohmann::json::parse(calibration->json)));
    pipeline_->resume(*saved->state);
    calibration_revision_ = saved->calibration_revision;
    whole_state_stored_ = true;
    return true;
  } catch (const std::exception& e) {
    spdlog::warn("session {}: saved pipeline state not resumed, going on from the snapshot: {}", user_, e.what());
    pipeline_ = std::make_unique<Pipeline>(state_.pipeline_settings());
    return false;
  }
}

void UserSession::apply_stored_calibration() {
  try {
    if (auto calibration = state_.store().calibration(user_)) {
      pipeline_->apply_calibration(protocol::parse_user_calibration(nlohmann::json::parse(calibration->json)));
      calibration_revision_ = calibration->revision;
    }
  } catch (const std::exception& e) {
    spdlog::error("session {}: stored calibration not applied: {}", user_, e.what());
  }
}

void UserSession::deactivate(bool whole) {
  if (!pipeline_) return;
  std::vector<Batch> leftover;
  sequencer_.flush(leftover);
  for (const auto& b : leftover) process(b);
  save_snapshot(whole);
  pipeline_.reset();
  matched_.park();
  idle_timer_.cancel();
  state_.release_live(live_token_);
  publish_status();
}

void UserSession::save_snapshot(bool whole) {
  state_.store().submit({user_, {}, snapshot(whole), cursor(), nullptr, learnt_hard_iron()});
  whole_state_stored_ = whole;
  last_snapshot_ = Clock::now();
}

void UserSession::arm_idle_timer() {
  const auto timeout = seconds(state_.config().session_idle_timeout_s);
  idle_timer_.expires_at(last_activity_ + timeout);
  idle_timer_.async_wait([self = shared_from_this()](boost::system::error_code ec) {
    if (ec || !self->pipeline_) return;
    if (Clock::now() - self->last_activity_ >= seconds(self->state_.config().session_idle_timeout_s)) {
      spdlog::info("session {}: idle, saved and freed", self->user_);
      self->deactivate(false);
    } else {
      self->arm_idle_timer();
    }
  });
}

void UserSession::apply_calibration(UserCalibration calibration, std::int64_t revision) {
  net::post(strand_, [self = shared_from_this(), calibration = std::move(calibration), revision] {
    // An idle session picks the stored calibration up when it becomes live.
    if (!self->pipeline_) return;
    self->pipeline_->apply_calibration(calibration);
    self->calibration_revision_ = revision;
    self->publish_status();
  });
}

void UserSession::reset(const StartState& start, const std::optional<std::string>& site) {
  net::post(strand_, [self = shared_from_this(), start, site] {
    self->admin_touch();
    self->enter_site(site);
    self->pipeline_->reset(start);
    self->matched_.restart();
    self->last_position_.reset();
    self->save_snapshot(false);
    self->publish_status();
  });
}

void UserSession::park(std::function<void()> done) {
  net::post(strand_, [self = shared_from_this(), done = std::move(done)] {
    self->deactivate(true);
    done();
  });
}

void UserSession::forget(std::function<void(bool committed)> done) {
  net::post(strand_, [self = shared_from_this(), done = std::move(done)]() mutable {
    std::vector<Batch> held;
    self->sequencer_.flush(held);
    for (const auto& b : held) self->refuse(b, "user_deleted", "the user's data was deleted; send again");
    if (self->pipeline_) {
      self->pipeline_.reset();
      self->state_.release_live(self->live_token_);
    }
    self->idle_timer_.cancel();
    self->live_token_.clear();
    self->phone_session_.clear();
    self->device_.clear();
    self->previous_session_.clear();
    self->previous_next_seq_ = 0;
    self->sequencer_ = Sequencer<Batch>(self->state_.config().reorder_window, self->state_.config().max_seq_jump);
    self->calibration_revision_ = 0;
    self->last_position_.reset();
    self->mode_.reset();
    self->positions_ = 0;
    self->last_seen_unix_s_ = 0;
    self->whole_state_stored_ = false;
    self->site_ = self->state_.config().default_site;
    self->site_known_ = false;
    self->matched_.restart();
    self->forgotten_.store(true, std::memory_order_relaxed);
    self->publish_status();
    Store::Write erase;
    erase.user = self->user_;
    erase.erase_user = true;
    erase.on_commit = std::move(done);
    self->state_.store().submit(std::move(erase));
  });
}

void UserSession::start_calibration_turn() {
  std::lock_guard lock(turn_mutex_);
  turn_readings_.clear();
  turn_active_.store(true, std::memory_order_relaxed);
}

std::optional<std::vector<Eigen::Vector3d>> UserSession::finish_calibration_turn() {
  std::lock_guard lock(turn_mutex_);
  if (!turn_active_.exchange(false, std::memory_order_relaxed)) return std::nullopt;
  return std::exchange(turn_readings_, {});
}

void UserSession::publish_status() {
  auto s = std::make_shared<SessionStatus>();
  s->user = user_;
  s->live = pipeline_ != nullptr;
  s->device = device_;
  s->phone_session = phone_session_;
  s->transport = std::string(to_string(transport_));
  s->next_seq = sequencer_.next_seq();
  const auto& c = sequencer_.counters();
  s->sequence = {c.released, c.duplicates, c.lost, c.reordered};
  if (pipeline_) {
    const auto d = pipeline_->diagnostics();
    s->samples_in = d.samples_in;
    s->samples_dropped = d.samples_dropped;
    s->pipeline = d;
  } else if (auto previous = status_.load()) {
    s->samples_in = previous->samples_in;
    s->samples_dropped = previous->samples_dropped;
  }
  s->positions = positions_;
  s->last_position = last_position_;
  s->mode = mode_;
  s->calibration_revision = calibration_revision_;
  s->last_seen_unix_s = last_seen_unix_s_;
  s->site = site_;
  status_.store(std::move(s));
}

}  // namespace pdr::server

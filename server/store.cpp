#include "server/store.hpp"

#include <spdlog/spdlog.h>
#include <sqlite3.h>
#include <algorithm>
#include <iterator>
#include <limits>

#include "server/clock.hpp"

namespace pdr::server {

namespace {

constexpr const char* kSchema = R"sql(
CREATE TABLE IF NOT EXISTS calibrations(
  user TEXT PRIMARY KEY, json TEXT NOT NULL, revision INTEGER NOT NULL, updated_unix_s REAL NOT NULL);
CREATE TABLE IF NOT EXISTS tracks(
  id INTEGER PRIMARY KEY, user TEXT NOT NULL, t_s REAL NOT NULL, event TEXT NOT NULL,
  stored_unix_s REAL NOT NULL DEFAULT 0, t_unix_s REAL);
CREATE INDEX IF NOT EXISTS tracks_by_user ON tracks(user, id);
CREATE TABLE IF NOT EXISTS snapshots(
  user TEXT PRIMARY KEY, json TEXT NOT NULL, updated_unix_s REAL NOT NULL);
CREATE TABLE IF NOT EXISTS pipeline_states(
  user TEXT PRIMARY KEY, state BLOB NOT NULL, calibration_revision INTEGER NOT NULL, updated_unix_s REAL NOT NULL);
CREATE TABLE IF NOT EXISTS cursors(
  user TEXT PRIMARY KEY, phone_session TEXT NOT NULL, device TEXT NOT NULL, next_seq INTEGER NOT NULL,
  released INTEGER NOT NULL, duplicates INTEGER NOT NULL, lost INTEGER NOT NULL, reordered INTEGER NOT NULL,
  positions INTEGER NOT NULL, updated_unix_s REAL NOT NULL);
CREATE TABLE IF NOT EXISTS sites(
  id TEXT PRIMARY KEY, json TEXT NOT NULL, updated_unix_s REAL NOT NULL);
CREATE TABLE IF NOT EXISTS learnt_hard_irons(
  user TEXT NOT NULL, device TEXT NOT NULL, x_ut REAL NOT NULL, y_ut REAL NOT NULL, z_ut REAL NOT NULL,
  updated_unix_s REAL NOT NULL, PRIMARY KEY(user, device));
)sql";

void check(sqlite3* db, int rc, const char* what) {
  if (rc != SQLITE_OK && rc != SQLITE_DONE && rc != SQLITE_ROW) {
    throw StoreError(std::string(what) + ": " + (db ? sqlite3_errmsg(db) : sqlite3_errstr(rc)));
  }
}

void exec(sqlite3* db, const char* sql) {
  char* message = nullptr;
  const int rc = sqlite3_exec(db, sql, nullptr, nullptr, &message);
  if (rc != SQLITE_OK) {
    std::string text = message ? message : sqlite3_errstr(rc);
    sqlite3_free(message);
    throw StoreError(std::string("sqlite: ") + text + " in: " + sql);
  }
}

// A prepared statement that finalizes itself.
class Statement {
 public:
  Statement(sqlite3* db, const char* sql) : db_(db) {
    check(db, sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr), sql);
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& bind(int i, const std::string& v) {
    check(db_, sqlite3_bind_text(stmt_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT), "bind");
    return *this;
  }
  Statement& bind_blob(int i, const std::string& v) {
    check(db_, sqlite3_bind_blob64(stmt_, i, v.data(), v.size(), SQLITE_TRANSIENT), "bind");
    return *this;
  }
  Statement& bind(int i, double v) {
    check(db_, sqlite3_bind_double(stmt_, i, v), "bind");
    return *this;
  }
  Statement& bind(int i, std::int64_t v) {
    check(db_, sqlite3_bind_int64(stmt_, i, v), "bind");
    return *this;
  }
  /// true while there is a row.
  bool step() {
    const int rc = sqlite3_step(stmt_);
    check(db_, rc, "step");
    return rc == SQLITE_ROW;
  }
  void reset() {
    sqlite3_reset(stmt_);
    sqlite3_clear_bindings(stmt_);
  }
  std::string text(int col) const {
    const auto* p = reinterpret_cast<const char*>(sqlite3_column_text(stmt_, col));
    return p ? std::string(p, static_cast<std::size_t>(sqlite3_column_bytes(stmt_, col))) : std::string();
  }
  std::string blob(int col) const {
    const auto* p = static_cast<const char*>(sqlite3_column_blob(stmt_, col));
    return p ? std::string(p, static_cast<std::size_t>(sqlite3_column_bytes(stmt_, col))) : std::string();
  }
  double real(int col) const { return sqlite3_column_double(stmt_, col); }
  bool null(int col) const { return sqlite3_column_type(stmt_, col) == SQLITE_NULL; }
  std::int64_t integer(int col) const { return sqlite3_column_int64(stmt_, col); }

 private:
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
};

sqlite3* open_db(const std::filesystem::path& file, int extra_flags, Durability durability) {
  sqlite3* db = nullptr;
  const int rc = sqlite3_open_v2(file.c_str(), &db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | extra_flags, nullptr);
  if (rc != SQLITE_OK) {
    std::string message = db ? sqlite3_errmsg(db) : sqlite3_errstr(rc);
    sqlite3_close(db);
    throw StoreError("cannot open " + file.string() + ": " + message);
  }
  // Two connections write (group commits and calibration uploads): wait for each other.
  sqlite3_busy_timeout(db, 5000);
  // WAL: readers never block the writer. NORMAL: a commit survives the process being killed
  // (it is in the OS's cache once COMMIT returns); only a power cut can lose the last ones.
  // FULL syncs the WAL at every commit, so a power cut loses nothing acknowledged.
  exec(db, "PRAGMA journal_mode=WAL; PRAGMA foreign_keys=ON;");
  exec(db, durability == Durability::power_loss ? "PRAGMA synchronous=FULL;" : "PRAGMA synchronous=NORMAL;");
  return db;
}

// A database from before tracks had stored_unix_s gets it, its points dated now: retention
// counts from the upgrade, never from 1970. One from before t_unix_s gets the column empty:
// its points had no UTC.
void migrate(sqlite3* db) {
  bool dated = false;
  bool timed = false;
  {
    Statement columns(db, "PRAGMA table_info(tracks)");
    while (columns.step()) {
      dated |= columns.text(1) == "stored_unix_s";
      timed |= columns.text(1) == "t_unix_s";
    }
  }
  if (!timed) exec(db, "ALTER TABLE tracks ADD COLUMN t_unix_s REAL");
  if (!dated) {
    exec(db, "ALTER TABLE tracks ADD COLUMN stored_unix_s REAL NOT NULL DEFAULT 0");
    Statement date(db, "UPDATE tracks SET stored_unix_s = ?1");
    date.bind(1, unix_now_s()).step();
  }
  exec(db, "CREATE INDEX IF NOT EXISTS tracks_by_age ON tracks(stored_unix_s)");
}

}  // namespace

Store::Store(const std::filesystem::path& data_dir, std::chrono::milliseconds commit_interval, Durability durability,
             double retention_days)
    : commit_interval_(commit_interval), retention_days_(retention_days) {
  std::error_code ec;
  std::filesystem::create_directories(data_dir, ec);
  if (ec) throw StoreError("cannot create data directory " + data_dir.string() + ": " + ec.message());
  const auto file = data_dir / "pdrd.sqlite3";
  writer_db_ = open_db(file, SQLITE_OPEN_NOMUTEX, durability);
  try {
    exec(writer_db_, kSchema);
    migrate(writer_db_);
    reader_db_ = open_db(file, SQLITE_OPEN_FULLMUTEX, durability);
  } catch (...) {
    sqlite3_close(writer_db_);
    throw;
  }
  if (retention_days_ > 0) purge(unix_now_s() - retention_days_ * 86400);  // at once, before any write
  writer_ = std::thread([this] { writer_loop(); });
}

Store::~Store() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  writer_.join();
  sqlite3_close(reader_db_);
  sqlite3_close(writer_db_);
}

void Store::submit(Write write) {
  bool first;
  {
    std::lock_guard lock(mutex_);
    first = queue_.empty();
    queue_.push_back(std::move(write));
    ++submitted_;
  }
  // Only the first write of a commit wakes the writer; it then sleeps out the commit interval.
  // Waking it for every write would cost a context switch per batch and gain nothing.
  if (first) wake_.notify_one();
}

void Store::flush() {
  std::unique_lock lock(mutex_);
  const std::uint64_t target = submitted_;
  // The attempt under way may have started before the call: the one after it holds its writes.
  const std::uint64_t attempts = attempts_;
  wake_.notify_one();
  committed_.wait(lock, [&] { return done_ >= target || attempts_ >= attempts + 2; });
}

void Store::writer_loop() {
  std::vector<Write> batch;  // what the next transaction holds: a failed one's writes first
  auto retry_delay = commit_interval_;
  auto next_purge = std::chrono::steady_clock::now() + kPurgeInterval;  // the first ran at the opening
  std::unique_lock lock(mutex_);
  for (;;) {
    const auto work = [&] { return stopping_ || !queue_.empty() || !batch.empty(); };
    if (retention_days_ > 0) {
      wake_.wait_until(lock, next_purge, work);
      // Due whether or not writes are waiting: a busy store purges as well.
      if (std::chrono::steady_clock::now() >= next_purge) {
        lock.unlock();
        purge(unix_now_s() - retention_days_ * 86400);
        lock.lock();
        next_purge = std::chrono::steady_clock::now() + kPurgeInterval;
        continue;
      }
    } else {
      wake_.wait(lock, work);
    }
    if (queue_.empty() && batch.empty()) return;  // stopping and nothing left
    // Group commit: gather what arrives within one interval into one transaction. After a
    // failure, wait longer each time (up to a second): the disk needs someone to free it.
    const auto wait = batch.empty() ? commit_interval_ : retry_delay;
    if (!stopping_) wake_.wait_for(lock, wait, [&] { return stopping_; });
    const bool last_try = stopping_;
    std::move(queue_.begin(), queue_.end(), std::back_inserter(batch));
    queue_.clear();
    lock.unlock();
    const bool ok = commit(batch);
    failing_.store(!ok, std::memory_order_relaxed);
    if (ok || last_try) run_callbacks(batch, ok);
    lock.lock();
    ++attempts_;
    if (ok || last_try) {
      done_ += batch.size();
      batch.clear();
      retry_delay = commit_interval_;
    } else {
      retry_delay = std::min<std::chrono::milliseconds>(std::max(retry_delay * 2, std::chrono::milliseconds(10)),
                                                        std::chrono::seconds(1));
    }
    committed_.notify_all();
  }
}

void Store::purge(double cutoff_unix_s) {
  std::uint64_t rows = 0;
  try {
    exec(writer_db_, "BEGIN IMMEDIATE");
    try {
      for (const char* sql :
           {"DELETE FROM tracks WHERE stored_unix_s < ?1", "DELETE FROM snapshots WHERE updated_unix_s < ?1",
            "DELETE FROM pipeline_states WHERE updated_unix_s < ?1", "DELETE FROM cursors WHERE updated_unix_s < ?1"}) {
        Statement purge(writer_db_, sql);
        purge.bind(1, cutoff_unix_s).step();
        rows += static_cast<std::uint64_t>(sqlite3_changes(writer_db_));
      }
      exec(writer_db_, "COMMIT");
    } catch (...) {
      sqlite3_exec(writer_db_, "ROLLBACK", nullptr, nullptr, nullptr);
      throw;
    }
  } catch (const std::exception& e) {
    spdlog::error("store: retention purge failed (tried again at the next one): {}", e.what());
    return;
  }
  if (rows > 0) spdlog::info("store: retention-days {}: {} rows older than it deleted", retention_days_, rows);
  std::lock_guard lock(mutex_);
  stats_.purged += rows;
}

void Store::run_callbacks(std::vector<Write>& writes, bool committed) {
  for (Write& w : writes) {
    if (w.on_commit) w.on_commit(committed);
  }
}

bool Store::commit(const std::vector<Write>& writes) {
  bool ok = true;
  std::size_t rows = 0;
  try {
    exec(writer_db_, "BEGIN IMMEDIATE");
    try {
      Statement insert(writer_db_,
                       "INSERT INTO tracks(user, t_s, event, stored_unix_s, t_unix_s) VALUES(?1, ?2, ?3, ?4, ?5)");
      Statement snapshot(
          writer_db_,
          "INSERT INTO snapshots(user, json, updated_unix_s) VALUES(?1, ?2, ?3) "
          "ON CONFLICT(user) DO UPDATE SET json = excluded.json, updated_unix_s = excluded.updated_unix_s");
      Statement whole(writer_db_,
                      "INSERT INTO pipeline_states(user, state, calibration_revision, updated_unix_s) "
                      "VALUES(?1, ?2, ?3, ?4) ON CONFLICT(user) DO UPDATE SET state = excluded.state, "
                      "calibration_revision = excluded.calibration_revision, updated_unix_s = excluded.updated_unix_s");
      Statement stale(writer_db_, "DELETE FROM pipeline_states WHERE user = ?1");
      Statement cursor(writer_db_,
                       "INSERT INTO cursors(user, phone_session, device, next_seq, released, duplicates, lost, "
                       "reordered, positions, updated_unix_s) VALUES(?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10) "
                       "ON CONFLICT(user) DO UPDATE SET phone_session = excluded.phone_session, "
                       "device = excluded.device, next_seq = excluded.next_seq, released = excluded.released, "
                       "duplicates = excluded.duplicates, lost = excluded.lost, reordered = excluded.reordered, "
                       "positions = excluded.positions, updated_unix_s = excluded.updated_unix_s");
      Statement learnt(writer_db_,
                       "INSERT INTO learnt_hard_irons(user, device, x_ut, y_ut, z_ut, updated_unix_s) "
                       "VALUES(?1, ?2, ?3, ?4, ?5, ?6) ON CONFLICT(user, device) DO UPDATE SET x_ut = excluded.x_ut, "
                       "y_ut = excluded.y_ut, z_ut = excluded.z_ut, updated_unix_s = excluded.updated_unix_s");
      const double now = unix_now_s();
      for (const Write& w : writes) {
        if (w.erase_user) {
          for (const char* sql :
               {"DELETE FROM tracks WHERE user = ?1", "DELETE FROM calibrations WHERE user = ?1",
                "DELETE FROM snapshots WHERE user = ?1", "DELETE FROM pipeline_states WHERE user = ?1",
                "DELETE FROM cursors WHERE user = ?1", "DELETE FROM learnt_hard_irons WHERE user = ?1"}) {
            Statement erase(writer_db_, sql);
            erase.bind(1, w.user).step();
          }
        }
        for (const TrackPoint& p : w.track) {
          insert.bind(1, w.user).bind(2, p.t_s).bind(3, p.event_json).bind(4, now);
          if (p.t_unix_s) insert.bind(5, *p.t_unix_s);  // else NULL, as reset() left it
          insert.step();
          insert.reset();
          ++rows;
        }
        if (const auto& snap = w.snapshot) {
          snapshot.bind(1, w.user).bind(2, snap->json).bind(3, now).step();
          snapshot.reset();
          ++rows;
          if (snap->state) {
            whole.bind(1, w.user).bind_blob(2, *snap->state).bind(3, snap->calibration_revision).bind(4, now).step();
            whole.reset();
          } else {
            stale.bind(1, w.user).step();
            stale.reset();
          }
        }
        if (const auto& c = w.cursor) {
          // seq is at most 2^53 - 1 (protocol::kMaxSeq) and counters stay below it: int64 holds them.
          auto i = [](std::uint64_t v) { return static_cast<std::int64_t>(v); };
          cursor.bind(1, w.user)
              .bind(2, c->phone_session)
              .bind(3, c->device)
              .bind(4, i(c->next_seq))
              .bind(5, i(c->released))
              .bind(6, i(c->duplicates))
              .bind(7, i(c->lost))
              .bind(8, i(c->reordered))
              .bind(9, i(c->positions))
              .bind(10, now)
              .step();
          cursor.reset();
          ++rows;
        }
        if (const auto& l = w.learnt) {
          learnt.bind(1, w.user)
              .bind(2, l->device)
              .bind(3, l->offset_ut[0])
              .bind(4, l->offset_ut[1])
              .bind(5, l->offset_ut[2])
              .bind(6, now)
              .step();
          learnt.reset();
          ++rows;
        }
      }
      exec(writer_db_, "COMMIT");
    } catch (...) {
      sqlite3_exec(writer_db_, "ROLLBACK", nullptr, nullptr, nullptr);
      throw;
    }
  } catch (const std::exception& e) {
    ok = false;
    spdlog::error("store: commit of {} writes failed: {}", writes.size(), e.what());
  }
  std::lock_guard lock(mutex_);
  if (ok) {
    ++stats_.commits;
    stats_.rows += rows;
  } else {
    ++stats_.failures;
  }
  return ok;
}

std::int64_t Store::put_calibration(const std::string& user, const std::string& json) {
  Statement upsert(reader_db_,
                   "INSERT INTO calibrations(user, json, revision, updated_unix_s) VALUES(?1, ?2, 1, ?3) "
                   "ON CONFLICT(user) DO UPDATE SET json = excluded.json, revision = revision + 1, "
                   "updated_unix_s = excluded.updated_unix_s RETURNING revision");
  upsert.bind(1, user).bind(2, json).bind(3, unix_now_s());
  if (!upsert.step()) throw StoreError("calibration upsert returned no revision");
  const std::int64_t revision = upsert.integer(0);
  while (upsert.step()) {
  }
  return revision;
}

void Store::put_site(const std::string& id, const std::string& json) {
  Statement upsert(reader_db_,
                   "INSERT INTO sites(id, json, updated_unix_s) VALUES(?1, ?2, ?3) "
                   "ON CONFLICT(id) DO UPDATE SET json = excluded.json, updated_unix_s = excluded.updated_unix_s");
  upsert.bind(1, id).bind(2, json).bind(3, unix_now_s()).step();
}

bool Store::delete_site(const std::string& id) {
  Statement erase(reader_db_, "DELETE FROM sites WHERE id = ?1");
  erase.bind(1, id).step();
  return sqlite3_changes(reader_db_) > 0;
}

std::vector<std::pair<std::string, std::string>> Store::sites() {
  Statement q(reader_db_, "SELECT id, json FROM sites ORDER BY id");
  std::vector<std::pair<std::string, std::string>> out;
  while (q.step()) out.emplace_back(q.text(0), q.text(1));
  return out;
}

std::optional<StoredCalibration> Store::calibration(const std::string& user) {
  Statement q(reader_db_, "SELECT json, revision FROM calibrations WHERE user = ?1");
  q.bind(1, user);
  if (!q.step()) return std::nullopt;
  return StoredCalibration{q.text(0), q.integer(1)};
}

std::optional<std::string> Store::snapshot(const std::string& user) {
  Statement q(reader_db_, "SELECT json FROM snapshots WHERE user = ?1");
  q.bind(1, user);
  if (!q.step()) return std::nullopt;
  return q.text(0);
}

std::optional<StoredSnapshot> Store::pipeline_state(const std::string& user) {
  Statement q(reader_db_, "SELECT state, calibration_revision FROM pipeline_states WHERE user = ?1");
  q.bind(1, user);
  if (!q.step()) return std::nullopt;
  return StoredSnapshot{{}, q.blob(0), q.integer(1)};
}

namespace {

constexpr const char* kCursorColumns =
    "SELECT user, phone_session, device, next_seq, released, duplicates, lost, reordered, positions, updated_unix_s "
    "FROM cursors";

PhoneCursor cursor_of(const Statement& q) {
  auto u = [&](int col) { return static_cast<std::uint64_t>(std::max<std::int64_t>(0, q.integer(col))); };
  return PhoneCursor{q.text(1), q.text(2), u(3), u(4), u(5), u(6), u(7), u(8), q.real(9)};
}

}  // namespace

std::optional<PhoneCursor> Store::cursor(const std::string& user) {
  Statement q(reader_db_, (std::string(kCursorColumns) + " WHERE user = ?1").c_str());
  q.bind(1, user);
  if (!q.step()) return std::nullopt;
  return cursor_of(q);
}

std::vector<std::pair<std::string, PhoneCursor>> Store::cursors() {
  Statement q(reader_db_, (std::string(kCursorColumns) + " ORDER BY user").c_str());
  std::vector<std::pair<std::string, PhoneCursor>> out;
  while (q.step()) out.emplace_back(q.text(0), cursor_of(q));
  return out;
}

std::vector<LearntHardIron> Store::learnt_hard_irons(const std::string& user) {
  Statement q(reader_db_,
              "SELECT device, x_ut, y_ut, z_ut, updated_unix_s FROM learnt_hard_irons WHERE user = ?1 ORDER BY device");
  q.bind(1, user);
  std::vector<LearntHardIron> out;
  while (q.step()) out.push_back({q.text(0), {q.real(1), q.real(2), q.real(3)}, q.real(4)});
  return out;
}

std::optional<LearntHardIron> Store::learnt_hard_iron(const std::string& user, const std::string& device) {
  for (auto& l : learnt_hard_irons(user)) {
    if (l.device == device) return l;
  }
  return std::nullopt;
}

std::optional<TrackPoint> Store::last_point(const std::string& user) {
  Statement q(reader_db_, "SELECT id, t_s, event FROM tracks WHERE user = ?1 ORDER BY id DESC LIMIT 1");
  q.bind(1, user);
  if (!q.step()) return std::nullopt;
  return TrackPoint{q.integer(0), q.real(1), q.text(2)};
}

std::vector<TrackPoint> Store::track(const std::string& user, std::int64_t since_id, std::size_t limit,
                                     const TimeRange& range) {
  Statement q(reader_db_, range.bounded() ? "SELECT id, t_s, event, t_unix_s FROM tracks WHERE user = ?1 AND id > ?2 "
                                            "AND t_unix_s >= ?4 AND t_unix_s < ?5 ORDER BY id LIMIT ?3"
                                          : "SELECT id, t_s, event, t_unix_s FROM tracks WHERE user = ?1 AND id > ?2 "
                                            "ORDER BY id LIMIT ?3");
  q.bind(1, user).bind(2, since_id).bind(3, static_cast<std::int64_t>(limit));
  if (range.bounded()) {
    q.bind(4, range.from_unix_s.value_or(-std::numeric_limits<double>::max()));
    q.bind(5, range.to_unix_s.value_or(std::numeric_limits<double>::max()));
  }
  std::vector<TrackPoint> out;
  while (q.step()) {
    out.push_back({q.integer(0), q.real(1), q.text(2), q.null(3) ? std::nullopt : std::optional<double>(q.real(3))});
  }
  return out;
}

Store::Stats Store::stats() {
  std::lock_guard lock(mutex_);
  Stats s = stats_;
  s.queued = queue_.size();
  return s;
}

}  // namespace pdr::server

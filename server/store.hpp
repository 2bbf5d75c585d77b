#pragma once
// pdrd's durable state: one SQLite database (WAL mode) in the data directory holding user
// calibrations, tracks (every position event) and session snapshots.
//
// Two connections. Hot path: tracks and snapshots go through submit() to a writer thread that
// commits everything submitted within one commit interval in one transaction (group commit)
// and only then runs the callbacks, so an ack sent from a callback means "on disk": a
// killed daemon loses nothing it acknowledged. A transaction that fails (a full disk) is kept
// and tried again, in order, until it commits; meanwhile failing() is true, so that the
// sessions refuse new batches rather than pile them up. Cold path (REST, session start): synchronous
// reads and calibration writes on a second connection, serialized by SQLite itself.

#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

struct sqlite3;

namespace pdr::server {

/// One stored position: the push event's JSON (protocol::serialize_event). `id` grows with
/// every point stored (any user): the cursor for reading a track in pages.
struct TrackPoint {
  std::int64_t id = 0;  // set by the store
  double t_s = 0;       // phone's sensor clock
  std::string event_json;
  std::optional<double> t_unix_s{};  // UTC of the position where pdrd could map the phone's clock
};

/// A span of UTC, from inclusive to `to` exclusive (so consecutive spans share no point); an
/// unset end is open.
struct TimeRange {
  std::optional<double> from_unix_s;
  std::optional<double> to_unix_s;
  bool bounded() const { return from_unix_s || to_unix_s; }
};

struct StoredCalibration {
  std::string json;           // as uploaded (validated)
  std::int64_t revision = 0;  // 1 for the first upload of a user, +1 each time
};

/// Where a user's phone session stands after a batch. Stored in the same transaction as the
/// batch's positions, so that after a crash the next expected seq is the one the phone was
/// acknowledged up to: a batch it re-sends is known as a duplicate, not processed twice.
struct PhoneCursor {
  std::string phone_session;
  std::string device;
  std::uint64_t next_seq = 0;
  std::uint64_t released = 0;  // the sequencer's counters of this phone session
  std::uint64_t duplicates = 0;
  std::uint64_t lost = 0;
  std::uint64_t reordered = 0;
  std::uint64_t positions = 0;  // positions stored for the user
  double updated_unix_s = 0;    // when it was committed (set by the store)
};

/// The hard iron one phone of a user taught the gyroscope estimate (core/gyro_hard_iron),
/// kept per device so that the phone's next session, after the user streamed from another
/// one, starts from it.
struct LearntHardIron {
  std::string device;
  std::array<double, 3> offset_ut{0, 0, 0};
  double updated_unix_s = 0;  // set by the store
};

/// A user's saved walk. `json` (Pipeline::snapshot) goes with every batch that gives a
/// position, so that after a crash the walk goes on from the last one stored. `state`
/// (Pipeline::state, the whole pipeline) is set only by a clean stop, so that a restart resumes
/// the very same track; any later snapshot deletes it, as it no longer is where the walk stands.
struct StoredSnapshot {
  std::string json;
  std::optional<std::string> state;       // bytes
  std::int64_t calibration_revision = 0;  // of the calibration the state was made with
};

/// What a commit survives (SQLite's `synchronous`, in WAL mode).
enum class Durability {
  process_crash,  // NORMAL: a kill -9 of pdrd loses nothing acknowledged; an OS crash or
                  // power cut may lose the last commits
  power_loss,     // FULL: every commit is synced to the disk before its ack; slower
};

/// Thrown for a database that cannot be opened or written.
struct StoreError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class Store {
 public:
  /// Opens (creating if needed) `data_dir`/pdrd.sqlite3 and starts the writer thread.
  /// `retention_days` > 0: as it opens and every kPurgeInterval after, the store deletes
  /// the track points stored, and the snapshots, pipeline states and cursors last written,
  /// longer ago than that (calibrations, which hold no position, stay).
  Store(const std::filesystem::path& data_dir, std::chrono::milliseconds commit_interval,
        Durability durability = Durability::process_crash, double retention_days = 0);
  static constexpr std::chrono::hours kPurgeInterval{1};
  /// Commits everything submitted, then closes.
  ~Store();
  Store(const Store&) = delete;
  Store& operator=(const Store&) = delete;

  /// One batch's results for one user.
  struct Write {
    std::string user;
    std::vector<TrackPoint> track;
    std::optional<StoredSnapshot> snapshot;  // replaces the user's snapshot when set
    std::optional<PhoneCursor> cursor;       // replaces the user's cursor when set
    /// Runs on the writer thread once the transaction committed (true), or at shutdown
    /// with the store still failing (false).
    std::function<void(bool committed)> on_commit;
    std::optional<LearntHardIron> learnt;  // replaces the user's for that device when set
    /// Deletes everything stored of the user (track, calibration, snapshots, cursor, learnt
    /// hard irons) before this write's own rows, in its order among the writes.
    bool erase_user = false;
  };
  void submit(Write write);
  /// Blocks until everything submitted before the call is committed (or, while the store
  /// is failing, tried once more).
  void flush();
  /// True from a failed commit until the next one that succeeds. Any thread.
  bool failing() const { return failing_.load(std::memory_order_relaxed); }

  std::int64_t put_calibration(const std::string& user, const std::string& json);
  std::optional<StoredCalibration> calibration(const std::string& user);
  /// Sites (protocol/site_json's document), by id: written at once, as calibrations are.
  void put_site(const std::string& id, const std::string& json);
  /// false when there was no such site.
  bool delete_site(const std::string& id);
  std::vector<std::pair<std::string, std::string>> sites();
  std::optional<std::string> snapshot(const std::string& user);
  /// The whole pipeline state a clean stop saved, while no snapshot has replaced it (`json`
  /// left empty: snapshot() reads that).
  std::optional<StoredSnapshot> pipeline_state(const std::string& user);
  std::optional<PhoneCursor> cursor(const std::string& user);
  /// Every user with a cursor, by user id.
  std::vector<std::pair<std::string, PhoneCursor>> cursors();
  /// What each of the user's phones taught the gyroscope estimate, by device.
  std::vector<LearntHardIron> learnt_hard_irons(const std::string& user);
  std::optional<LearntHardIron> learnt_hard_iron(const std::string& user, const std::string& device);
  /// The user's last stored point.
  std::optional<TrackPoint> last_point(const std::string& user);
  /// The user's points with id > since_id, in the order they were stored, at most `limit`;
  /// with a bounded `range`, only the points whose UTC lies in it (a point without UTC never does).
  std::vector<TrackPoint> track(const std::string& user, std::int64_t since_id, std::size_t limit,
                                const TimeRange& range = {});

  struct Stats {
    std::uint64_t commits = 0;
    std::uint64_t rows = 0;
    std::uint64_t failures = 0;  // transactions that failed (logged; their callbacks still run)
    std::size_t queued = 0;      // writes waiting for the next commit
    std::uint64_t purged = 0;    // rows deleted for being older than retention-days
  };
  Stats stats();

 private:
  void writer_loop();
  /// True when `writes` committed; on failure nothing of them is in the database.
  bool commit(const std::vector<Write>& writes);
  static void run_callbacks(std::vector<Write>& writes, bool committed);
  /// Deletes what retention-days no longer keeps (stored before `cutoff_unix_s`).
  void purge(double cutoff_unix_s);

  std::chrono::milliseconds commit_interval_;
  const double retention_days_;
  sqlite3* writer_db_ = nullptr;  // writer thread only
  sqlite3* reader_db_ = nullptr;  // opened FULLMUTEX: any thread

  std::mutex mutex_;
  std::condition_variable wake_;
  std::condition_variable committed_;
  std::vector<Write> queue_;
  std::uint64_t submitted_ = 0;  // writes ever submitted
  std::uint64_t done_ = 0;       // writes ever committed (or given up at shutdown)
  std::uint64_t attempts_ = 0;   // transactions tried
  bool stopping_ = false;
  std::atomic<bool> failing_{false};
  Stats stats_;
  std::thread writer_;
};

}  // namespace pdr::server

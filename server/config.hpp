#pragma once
// pdrd's settings. Precedence: built-in default < config file < environment (PDRD_<NAME>,
// e.g. PDRD_DATA_DIR) < command-line flag (--data-dir). deploy/pdrd.conf documents each.

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/local_frame.hpp"

namespace pdr::server {

struct Config {
  // Network. Loopback by default: nothing outside this machine reaches pdrd until it is told.
  std::string listen_address = "127.0.0.1";
  std::uint16_t port = 8780;      // HTTP: REST, /metrics, WebSocket ingest and subscribe; 0 = any free port
  std::uint16_t udp_port = 8781;  // UDP ingest; 0 = any free port
  std::string port_file;  // if set, "http=<port> udp=<port> hyperimu=<port or 0>" is written there once listening
  unsigned threads = 0;   // I/O and pipeline threads; 0 = one per core
  // TLS: with both set (PEM files), `port` serves HTTPS and WSS beside plain HTTP and WS, told
  // apart by the client's first bytes. Read at start.
  std::string tls_certificate;  // the certificate chain, the server's first
  std::string tls_key;          // its private key, unencrypted

  // Authentication. Empty lists allow anyone, which pdrd accepts only on a loopback address.
  std::vector<std::string> phone_tokens;      // may send samples
  std::vector<std::string> dashboard_tokens;  // may subscribe and read the REST API
  std::string admin_token;                    // may write through the REST API (and read)
  // TOKEN=USER entries: that phone token may stream only for the users listed with it (one
  // entry per user); a phone token with no entry may stream for any user.
  std::vector<std::string> phone_token_users;

  // Storage.
  std::string data_dir = "pdrd-data";  // SQLite database pdrd.sqlite3 lives here
  unsigned commit_interval_ms = 20;    // group commit: acks wait at most this long for the disk
  double snapshot_interval_s = 10;     // a walking session's state is saved at least this often
  // What a commit survives: "normal" a kill of pdrd, "full" also an OS crash or power cut.
  std::string store_synchronous = "normal";
  // Personal location data is kept this many days (track points, snapshots, cursors), then
  // deleted within the hour; 0: kept until DELETE /v1/users/{id}.
  unsigned retention_days = 0;

  // Sessions.
  double session_idle_timeout_s = 300;  // no samples for this long: snapshot, free the pipeline
  unsigned reorder_window = 16;         // UDP batches held while waiting for a missing one
  // A phone session's seq may jump at most this far ahead of the next expected one; a batch
  // further ahead is refused (seq_out_of_window), so one absurd seq cannot void the session.
  unsigned max_seq_jump = 10000;
  // One phone session streams for a user at a time. Another takes over at once when it comes
  // from the same device (the app restarted), else once the current one has sent nothing for
  // this long; until then its batches are refused (user_busy).
  double phone_takeover_s = 10;
  // Users whose pipeline is in memory (each holds about half a megabyte); a batch that would
  // make one more live is refused (too_many_users) until an idle one is freed.
  unsigned max_users = 2000;
  // Of those, how many one phone token may have live (0: max-users). With a token per phone,
  // a leaked one cannot take every slot; one token shared by every phone needs max-users.
  unsigned max_users_per_token = 0;
  unsigned max_known_users = 100000;  // users pdrd keeps a (small) session for since it started

  // Limits on every connection.
  double read_timeout_s = 30;              // HTTP request read; WebSocket handshake and idle ping
  unsigned http_body_limit_bytes = 65536;  // REST request bodies
  unsigned ack_queue_limit = 64;           // unacknowledged batches per phone before reading pauses
  unsigned subscriber_queue_limit = 256;   // queued per dashboard; beyond: latest position per user only
  unsigned track_page_limit = 10000;       // points per GET .../track response

  // Where the site's local frame (east/north metres, the frame resets are given in) sits on
  // the globe, for GeoJSON tracks in WGS-84. Unset: tracks are served as JSON only.
  std::optional<GeoPoint> geo_origin;
  // ID=FILE: sites (protocol/site_json.hpp's layout: a georeference and floor plans) loaded at
  // start, replacing a stored site of that id; more come over PUT /v1/sites/{id}.
  std::vector<std::string> sites;
  // The site every user walks in unless a fix or a reset names another; empty: none.
  std::string default_site;
  // Users in a site are kept in the plan of their floor (core/matched_walk): what is pushed and
  // stored is the matched position, the pipeline's own beside it.
  bool map_match = true;
  // One storey, floor to floor, metres: how far the barometer's height goes for the floor to
  // change (core/floor_tracker).
  double floor_height_m = 3.0;
  // Metres: a phone app's own location (Sensor Logger's location sensor: GNSS outdoors) is
  // taken as a position fix when its accuracy is this or better; 0: never.
  double location_fix_accuracy_m = 10;
  // A position fix beyond both its own and the walk's uncertainty (POST /v1/users/{id}/fix):
  // taken (the walk starts again on it), or left (core/position_fix).
  bool take_inconsistent_fixes = true;

  // Phone apps (protocol/PHONE_APPS.md). Sensor Logger posts to /v1/ingest/sensorlogger on `port`.
  std::vector<std::string> device_users;  // DEVICE=USER: the user an app's device walks as (default: its device id)
  std::uint16_t hyperimu_port = 0;        // HyperIMU over TCP (unauthenticated); 0 = off
  std::string hyperimu_format = "timestamp,accelerometer,gyroscope,magnetometer";  // fields of one line
  unsigned hyperimu_sampling_ms = 10;  // line spacing when the format has no timestamp
  // Per phone: "hyperimu-<address>=FIELD;FIELD;..." (';' between fields, the list being
  // comma-separated), for phones whose app sends other sensors than hyperimu-format says.
  std::vector<std::string> hyperimu_device_formats;
  std::vector<std::string> sensorserver_phones;  // USER@HOST:PORT of phones running SensorServer
  // Asked of each phone; one the phone lacks makes SensorServer refuse the connection.
  std::vector<std::string> sensorserver_types{"android.sensor.accelerometer", "android.sensor.gyroscope",
                                              "android.sensor.magnetic_field_uncalibrated"};
  double sensorserver_max_backoff_s = 30;  // reconnect delay doubles from 0.5 s up to this

  // MQTT: each position is published, retained, to mqtt-topic at this broker,
  // "mqtt://[USER[:PASSWORD]@]HOST[:PORT]" (port 1883 by default). Empty: off.
  std::string mqtt_url;
  std::string mqtt_topic = "pdrd/{user}";  // {user}: the walker's id

  // Motion-mode model file (written by `pdr train`; the project ships deploy/models/modes-default.json).
  // Empty: no recognition, every walk is taken as Walking with the phone held in front.
  std::string mode_model;

  std::string log_level = "info";  // trace, debug, info, warn, error, critical, off
};

/// A bad flag, file or value; the message names it.
struct ConfigError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// What the command line asked for.
struct CommandLine {
  Config config;
  bool help = false;
  bool print_config = false;
  bool version = false;
};

/// Reads --config FILE (if given), PDRD_* variables from `environment` (as environ: NAME=VALUE
/// strings, null-terminated) and the flags. Throws ConfigError.
CommandLine parse_command_line(int argc, const char* const* argv, const char* const* environment);

/// The user an app's device walks as: its device-users entry, else the device id itself.
std::string user_for_device(const Config& config, const std::string& device);
/// True when device-users has an entry for `device`.
bool device_listed(const Config& config, const std::string& device);
/// The HyperIMU line format of `device` ("hyperimu-<address>"): its hyperimu-device-formats
/// entry, else hyperimu-format; comma-separated fields, for protocol::parse_hyperimu_format.
std::string hyperimu_format_for(const Config& config, const std::string& device);

/// A sensorserver-phones entry, USER@HOST:PORT.
struct SensorServerPhone {
  std::string user;
  std::string host;
  std::uint16_t port = 8080;
};
/// Throws ConfigError naming the entry.
SensorServerPhone parse_sensor_server_phone(const std::string& entry);

/// An mqtt-url, taken apart.
struct MqttBroker {
  std::string host;
  std::uint16_t port = 1883;
  std::string username, password;  // empty: none
};
/// Throws ConfigError naming the setting.
MqttBroker parse_mqtt_url(const std::string& url);

/// `pdrd --help`.
std::string help_text();
/// Every setting and its effective value, in config file syntax (`pdrd --print-config`).
std::string format_config(const Config& config);
/// Throws ConfigError for combinations that cannot work or are unsafe (e.g. no tokens on a
/// non-loopback address).
void validate(const Config& config);

}  // namespace pdr::server

#include "server/config.hpp"

#include <algorithm>
#include <boost/asio/ip/address.hpp>
#include <charconv>
#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <sstream>

#include "protocol/hyperimu.hpp"
#include "protocol/sensor_server.hpp"
#include "protocol/wire_messages.hpp"

namespace pdr::server {

namespace {

// One row of the settings table: everything --help, --print-config, the file, the
// environment and the flags need to know about a setting.
struct Setting {
  const char* name;  // as in the file and after "--"; PDRD_ + upper case with '_' in the environment
  const char* help;
  std::function<void(Config&, const std::string&)> set;  // throws std::invalid_argument
  std::function<std::string(const Config&)> get;
};

template <class T>
T parse_integer(const std::string& text, T max = std::numeric_limits<T>::max()) {
  unsigned long long v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size() || text.empty() || v > max) {
    throw std::invalid_argument("expected an integer from 0 to " + std::to_string(max) + ", got '" + text + "'");
  }
  return static_cast<T>(v);
}

double parse_positive(const std::string& text, const char* unit) {
  double v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size() || text.empty() || !std::isfinite(v) || v <= 0) {
    throw std::invalid_argument(std::string("expected a positive number of ") + unit + ", got '" + text + "'");
  }
  return v;
}

std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    const auto b = item.find_first_not_of(" \t");
    if (b == std::string::npos) continue;
    out.push_back(item.substr(b, item.find_last_not_of(" \t") - b + 1));
  }
  return out;
}

std::string join_list(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& i : items) out += (out.empty() ? "" : ",") + i;
  return out;
}

std::optional<GeoPoint> parse_geo_point(const std::string& text) {
  if (text.empty()) return std::nullopt;
  const auto parts = split_list(text);
  double lat = 0, lon = 0;
  const auto number = [](const std::string& word, double& out) {
    const auto [end, ec] = std::from_chars(word.data(), word.data() + word.size(), out);
    return ec == std::errc() && end == word.data() + word.size() && std::isfinite(out);
  };
  if (parts.size() != 2 || !number(parts[0], lat) || !number(parts[1], lon) || std::abs(lat) > 90 ||
      std::abs(lon) > 180) {
    throw std::invalid_argument("expected 'latitude,longitude' in degrees (-90..90, -180..180), got '" + text + "'");
  }
  return GeoPoint{lat, lon};
}

std::string format_number(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

std::string format_geo_point(const std::optional<GeoPoint>& p) {
  if (!p) return "";
  std::ostringstream out;
  out.precision(10);
  out << p->lat_deg << "," << p->lon_deg;
  return out.str();
}

#define PDR_UINT(field, max)                                                                   \
  [](Config& c, const std::string& v) { c.field = parse_integer<decltype(c.field)>(v, max); }, \
      [](const Config& c) { return std::to_string(c.field); }
#define PDR_SECONDS(field)                                                         \
  [](Config& c, const std::string& v) { c.field = parse_positive(v, "seconds"); }, \
      [](const Config& c) { return format_number(c.field); }
#define PDR_STRING(field) [](Config& c, const std::string& v) { c.field = v; }, [](const Config& c) { return c.field; }
#define PDR_BOOL(field)                                                                                      \
  [](Config& c, const std::string& v) {                                                                      \
    if (v != "true" && v != "false") throw std::invalid_argument("expected true or false, got '" + v + "'"); \
    c.field = v == "true";                                                                                   \
  },                                                                                                         \
      [](const Config& c) { return std::string(c.field ? "true" : "false"); }
#define PDR_LIST(field) \
  [](Config& c, const std::string& v) { c.field = split_list(v); }, [](const Config& c) { return join_list(c.field); }

const std::vector<Setting>& settings() {
  static const std::vector<Setting> table{
      {"listen-address", "IP address to listen on (HTTP, WebSocket and UDP); 0.0.0.0 = all",
       PDR_STRING(listen_address)},
      {"port", "TCP port for HTTP/WebSocket; 0 = any free port", PDR_UINT(port, 65535)},
      {"udp-port", "UDP port for datagram ingest; 0 = any free port", PDR_UINT(udp_port, 65535)},
      {"port-file", "write 'http=<port> udp=<port> hyperimu=<port or 0>' to this file once listening (empty: don't)",
       PDR_STRING(port_file)},
      {"threads", "I/O and pipeline threads; 0 = one per core", PDR_UINT(threads, 1024)},
      {"tls-certificate",
       "PEM certificate chain: with tls-key, port also serves HTTPS and WSS (empty: plain HTTP and WS only)",
       PDR_STRING(tls_certificate)},
      {"tls-key", "PEM private key of tls-certificate, unencrypted", PDR_STRING(tls_key)},
      {"phone-tokens", "comma-separated tokens phones present to send samples (empty: anyone)", PDR_LIST(phone_tokens)},
      {"dashboard-tokens", "comma-separated tokens for subscribing and REST reads (empty: anyone)",
       PDR_LIST(dashboard_tokens)},
      {"admin-token", "token for REST writes: calibration, reset (empty: anyone)", PDR_STRING(admin_token)},
      {"phone-token-users",
       "comma-separated TOKEN=USER: that phone token may stream only for the users listed with it (others: any user)",
       PDR_LIST(phone_token_users)},
      {"data-dir", "directory of the SQLite database (created if missing)", PDR_STRING(data_dir)},
      {"commit-interval-ms", "group commit period: acks wait at most this long for the disk",
       PDR_UINT(commit_interval_ms, 10000)},
      {"snapshot-interval-s",
       "a walking session's pipeline state is saved with every batch that gives a position, and at least this often, "
       "seconds",
       PDR_SECONDS(snapshot_interval_s)},
      {"store-synchronous",
       "normal: a commit survives pdrd being killed; full: also an OS crash or power cut (slower commits)",
       PDR_STRING(store_synchronous)},
      {"retention-days",
       "days a user's track points, snapshots and cursor are kept, then deleted within the hour; 0 = until "
       "DELETE /v1/users/{id}",
       PDR_UINT(retention_days, 36500)},
      {"session-idle-timeout-s", "seconds without samples before a session is saved and freed",
       PDR_SECONDS(session_idle_timeout_s)},
      {"reorder-window", "UDP batches held while waiting for a missing one before it counts as lost",
       PDR_UINT(reorder_window, 4096)},
      {"max-seq-jump", "batches a phone session's seq may jump ahead of the next expected one; further ahead: refused",
       PDR_UINT(max_seq_jump, 1000000000)},
      {"phone-takeover-s",
       "seconds a user's phone session must be quiet before another phone's session may take the user over",
       PDR_SECONDS(phone_takeover_s)},
      {"max-users", "users with a live pipeline (about 0.5 MB each), at most; more are refused until one idles",
       PDR_UINT(max_users, 10000000)},
      {"max-users-per-token",
       "of the live users, how many one phone token may have (0: max-users); for tokens given per phone",
       PDR_UINT(max_users_per_token, 10000000)},
      {"max-known-users", "distinct users pdrd keeps a session for since it started, at most",
       PDR_UINT(max_known_users, 100000000)},
      {"read-timeout-s", "HTTP request read timeout and WebSocket idle timeout, seconds", PDR_SECONDS(read_timeout_s)},
      {"http-body-limit-bytes", "largest REST request body", PDR_UINT(http_body_limit_bytes, 16u << 20)},
      {"ack-queue-limit", "unacknowledged batches per phone connection before pdrd stops reading it",
       PDR_UINT(ack_queue_limit, 100000)},
      {"subscriber-queue-limit",
       "messages queued per dashboard before its positions coalesce per user and old events drop",
       PDR_UINT(subscriber_queue_limit, 100000)},
      {"track-page-limit", "points per GET /v1/users/{id}/track response", PDR_UINT(track_page_limit, 1000000)},
      {"geo-origin",
       "latitude,longitude (degrees, WGS-84) of the site's east/north origin, for GeoJSON tracks (empty: JSON only)",
       [](Config& c, const std::string& v) { c.geo_origin = parse_geo_point(v); },
       [](const Config& c) { return format_geo_point(c.geo_origin); }},
      {"sites", "comma-separated ID=FILE: site files (a georeference and a floor plan per floor) loaded at start",
       PDR_LIST(sites)},
      {"default-site", "the site every user walks in unless a fix or a reset names another (empty: none)",
       PDR_STRING(default_site)},
      {"map-match",
       "true or false: users in a site are kept in their floor's plan (a particle filter); the pipeline's own "
       "position goes beside the matched one",
       PDR_BOOL(map_match)},
      {"floor-height-m", "one storey, floor to floor, metres (1-20): the barometer's height change per floor",
       [](Config& c, const std::string& v) {
         c.floor_height_m = parse_positive(v, "metres");
         if (c.floor_height_m < 1 || c.floor_height_m > 20) {
           throw std::invalid_argument("expected 1 to 20 metres, got '" + v + "'");
         }
       },
       [](const Config& c) { return format_number(c.floor_height_m); }},
      {"location-fix-accuracy-m",
       "a phone app's own location (Sensor Logger's GNSS) is taken as a position fix when its accuracy is this "
       "many metres or better, at most every 10 s; 0: never",
       [](Config& c, const std::string& v) { c.location_fix_accuracy_m = v == "0" ? 0 : parse_positive(v, "metres"); },
       [](const Config& c) { return format_number(c.location_fix_accuracy_m); }},
      {"take-inconsistent-fixes",
       "true or false: a position fix beyond both its and the walk's uncertainty is taken (the walk starts again on "
       "it), or left",
       PDR_BOOL(take_inconsistent_fixes)},
      {"device-users", "comma-separated DEVICE=USER: the user a phone app's device walks as (default: its device id)",
       PDR_LIST(device_users)},
      {"hyperimu-port",
       "TCP port for HyperIMU's CSV stream, e.g. 8782 (no token: off loopback, only devices in device-users); 0 = off",
       PDR_UINT(hyperimu_port, 65535)},
      {"hyperimu-format",
       "fields of a HyperIMU line in the app's order: timestamp and mac (first, if sent), accelerometer, gyroscope, "
       "magnetometer, pressure, skipN",
       PDR_STRING(hyperimu_format)},
      {"hyperimu-device-formats",
       "comma-separated DEVICE=FIELD;FIELD;...: a phone's own hyperimu-format (DEVICE: hyperimu-<its address>)",
       PDR_LIST(hyperimu_device_formats)},
      {"hyperimu-sampling-ms", "HyperIMU's sampling period, ms: the line spacing when the format has no timestamp",
       PDR_UINT(hyperimu_sampling_ms, 60000)},
      {"sensorserver-phones", "comma-separated USER@HOST:PORT of phones running SensorServer; pdrd connects to them",
       PDR_LIST(sensorserver_phones)},
      {"sensorserver-types",
       "comma-separated Android sensor types asked of SensorServer phones (add android.sensor.pressure if they have a "
       "barometer)",
       PDR_LIST(sensorserver_types)},
      {"sensorserver-max-backoff-s", "longest wait between reconnection attempts to a SensorServer phone, seconds",
       PDR_SECONDS(sensorserver_max_backoff_s)},
      {"mqtt-url",
       "publish positions to this MQTT broker, mqtt://[USER[:PASSWORD]@]HOST[:PORT] (port 1883 by default; empty: "
       "off)",
       PDR_STRING(mqtt_url)},
      {"mqtt-topic",
       "topic of a user's positions, {user} standing for the id; e.g. owntracks/{user}/pdrd for OwnTracks readers",
       PDR_STRING(mqtt_topic)},
      {"mode-model", "motion-mode model file from `pdr train` (empty: no recognition, Walking/Holding assumed)",
       PDR_STRING(mode_model)},
      {"log-level", "trace, debug, info, warn, error, critical or off", PDR_STRING(log_level)},
  };
  return table;
}

#undef PDR_UINT
#undef PDR_SECONDS
#undef PDR_STRING
#undef PDR_LIST
#undef PDR_BOOL

const Setting& find_setting(const std::string& name, const std::string& source) {
  for (const auto& s : settings()) {
    if (name == s.name) return s;
  }
  throw ConfigError(source + ": unknown setting '" + name + "' (see pdrd --help)");
}

void apply(Config& config, const std::string& name, const std::string& value, const std::string& source) {
  const Setting& s = find_setting(name, source);
  try {
    s.set(config, value);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(source + ": " + name + ": " + e.what());
  }
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t\r") - b + 1);
}

void read_file(Config& config, const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError("cannot read config file " + path);
  std::string line;
  for (std::size_t number = 1; std::getline(in, line); ++number) {
    const std::string source = path + ":" + std::to_string(number);
    const std::string text = trim(line.substr(0, line.find('#')));
    if (text.empty()) continue;
    const auto eq = text.find('=');
    if (eq == std::string::npos) throw ConfigError(source + ": expected 'name = value'");
    apply(config, trim(text.substr(0, eq)), trim(text.substr(eq + 1)), source);
  }
}

std::string env_name(const std::string& setting) {
  std::string out = "PDRD_";
  for (char c : setting) out += c == '-' ? '_' : static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return out;
}

}  // namespace

CommandLine parse_command_line(int argc, const char* const* argv, const char* const* environment) {
  // Flags first, so that --config is known; they are applied last (they win).
  std::vector<std::pair<std::string, std::string>> flags;
  CommandLine out;
  std::string config_file;
  for (int i = 1; i < argc; ++i) {
    std::string word = argv[i];
    if (word == "--help" || word == "-h") {
      out.help = true;
      continue;
    }
    if (word == "--print-config") {
      out.print_config = true;
      continue;
    }
    if (word == "--version") {
      out.version = true;
      continue;
    }
    if (word.rfind("--", 0) != 0) throw ConfigError("unexpected argument '" + word + "' (see pdrd --help)");
    word = word.substr(2);
    std::string value;
    if (const auto eq = word.find('='); eq != std::string::npos) {
      value = word.substr(eq + 1);
      word = word.substr(0, eq);
    } else if (i + 1 < argc) {
      value = argv[++i];
    } else {
      throw ConfigError("--" + word + ": missing value");
    }
    if (word == "config") {
      config_file = value;
    } else {
      find_setting(word, "command line");
      flags.emplace_back(word, value);
    }
  }
  if (!config_file.empty()) read_file(out.config, config_file);
  for (const char* const* e = environment; e && *e; ++e) {
    const std::string entry = *e;
    const auto eq = entry.find('=');
    if (entry.rfind("PDRD_", 0) != 0 || eq == std::string::npos) continue;
    for (const auto& s : settings()) {
      if (env_name(s.name) == entry.substr(0, eq)) apply(out.config, s.name, entry.substr(eq + 1), entry.substr(0, eq));
    }
  }
  for (const auto& [name, value] : flags) apply(out.config, name, value, "--" + name);
  return out;
}

namespace {

// The entry "DEVICE=..." of a per-device list, or null.
const std::string* device_entry(const std::vector<std::string>& list, const std::string& device) {
  for (const auto& entry : list) {
    if (entry.size() > device.size() && entry.compare(0, device.size(), device) == 0 && entry[device.size()] == '=') {
      return &entry;
    }
  }
  return nullptr;
}

}  // namespace

std::string user_for_device(const Config& config, const std::string& device) {
  const std::string* entry = device_entry(config.device_users, device);
  return entry ? entry->substr(device.size() + 1) : device;
}

bool device_listed(const Config& config, const std::string& device) {
  return device_entry(config.device_users, device) != nullptr;
}

std::string hyperimu_format_for(const Config& config, const std::string& device) {
  const std::string* entry = device_entry(config.hyperimu_device_formats, device);
  if (!entry) return config.hyperimu_format;
  std::string format = entry->substr(device.size() + 1);
  std::replace(format.begin(), format.end(), ';', ',');
  return format;
}

SensorServerPhone parse_sensor_server_phone(const std::string& entry) {
  const auto at = entry.find('@');
  const auto colon = entry.rfind(':');
  SensorServerPhone phone;
  if (at != std::string::npos && colon != std::string::npos && colon > at + 1) {
    phone.user = entry.substr(0, at);
    phone.host = entry.substr(at + 1, colon - at - 1);
    const std::string port = entry.substr(colon + 1);
    unsigned long v = 0;
    const auto [end, ec] = std::from_chars(port.data(), port.data() + port.size(), v);
    if (ec == std::errc() && end == port.data() + port.size() && v > 0 && v <= 65535 &&
        protocol::valid_id(phone.user)) {
      phone.port = static_cast<std::uint16_t>(v);
      return phone;
    }
  }
  throw ConfigError("sensorserver-phones: '" + entry + "' is not USER@HOST:PORT (e.g. alice@192.168.1.20:8080)");
}

MqttBroker parse_mqtt_url(const std::string& url) {
  const auto fail = [&url](const std::string& why) {
    return ConfigError("mqtt-url: '" + url + "' " + why + " (mqtt://[USER[:PASSWORD]@]HOST[:PORT])");
  };
  constexpr std::string_view scheme = "mqtt://";
  if (url.rfind(scheme, 0) != 0) {
    throw fail(url.rfind("mqtts://", 0) == 0 ? "asks for TLS, which pdrd does not speak to brokers yet"
                                             : "does not start with mqtt://");
  }
  std::string rest = url.substr(scheme.size());
  if (!rest.empty() && rest.back() == '/') rest.pop_back();
  if (rest.find('/') != std::string::npos) throw fail("has a path");
  MqttBroker broker;
  if (const auto at = rest.rfind('@'); at != std::string::npos) {
    const std::string credentials = rest.substr(0, at);
    const auto colon = credentials.find(':');
    broker.username = credentials.substr(0, colon);
    if (colon != std::string::npos) broker.password = credentials.substr(colon + 1);
    if (broker.username.empty()) throw fail("has a password but no user");
    rest = rest.substr(at + 1);
  }
  if (const auto colon = rest.rfind(':'); colon != std::string::npos && rest.find(']', colon) == std::string::npos) {
    const std::string port = rest.substr(colon + 1);
    unsigned long v = 0;
    const auto [end, ec] = std::from_chars(port.data(), port.data() + port.size(), v);
    if (ec != std::errc() || end != port.data() + port.size() || v == 0 || v > 65535) throw fail("has a bad port");
    broker.port = static_cast<std::uint16_t>(v);
    rest = rest.substr(0, colon);
  }
  if (rest.size() > 2 && rest.front() == '[' && rest.back() == ']') rest = rest.substr(1, rest.size() - 2);  // [::1]
  if (rest.empty()) throw fail("has no host");
  broker.host = rest;
  return broker;
}

std::string help_text() {
  std::ostringstream out;
  out << "usage: pdrd [--config FILE] [--NAME VALUE]... [--print-config] [--version] [--help]\n\n"
         "pdrd: pedestrian dead reckoning for many phones at once. Phones stream samples over\n"
         "WebSocket (/v1/ingest) or UDP; dashboards subscribe (/v1/subscribe); REST under /v1/.\n"
         "Every setting below can also come from FILE ('name = value' lines) or from the\n"
         "environment (PDRD_NAME, dashes as underscores). Flags win over the environment,\n"
         "which wins over the file.\n\nsettings (default in brackets):\n";
  const Config defaults;
  for (const auto& s : settings()) {
    out << "  --" << s.name << " [" << s.get(defaults) << "]\n      " << s.help << "\n";
  }
  return out.str();
}

std::string format_config(const Config& config) {
  std::ostringstream out;
  for (const auto& s : settings()) out << "# " << s.help << "\n" << s.name << " = " << s.get(config) << "\n";
  return out.str();
}

void validate(const Config& config) {
  boost::system::error_code ec;
  const auto address = boost::asio::ip::make_address(config.listen_address, ec);
  if (ec) throw ConfigError("listen-address: '" + config.listen_address + "' is not an IP address");
  const bool open = config.phone_tokens.empty() || config.dashboard_tokens.empty() || config.admin_token.empty();
  if (!address.is_loopback() && open) {
    throw ConfigError("listen-address " + config.listen_address +
                      " is reachable from other machines: set phone-tokens, dashboard-tokens and admin-token");
  }
  // Tokens travel in UDP batches too, so they obey the protocol's id rules.
  std::vector<std::string> tokens = config.phone_tokens;
  tokens.insert(tokens.end(), config.dashboard_tokens.begin(), config.dashboard_tokens.end());
  if (!config.admin_token.empty()) tokens.push_back(config.admin_token);
  for (const auto& t : tokens) {
    if (!protocol::valid_id(t)) throw ConfigError("tokens: 1 to 64 characters from A-Z a-z 0-9 . _ -");
  }
  static constexpr const char* levels[] = {"trace", "debug", "info", "warn", "error", "critical", "off"};
  if (std::find(std::begin(levels), std::end(levels), config.log_level) == std::end(levels)) {
    throw ConfigError("log-level: '" + config.log_level +
                      "' is not one of trace, debug, info, warn, error, critical, off");
  }
  if (config.data_dir.empty()) throw ConfigError("data-dir: must not be empty");
  if (config.tls_certificate.empty() != config.tls_key.empty()) {
    throw ConfigError("tls-certificate and tls-key: set both, or neither");
  }
  for (const auto& entry : config.phone_token_users) {
    const auto eq = entry.find('=');
    if (eq == std::string::npos || !protocol::valid_id(entry.substr(0, eq)) ||
        !protocol::valid_id(entry.substr(eq + 1))) {
      throw ConfigError("phone-token-users: '" + entry + "' is not TOKEN=USER (ids: 1 to 64 of A-Z a-z 0-9 . _ -)");
    }
  }
  if (config.store_synchronous != "normal" && config.store_synchronous != "full") {
    throw ConfigError("store-synchronous: '" + config.store_synchronous + "' is not normal or full");
  }
  for (const auto& entry : config.sites) {
    const auto eq = entry.find('=');
    if (eq == std::string::npos || !protocol::valid_id(entry.substr(0, eq)) || eq + 1 == entry.size()) {
      throw ConfigError("sites: '" + entry + "' is not ID=FILE (ids: 1 to 64 of A-Z a-z 0-9 . _ -)");
    }
  }
  if (!config.default_site.empty() && !protocol::valid_id(config.default_site)) {
    throw ConfigError("default-site: '" + config.default_site + "' is not an id (1 to 64 of A-Z a-z 0-9 . _ -)");
  }
  for (const auto& entry : config.device_users) {
    const auto eq = entry.find('=');
    if (eq == std::string::npos || !protocol::valid_id(entry.substr(0, eq)) ||
        !protocol::valid_id(entry.substr(eq + 1))) {
      throw ConfigError("device-users: '" + entry + "' is not DEVICE=USER (ids: 1 to 64 of A-Z a-z 0-9 . _ -)");
    }
  }
  try {
    protocol::parse_hyperimu_format(config.hyperimu_format);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(std::string("hyperimu-format: ") + e.what());
  }
  for (const auto& entry : config.hyperimu_device_formats) {
    const auto eq = entry.find('=');
    const std::string device = entry.substr(0, eq);
    try {
      if (eq == std::string::npos || !protocol::valid_id(device))
        throw std::invalid_argument("expected DEVICE=FIELD;FIELD;...");
      protocol::parse_hyperimu_format(hyperimu_format_for(config, device));
    } catch (const std::invalid_argument& e) {
      throw ConfigError("hyperimu-device-formats: '" + entry + "': " + e.what());
    }
  }
  if (config.hyperimu_sampling_ms == 0) throw ConfigError("hyperimu-sampling-ms: must be at least 1");
  for (const auto& entry : config.sensorserver_phones) parse_sensor_server_phone(entry);
  for (const auto& type : config.sensorserver_types) {
    if (!protocol::sensor_server_type_used(type)) {
      throw ConfigError("sensorserver-types: '" + type + "' is not a type pdrd uses (see protocol/PHONE_APPS.md)");
    }
  }
  if (config.sensorserver_types.empty()) throw ConfigError("sensorserver-types: must not be empty");
  if (!config.mqtt_url.empty()) parse_mqtt_url(config.mqtt_url);
  // A topic per user: without {user} every walker would overwrite the others' retained position.
  const auto user_at = config.mqtt_topic.find("{user}");
  if (user_at == std::string::npos || config.mqtt_topic.find_first_of("+#") != std::string::npos ||
      config.mqtt_topic.find("{user}", user_at + 1) != std::string::npos) {
    throw ConfigError("mqtt-topic: '" + config.mqtt_topic +
                      "' must hold {user} once and no MQTT wildcard (+ #), e.g. pdrd/{user}");
  }
}

}  // namespace pdr::server

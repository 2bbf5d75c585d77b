// Unit tests for server/config.cpp.
#include "server/config.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "clients/io/datasets.hpp"

using namespace pdr::server;

namespace {

CommandLine parse(std::vector<const char*> args, std::vector<const char*> env = {}) {
  args.insert(args.begin(), "pdrd");
  env.push_back(nullptr);
  return parse_command_line(static_cast<int>(args.size()), args.data(), env.data());
}

std::string error_of(std::vector<const char*> args, std::vector<const char*> env = {}) {
  try {
    parse(std::move(args), std::move(env));
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

// What validate() says of the configuration the flags make ("" when it passes).
std::string invalid(std::vector<const char*> args) {
  try {
    validate(parse(std::move(args)).config);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(ServerConfigTest, DefaultsWorkAndAreLoopbackOnly) {
  const auto cmd = parse({});
  EXPECT_EQ(cmd.config.listen_address, "127.0.0.1");
  EXPECT_EQ(cmd.config.port, 8780);
  EXPECT_NO_THROW(validate(cmd.config));
  Config open = cmd.config;
  open.listen_address = "0.0.0.0";
  EXPECT_THROW(validate(open), ConfigError);  // no tokens, reachable from outside
  open.phone_tokens = {"p"};
  open.dashboard_tokens = {"d"};
  open.admin_token = "a";
  EXPECT_NO_THROW(validate(open));
}

TEST(ServerConfigTest, FlagsBeatEnvironmentWhichBeatsTheFile) {
  const auto file = std::filesystem::temp_directory_path() / "pdrd-config-test.conf";
  {
    std::ofstream out(file);
    out << "# comment\nport = 9000\nudp-port = 9001  # trailing comment\n\nphone-tokens = a, b\n";
  }
  const std::string config_flag = "--config=" + file.string();
  const auto cmd =
      parse({config_flag.c_str(), "--udp-port", "9101"}, {"PDRD_PORT=9100", "PDRD_UDP_PORT=9200", "HOME=/x"});
  EXPECT_EQ(cmd.config.port, 9100);      // environment over file
  EXPECT_EQ(cmd.config.udp_port, 9101);  // flag over environment
  EXPECT_EQ(cmd.config.phone_tokens, (std::vector<std::string>{"a", "b"}));
  std::filesystem::remove(file);
}

TEST(ServerConfigTest, RejectsBadValuesNamingTheSetting) {
  EXPECT_EQ(error_of({"--port", "70000"}), "--port: port: expected an integer from 0 to 65535, got '70000'");
  EXPECT_NE(error_of({"--port=-1"}).find("port"), std::string::npos);
  EXPECT_NE(error_of({"--threads", "2x"}).find("threads"), std::string::npos);
  EXPECT_NE(error_of({"--read-timeout-s", "nan"}).find("read-timeout-s"), std::string::npos);
  EXPECT_NE(error_of({"--read-timeout-s", "0"}).find("positive"), std::string::npos);
  EXPECT_NE(error_of({"--no-such-thing", "1"}).find("unknown setting 'no-such-thing'"), std::string::npos);
  EXPECT_NE(error_of({"--port"}).find("missing value"), std::string::npos);
  EXPECT_NE(error_of({}, {"PDRD_PORT=abc"}).find("PDRD_PORT"), std::string::npos);
  EXPECT_NE(error_of({"--config", "/nonexistent/pdrd.conf"}).find("cannot read"), std::string::npos);
  Config bad;
  bad.log_level = "loud";
  EXPECT_THROW(validate(bad), ConfigError);
  bad = Config{};
  bad.admin_token = "has space";
  EXPECT_THROW(validate(bad), ConfigError);
}

TEST(ServerConfigTest, MqttUrlIsTakenApartAndBadOnesAreNamed) {
  const MqttBroker full = parse_mqtt_url("mqtt://pdrd:s3cret@broker.lan:8883");
  EXPECT_EQ(full.host, "broker.lan");
  EXPECT_EQ(full.port, 8883);
  EXPECT_EQ(full.username, "pdrd");
  EXPECT_EQ(full.password, "s3cret");
  const MqttBroker plain = parse_mqtt_url("mqtt://127.0.0.1/");
  EXPECT_EQ(plain.host, "127.0.0.1");
  EXPECT_EQ(plain.port, 1883);
  EXPECT_TRUE(plain.username.empty());
  EXPECT_EQ(parse_mqtt_url("mqtt://[::1]:1884").host, "::1");
  EXPECT_EQ(parse_mqtt_url("mqtt://[::1]").port, 1883);
  EXPECT_NE(invalid({"--mqtt-url", "mqtts://broker"}).find("TLS"), std::string::npos);
  for (const char* bad : {"broker:1883", "mqtt://", "mqtt://h:0", "mqtt://h:x", "mqtt://h/topic", "mqtt://:pw@h"}) {
    EXPECT_NE(invalid({"--mqtt-url", bad}).find("mqtt-url"), std::string::npos) << bad;
  }
  for (const char* bad : {"pdrd/all", "pdrd/{user}/{user}", "pdrd/+/{user}", "#/{user}"}) {
    EXPECT_NE(invalid({"--mqtt-topic", bad}).find("mqtt-topic"), std::string::npos) << bad;
  }
  EXPECT_EQ(invalid({"--mqtt-topic", "owntracks/{user}/pdrd"}), "");
  EXPECT_NE(invalid({"--tls-key", "key.pem"}).find("set both, or neither"), std::string::npos);
}

TEST(ServerConfigTest, GeoOriginIsLatitudeCommaLongitude) {
  const auto cmd = parse({"--geo-origin", "48.8566, 2.3522"});
  ASSERT_TRUE(cmd.config.geo_origin);
  EXPECT_DOUBLE_EQ(cmd.config.geo_origin->lat_deg, 48.8566);
  EXPECT_DOUBLE_EQ(cmd.config.geo_origin->lon_deg, 2.3522);
  EXPECT_NE(format_config(cmd.config).find("geo-origin = 48.8566,2.3522"), std::string::npos);
  EXPECT_FALSE(parse({}).config.geo_origin);
  for (const char* bad : {"91,0", "0,181", "48.8", "a,b", "1,2,3", "nan,0"}) {
    EXPECT_NE(error_of({"--geo-origin", bad}).find("latitude,longitude"), std::string::npos) << bad;
  }
}

TEST(ServerConfigTest, FloorHeightIsOneStoreyInMetres) {
  EXPECT_DOUBLE_EQ(parse({}).config.floor_height_m, 3.0);
  EXPECT_DOUBLE_EQ(parse({"--floor-height-m", "4.5"}).config.floor_height_m, 4.5);
  for (const char* bad : {"0.5", "21", "x", "-3"}) {
    EXPECT_NE(error_of({"--floor-height-m", bad}).find("metres"), std::string::npos) << bad;
  }
}

TEST(ServerConfigTest, HelpAndPrintConfigListEverySetting) {
  const std::string help = help_text();
  const std::string printed = format_config(Config{});
  for (const char* name : {"listen-address", "port", "udp-port", "data-dir", "admin-token", "session-idle-timeout-s",
                           "commit-interval-ms", "reorder-window", "log-level"}) {
    EXPECT_NE(help.find(std::string("--") + name), std::string::npos) << name;
    EXPECT_NE(printed.find(std::string("\n") + name + " = "), std::string::npos) << name;
  }
  EXPECT_TRUE(parse({"--help"}).help);
  EXPECT_TRUE(parse({"--print-config"}).print_config);
}

TEST(ServerConfigTest, TheShippedConfigFileParsesToTheDefaults) {
  const auto shipped = pdr::io::source_dir() / "deploy" / "pdrd.conf";
  const std::string flag = "--config=" + shipped.string();
  const auto cmd = parse({flag.c_str()});
  EXPECT_EQ(format_config(cmd.config), format_config(Config{}));
}

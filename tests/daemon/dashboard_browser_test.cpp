// The dashboard in a real browser: `pdr replay` feeds pdrd two real walks, then headless
// Chromium (Debian's chromium package) loads the page, which fetches the stored tracks over
// REST and subscribes over WebSocket; the DOM it renders must show each user with the
// daemon's own movement state, pose, step count and track. The daemon is restarted before
// the page loads, so what it shows comes from the store, as after any restart; and the page
// is loaded at a desktop's size and a phone's, the map first and of a real size on both.
// Screenshots are kept as test artefacts (test-artifacts/dashboard-WxH.png beside pdrd).
//
// The page is loaded after the walks are fed: Chromium's virtual time (which makes
// --dump-dom wait until the page has settled) and a live WebSocket stream do not mix well,
// and the stored history is what a dashboard opened mid-walk shows first anyway.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <spawn.h>
#include <sys/wait.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>

#include "clients/io/datasets.hpp"
#include "clients/pdr/commands.hpp"
#include "tests/support/daemon_fixture.hpp"

using namespace pdr::test;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

constexpr const char* kChromium = "/usr/bin/chromium";

fs::path chromium_path() {
  const char* env = std::getenv("CHROMIUM");
  return env && *env ? fs::path(env) : fs::path(kChromium);
}

struct BrowserRun {
  std::string dom;
  std::string log;
};

std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

// One headless Chromium run: dumps the DOM once the page has settled and saves a screenshot.
// Chromium is killed if it runs longer than `limit`.
BrowserRun run_chromium(const std::string& url, const std::string& window_size, const fs::path& screenshot,
                        const fs::path& work_dir, std::chrono::seconds limit) {
  const fs::path dom_file = work_dir / "dom.html";
  const fs::path log_file = work_dir / "chromium.log";
  std::vector<std::string> args{chromium_path().string(),
                                "--headless",
                                "--no-sandbox",  // tests may run as root (CI containers)
                                "--disable-gpu",
                                "--disable-quic",
                                "--no-first-run",
                                "--disable-background-networking",
                                "--disable-component-update",
                                "--disable-sync",
                                "--hide-scrollbars",
                                "--user-data-dir=" + (work_dir / "profile").string(),
                                "--virtual-time-budget=5000",
                                "--window-size=" + window_size,
                                "--screenshot=" + screenshot.string(),
                                "--dump-dom",
                                url};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, dom_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, log_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = -1;
  const int spawned = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0) throw std::runtime_error("cannot start " + args[0]);
  int status = 0;
  const auto deadline = std::chrono::steady_clock::now() + limit;
  while (waitpid(pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      throw std::runtime_error("chromium did not finish within " + std::to_string(limit.count()) +
                               " s; its log: " + read_all(log_file));
    }
    std::this_thread::sleep_for(50ms);
  }
  return {read_all(dom_file), read_all(log_file)};
}

// The attributes of the table row <tr data-user="USER" ...>, by name; empty when absent.
std::map<std::string, std::string> row_attributes(const std::string& dom, const std::string& user) {
  std::map<std::string, std::string> out;
  std::smatch row;
  const std::regex row_re("<tr[^>]*data-user=\"" + user + "\"[^>]*>");
  if (!std::regex_search(dom, row, row_re)) return out;
  const std::string tag = row.str();
  const std::regex attr_re("([a-z-]+)=\"([^\"]*)\"");
  for (auto it = std::sregex_iterator(tag.begin(), tag.end(), attr_re); it != std::sregex_iterator(); ++it) {
    out[(*it)[1]] = (*it)[2];
  }
  return out;
}

std::string element_attribute(const std::string& dom, const std::string& id, const std::string& name) {
  std::smatch m;
  const std::regex re("<[a-z]+ [^>]*id=\"" + id + "\"[^>]*" + name + "=\"([^\"]*)\"");
  return std::regex_search(dom, m, re) ? m[1].str() : "";
}

struct Walker {
  std::string user;
  std::string recording;  // under the datasets folder
};

}  // namespace

TEST(DashboardBrowserDatasetTest, ShowsTracksModesAndStepsOfReplayedWalks) {
  if (!fs::exists(chromium_path())) {
    GTEST_SKIP() << chromium_path() << " not installed (deploy/install-deps.sh installs chromium): skipping";
  }
  const auto datasets = pdr::io::datasets_dir();
  if (!datasets) GTEST_SKIP() << "no ../shared/datasets (or $PDR_DATASETS): skipping";
  // carol walks alice's walk: their dots coincide, and their names must not overprint.
  const std::vector<Walker> walkers{{"alice", "tyrex-attitude/Guillaume_Nexus5_NoDist_Texting"},
                                    {"bob", "tyrex-attitude/Jakob_Nexus5_NoDist_Swinging"},
                                    {"carol", "tyrex-attitude/Guillaume_Nexus5_NoDist_Texting"}};

  const auto dir = fresh_dir("pdrd-dashboard");
  const auto model = pdr::io::source_dir() / "deploy" / "models" / "modes-default.json";
  // Everyone walks in the hall: its ground floor has a plan (an outline 200 m square about the
  // origin, and a shop), its second floor none.
  Daemon daemon(dir, {"--mode-model=" + model.string(), "--default-site=hall"});
  const json ground = {
      {"type", "FeatureCollection"},
      {"features",
       {{{"type", "Feature"},
         {"geometry",
          {{"type", "Polygon"},
           {"coordinates", {{{10.99866, 47.9991}, {11.00134, 47.9991}, {11.00134, 48.0009}, {10.99866, 48.0009}}}}}}},
        {{"type", "Feature"},
         {"geometry",
          {{"type", "Polygon"},
           {"coordinates", {{{11.0003, 48.0003}, {11.0006, 48.0003}, {11.0006, 48.0006}, {11.0003, 48.0006}}}}}}}}}};
  const json hall = {
      {"name", "Hall"},
      {"origin", {{"lat_deg", 48.0}, {"lon_deg", 11.0}}},
      {"floors", {{{"number", 0}, {"name", "Ground"}, {"plan", ground}}, {{"number", 2}, {"name", "Second"}}}}};
  const auto put =
      pdr::client::http_request(kHost, daemon.http_port, "PUT", "/v1/sites/hall", hall.dump(), kAdminToken);
  ASSERT_EQ(put.status, 200) << put.body;

  // The page is served by the daemon itself, without a token.
  const auto page = pdr::client::http_request(kHost, daemon.http_port, "GET", "/");
  ASSERT_EQ(page.status, 200);
  EXPECT_EQ(page.content_type, "text/html; charset=utf-8");
  EXPECT_NE(page.body.find("/dashboard/app.js"), std::string::npos);

  // What the daemon knows after the walks: the page must show exactly that.
  struct Expected {
    std::size_t points = 0;
    int steps = 0;
    int floor = 0;
    std::string state, pose;
  };
  std::map<std::string, Expected> expected;
  for (const auto& w : walkers) {
    // As fast as acks allow (--speed 0), over WebSocket.
    const auto replay = [&](const std::string& session) {
      ASSERT_EQ(pdr::cli::cmd_replay({(*datasets / w.recording).string(), "--port", std::to_string(daemon.http_port),
                                      "--user", w.user, "--session", session, "--token", kPhoneToken,
                                      "--dashboard-token", kDashboardToken, "--speed", "0"}),
                0);
    };
    replay("first");
    if (w.user == "bob") {
      // bob walks again from the second floor: the column shows the floor of the last position.
      const auto reset = pdr::client::http_request(kHost, daemon.http_port, "POST", "/v1/users/bob/reset",
                                                   R"({"floor":2})", kAdminToken);
      ASSERT_EQ(reset.status, 200) << reset.body;
      replay("second");
    }
    const auto points = daemon.get_json("/v1/users/" + w.user + "/track").at("points");
    const auto mode = daemon.get_json("/v1/users/" + w.user).at("mode");
    Expected& e = expected[w.user];
    e.points = points.size();
    for (const auto& p : points) e.steps += p.at("steps").get<int>();
    e.floor = points.back().at("floor").get<int>();
    EXPECT_EQ(e.floor, w.user == "bob" ? 2 : 0) << "no barometer: the start's floor";
    e.state = mode.at("state");
    e.pose = mode.at("pose");
    ASSERT_GT(e.points, 20u) << w.user << ": the walk should give a track";
  }

  // A clean stop and a new daemon on the same data: the page knows only what was stored.
  EXPECT_EQ(daemon.kill_now(SIGTERM), 0);
  daemon.start();

  const fs::path artifacts = fs::path(PDRD_BINARY).parent_path() / "test-artifacts";
  fs::create_directories(artifacts);
  const std::string url = "http://" + std::string(kHost) + ":" + std::to_string(daemon.http_port) +
                          "/?token=" + kDashboardToken + "&stale=3600";
  for (const std::string window : {"1280,800", "390,844"}) {
    SCOPED_TRACE(window);
    const fs::path screenshot = artifacts / ("dashboard-" + window.substr(0, window.find(',')) + "x" +
                                             window.substr(window.find(',') + 1) + ".png");
    fs::remove(screenshot);
    const auto run = run_chromium(url, window, screenshot, dir, std::chrono::seconds(90));
    std::cout << "dashboard screenshot: " << screenshot.string() << "\n";

    ASSERT_NE(run.dom.find("<body"), std::string::npos) << "no DOM dumped; chromium log:\n" << run.log;
    EXPECT_EQ(element_attribute(run.dom, "status", "class"), "pill live") << run.log;
    std::size_t all_points = 0;
    for (const auto& [user, want] : expected) {
      const auto row = row_attributes(run.dom, user);
      ASSERT_FALSE(row.empty()) << "no table row for " << user << "; chromium log:\n" << run.log;
      EXPECT_EQ(row.at("data-state"), want.state) << user;
      EXPECT_EQ(row.at("data-pose"), want.pose) << user;
      EXPECT_EQ(row.at("data-steps"), std::to_string(want.steps)) << user;
      EXPECT_EQ(row.at("data-floor"), std::to_string(want.floor)) << user;
      EXPECT_EQ(row.at("data-points"), std::to_string(want.points)) << user;
      EXPECT_EQ(row.at("data-stale"), "false") << user;
      EXPECT_GT(want.steps, 0) << user;
      all_points += want.points;
    }
    EXPECT_EQ(element_attribute(run.dom, "points-drawn", "data-count"), std::to_string(all_points));
    // The map has a real size (at a phone's width it was 0 px wide beside a fixed-width list).
    const std::string size = element_attribute(run.dom, "map", "data-size");
    const auto x = size.find('x');
    ASSERT_NE(x, std::string::npos) << "no map size; log:\n" << run.log;
    EXPECT_GE(std::stoi(size.substr(0, x)), 300) << size;
    EXPECT_GE(std::stoi(size.substr(x + 1)), 250) << size;
    EXPECT_EQ(element_attribute(run.dom, "map", "data-label-overprints"), "0");
    // The hall's ground floor, where alice and carol are, under the tracks; bob is on the second.
    EXPECT_EQ(element_attribute(run.dom, "map", "data-site"), "hall");
    EXPECT_EQ(element_attribute(run.dom, "map", "data-floor"), "0");
    EXPECT_EQ(element_attribute(run.dom, "map", "data-plan-rings"), "2") << "the outline and the shop";
    EXPECT_NE(run.dom.find("data-users=\"2\">Ground (2)</option>"), std::string::npos) << run.dom;
    EXPECT_NE(run.dom.find("data-users=\"1\">Second (1)</option>"), std::string::npos);
    EXPECT_NE(element_attribute(run.dom, "map", "data-scale-bar"), "");
    EXPECT_GT(fs::exists(screenshot) ? fs::file_size(screenshot) : 0, 10000u) << "no screenshot; log:\n" << run.log;
  }
  fs::remove_all(dir);
}

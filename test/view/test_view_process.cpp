// glint-view as a process, in a private network namespace (test/runtime/process_harness.hpp):
//  - a flood of malformed and absurd messages on every channel it hears keeps it serving, and it
//    counts them (its heartbeat's decode errors and rejected inputs);
//  - the page in Debian's headless Chromium against a live five-aircraft swarm (glint-launch):
//    five aircraft drawn, another observer (?observer=2) draws other estimates, the page's message
//    time follows the bus within 200 ms, a screenshot kept; the server's CPU measured;
//  - the replay page's buttons (play, pause, seek, speed) in Chromium driven over DevTools;
//  - with a swarm key it shows only the verified messages: unsigned, forged (another key),
//    altered and replayed ones are drawn nowhere and counted as rejected in its heartbeat.
// Chromium or glint-launch missing: those tests skip, saying so.
#include <gtest/gtest.h>

#include <glint/agent_state_t.hpp>
#include <glint/formation_t.hpp>
#include <glint/odometry_t.hpp>
#include <glint/relative_poses_t.hpp>
#include <glint/status_t.hpp>
#include <glint/truth_t.hpp>
#include <glint/velocity_cmd_t.hpp>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <random>
#include <regex>
#include <set>
#include <thread>

#include "chromium_pipe.hpp"
#include "http_client.hpp"
#include "process_harness.hpp"
#include "runtime/bus.hpp"
#include "runtime/log_file.hpp"
#include "runtime/signing.hpp"

using glint::runtime::LcmBus;
using glint::testing::Child;
using glint::testing::InNamespace;
using glint::testing::kTestLcmUrl;
using namespace glint::view::testing;
using namespace std::chrono_literals;

namespace {

constexpr int kPort = 18480;

template <class Msg>
std::vector<uint8_t> encode(const Msg& m) {
  std::vector<uint8_t> b(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}

glint::truth_t truth(int64_t utime, int n, double x_m) {
  glint::truth_t t{};
  t.utime = utime;
  t.sender_id = -1;
  t.num_agents = n;
  for (int k = 0; k < n; ++k) {
    t.agent_id.push_back(k);
    t.position_m.push_back({x_m + k, 0.0, 1.0});
    t.vel_mps.push_back({0.0, 0.0, 0.0});
    t.yaw_rad.push_back(0.0);
    t.frame_yaw_rad.push_back(0.1 * k);
  }
  return t;
}

nlohmann::json state(int port) {
  const std::string answer = rawRequest(port, get("/state"), 2000);
  if (statusOf(answer) != 200) return nullptr;
  return nlohmann::json::parse(body(answer), nullptr, false);
}

std::string viewBinary() { return GLINT_VIEW_BIN; }

bool chromiumPresent() { return std::system("command -v chromium > /dev/null 2>&1") == 0; }

// Chromium's output for the page after hold_ms of live updates: the page's ?hold=N holds its load
// event on a delayed /state for N ms (the page keeps its event stream open, so neither the load
// event alone nor --virtual-time-budget, which waits for the stream to end, would do).
std::string chromium(const std::string& args, const std::string& url, int hold_ms, const std::string& out_file) {
  const std::string profile = ::testing::TempDir() + "/glint_view_chromium_" + std::to_string(getpid());
  const std::string cmd = "timeout 60 chromium --headless --no-sandbox --disable-gpu --no-first-run --user-data-dir=" +
                          profile + " --timeout=" + std::to_string(hold_ms + 15000) + " " + args + " '" + url +
                          "&hold=" + std::to_string(hold_ms) + "' > " + out_file + " 2> " + out_file + ".err";
  if (std::system(cmd.c_str()) != 0) return "";
  return glint::testing::readFile(out_file);
}

// Times the test itself heard each message time on the bus (wall clock, ms).
class BusClock {
 public:
  // Every bus of a launched five-aircraft swarm (the view under test hears only the ground's).
  BusClock() : bus_(glint::testing::launchedBuses(5)) {
    listen<glint::truth_t>("TRUTH");
    listen<glint::relative_poses_t>("REL_POSE_[0-9]+");
    listen<glint::formation_t>("FORMATION");
    listen<glint::agent_state_t>("AGENT_STATE_[0-9]+");
    listen<glint::odometry_t>("ODOM_[0-9]+");
    listen<glint::velocity_cmd_t>("CMD_VEL_[0-9]+");
    thread_ = std::thread([this] {
      while (!stop_) bus_.spinOnce(5);
    });
  }
  ~BusClock() {
    stop_ = true;
    thread_.join();
  }
  // When the test first heard a message time >= utime (ms), or NaN.
  double heardMs(int64_t utime) {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = heard_.lower_bound(utime);
    return it == heard_.end() ? NAN : it->second;
  }

 private:
  template <class Msg>
  void listen(const std::string& regex) {
    bus_.subscribe<Msg>(regex, [this](const Msg& m, const std::string&) {
      const double now_ms = std::chrono::duration<double, std::milli>(std::chrono::system_clock::now().time_since_epoch()).count();
      std::lock_guard<std::mutex> lock(mutex_);
      heard_.emplace(m.utime, now_ms);  // the first time this message time was heard
    }, 5000);
  }
  LcmBus bus_;
  std::mutex mutex_;
  std::map<int64_t, double> heard_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

// /proc/<pid>/stat: user + system CPU time of a process, s.
double cpuSeconds(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto close = all.rfind(')');
  if (close == std::string::npos) return NAN;
  std::istringstream rest(all.substr(close + 2));
  std::string field;
  double utime = 0, stime = 0;
  for (int k = 3; rest >> field; ++k) {
    if (k == 14) utime = std::stod(field);
    if (k == 15) {
      stime = std::stod(field);
      break;
    }
  }
  return (utime + stime) / static_cast<double>(sysconf(_SC_CLK_TCK));
}

}  // namespace

TEST_F(InNamespace, ViewSurvivesAFloodOfMalformedMessages) {
  Child view({viewBinary(), "--lcm-url", kTestLcmUrl, "--port", std::to_string(kPort)}, logPath("view_flood"));
  LcmBus bus(kTestLcmUrl);
  glint::testing::Heartbeats beats(bus, "STATUS_VIEW_ALL", "glint-view");
  ASSERT_TRUE(beats.awaitCount(1, 5s)) << view.output();
  std::mt19937 rng(7);
  const std::vector<std::string> channels = {"TRUTH", "REL_POSE_1", "FORMATION", "STATUS_ESTIMATOR_1",
                                             "ODOM_1", "AGENT_STATE_1", "CMD_VEL_1", "REL_POSE_99999"};
  const auto valid_truth = encode(truth(1'000'000, 2, 0.0));
  int64_t sent = 0, served_during = 0;
  for (int k = 0; k < 20000; ++k) {
    const std::string& ch = channels[k % channels.size()];
    std::vector<uint8_t> bytes;
    switch (k % 5) {
      case 0: bytes.resize(rng() % 300); for (auto& b : bytes) b = static_cast<uint8_t>(rng()); break;
      case 1: bytes = valid_truth; bytes.resize(rng() % bytes.size()); break;  // truncated
      case 2: {  // the right fingerprint, an inflated count
        bytes = valid_truth;
        bytes[20] = 0x7f;
        break;
      }
      case 3: {  // decodes, absurd values
        auto t = truth(static_cast<int64_t>(rng()) * 1000, 2, std::numeric_limits<double>::quiet_NaN());
        if (k % 2) t.position_m[0][0] = 1e308, t.utime = std::numeric_limits<int64_t>::max();
        bytes = encode(t);
        break;
      }
      default: {
        glint::relative_poses_t p{};
        p.utime = 1'000'000;
        p.sender_id = 7;  // not the channel's aircraft
        bytes = encode(p);
      }
    }
    bus.publishBytes(ch, bytes.data(), static_cast<uint32_t>(bytes.size()));
    ++sent;
    if (k % 2000 == 0 && statusOf(rawRequest(kPort, get("/state"), 2000)) == 200) ++served_during;
  }
  // Honest messages after the flood are shown.
  for (int k = 0; k < 10; ++k) {
    bus.publish("TRUTH", truth(2'000'000 + k * 20'000, 3, 5.0));
    std::this_thread::sleep_for(20ms);
  }
  std::this_thread::sleep_for(300ms);
  ASSERT_TRUE(view.alive()) << view.describeExit() << view.output();
  const auto s = state(kPort);
  ASSERT_FALSE(s.is_null());
  EXPECT_EQ(s["aircraft"].size(), 3u) << s.dump().substr(0, 500);
  EXPECT_GE(served_during, 9);
  EXPECT_EQ(statusOf(rawRequest(kPort, get("/"))), 200);
  ASSERT_TRUE(beats.awaitNext(3s));
  ASSERT_TRUE(beats.awaitNext(3s));
  std::printf("flood: %lld messages; glint-view counted %lld decode errors, %lld rejected; served /state %lld of 10 "
              "times during it\n", static_cast<long long>(sent), static_cast<long long>(beats.last.decode_errors),
              static_cast<long long>(beats.last.rejected_inputs), static_cast<long long>(served_during));
  EXPECT_GT(beats.last.decode_errors, 1000);
  EXPECT_GE(beats.last.rejected_inputs, 500);  // absurd values on the right channel (the rest: foreign types)
  view.signal(SIGINT);
  EXPECT_EQ(view.waitExit(3s), 0) << view.output();
}

TEST_F(InNamespace, PageShowsALiveSwarmInChromium) {
  if (!chromiumPresent()) GTEST_SKIP() << "chromium missing (apt-get install -y chromium): page test skipped";
  const std::string launch = glint::testing::binDir() + "/glint-launch";
  if (access(launch.c_str(), X_OK) != 0) GTEST_SKIP() << launch << " missing (build it, or set GLINT_BIN_DIR)";
  const std::string run_dir = ::testing::TempDir() + "/glint_view_run_" + std::to_string(getpid());
  BusClock clock;
  // A ground station's view: the swarm bus (states), telemetry (the estimators' pose summaries,
  // heartbeats), command (the formation) and the simulator's truth; no aircraft's onboard bus.
  Child view({viewBinary(), "--lcm-url", kTestLcmUrl, "--sim-url", glint::runtime::simBusUrl(kTestLcmUrl),
              "--telemetry-url", glint::runtime::telemetryBusUrl(kTestLcmUrl), "--command-url",
              glint::runtime::commandBusUrl(kTestLcmUrl), "--port", std::to_string(kPort)},
             logPath("view_page"));
  Child swarm({launch, "--scenario", "formation-converge", "--duration", "20", "--speed", "1", "--out", run_dir,
               "--lcm-url", kTestLcmUrl},
              logPath("view_launch"));
  // The swarm is up when all five aircraft and their estimates are in the view.
  nlohmann::json s;
  const auto deadline = std::chrono::steady_clock::now() + 20s;
  while (std::chrono::steady_clock::now() < deadline) {
    s = state(kPort);
    if (!s.is_null() && s["aircraft"].size() == 5 && s["observers"].size() == 5) break;
    std::this_thread::sleep_for(200ms);
  }
  ASSERT_FALSE(s.is_null()) << view.output();
  ASSERT_EQ(s["aircraft"].size(), 5u) << swarm.output();
  const std::string url = "http://127.0.0.1:" + std::to_string(kPort) + "/";
  const std::string dom_file = ::testing::TempDir() + "/glint_view_dom_" + std::to_string(getpid());

  // Observer 0, for 6 s: the server's CPU while it serves the page live.
  const double cpu0 = cpuSeconds(view.pid());
  const auto t0 = std::chrono::steady_clock::now();
  const std::string dom0 = chromium("--dump-dom", url + "?observer=0", 6000, dom_file + "_0.html");
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double cpu_percent = 100.0 * (cpuSeconds(view.pid()) - cpu0) / wall_s;
  ASSERT_FALSE(dom0.empty()) << glint::testing::readFile(dom_file + "_0.html.err").substr(0, 2000);
  EXPECT_EQ(glint::testing::countOccurrences(dom0, "class=\"aircraft\""), 5);

  // Bus to page: when each message time reached the page (its latency log) against when this test
  // heard it on the bus.
  std::vector<double> latency_ms;
  const std::regex line("(\\d+) ([0-9.]+)");
  const auto pre = dom0.find("id=\"latency-log\"");
  ASSERT_NE(pre, std::string::npos);
  const std::string log = dom0.substr(pre, dom0.find("</pre>", pre) - pre);
  for (std::sregex_iterator it(log.begin(), log.end(), line), end; it != end; ++it) {
    const double heard = clock.heardMs(std::stoll((*it)[1]));
    if (std::isfinite(heard)) latency_ms.push_back(std::stod((*it)[2]) - heard);
  }
  ASSERT_GE(latency_ms.size(), 20u) << "the page received too few snapshots";
  std::sort(latency_ms.begin(), latency_ms.end());
  const double median = latency_ms[latency_ms.size() / 2], p95 = latency_ms[latency_ms.size() * 95 / 100];
  const double worst = latency_ms.back();

  // Observer 2 draws its own estimates.
  const std::string dom2 = chromium("--dump-dom", url + "?observer=2", 2500, dom_file + "_2.html");
  ASSERT_FALSE(dom2.empty());
  EXPECT_EQ(glint::testing::countOccurrences(dom2, "class=\"aircraft\""), 5);
  EXPECT_GE(glint::testing::countOccurrences(dom0, "class=\"estimate\" data-observer=\"0\""), 3);
  EXPECT_GE(glint::testing::countOccurrences(dom2, "class=\"estimate\" data-observer=\"2\""), 3);
  EXPECT_EQ(glint::testing::countOccurrences(dom2, "data-observer=\"0\""), 0);
  EXPECT_EQ(glint::testing::countOccurrences(dom2, "class=\"estimate\" data-observer=\"2\" data-target=\"2\""), 0);

  const std::string png = (std::filesystem::current_path() / "glint_view_page.png").string();
  chromium("--screenshot=" + png + " --window-size=1400,900", url + "?observer=0", 2500, dom_file + "_shot.txt");
  EXPECT_TRUE(std::filesystem::exists(png));
  std::printf("glint-view page: %zu snapshots; bus -> page latency median %.0f ms, 95%% %.0f ms, worst %.0f ms; "
              "server CPU %.1f %% of a core over %.1f s with the page live; screenshot %s\n",
              latency_ms.size(), median, p95, worst, cpu_percent, wall_s, png.c_str());
  RecordProperty("latency_median_ms", static_cast<int>(median));
  RecordProperty("latency_worst_ms", static_cast<int>(worst));
  RecordProperty("server_cpu_percent_x10", static_cast<int>(cpu_percent * 10));
  RecordProperty("screenshot", png);
  EXPECT_LT(p95, 200.0);
  EXPECT_LT(median, 200.0);
  EXPECT_TRUE(view.alive());
  swarm.stop(5s, SIGINT);
  view.signal(SIGINT);
  EXPECT_EQ(view.waitExit(3s), 0) << view.output();
}

namespace {

std::string writeKeyFile(const std::string& name, uint64_t seed) {
  const std::string path = ::testing::TempDir() + "/glint_view_" + name + "_" + std::to_string(getpid());
  std::mt19937_64 rng(seed);
  std::ofstream out(path);
  for (int k = 0; k < 32; ++k) {
    char hex[3];
    std::snprintf(hex, sizeof(hex), "%02x", static_cast<unsigned>(rng() & 0xff));
    out << hex;
  }
  out << "\n";
  return path;
}

glint::relative_poses_t estimates(int64_t utime, int observer, const std::vector<int>& targets) {
  glint::relative_poses_t m{};
  m.utime = utime;
  m.sender_id = observer;
  for (int t : targets) {
    glint::relative_pose_t p{};
    p.utime = utime;
    p.sender_id = observer;
    p.target_id = t;
    p.source = 4;  // fused
    p.sources = 1;
    p.valid = true;
    p.position_m[0] = t - observer;
    p.position_m[2] = 0.0;
    for (int k = 0; k < 4; ++k) p.covariance[5 * k] = 0.01;
    p.num_measurements = 10;
    m.poses.push_back(p);
  }
  m.num_poses = static_cast<int32_t>(m.poses.size());
  return m;
}

glint::status_t heartbeat(int64_t wall_utime, const std::string& process, int id) {
  glint::status_t s{};
  s.utime = wall_utime;
  s.sender_id = id;
  s.process = process;
  s.state = glint::status_t::STATE_RUNNING;
  s.detail = "";
  return s;
}

// The LCM encoding of msg with a trailer from signer.
template <class Msg>
std::vector<uint8_t> signedBytes(glint::runtime::MessageSigner& signer, const std::string& channel, const Msg& msg) {
  auto bytes = encode(msg);
  signer.sign(channel, &bytes);
  return bytes;
}

std::set<int> idsOf(const nlohmann::json& list) {
  std::set<int> ids;
  for (const auto& e : list) ids.insert(e["id"].get<int>());
  return ids;
}

}  // namespace

TEST_F(InNamespace, ViewWithASwarmKeyShowsOnlyVerifiedMessages) {
  using glint::runtime::MessageSigner;
  using glint::runtime::SwarmKey;
  const std::string key_path = writeKeyFile("key", 11), other_key_path = writeKeyFile("other_key", 12);
  const SwarmKey key = SwarmKey::fromFile(key_path), other_key = SwarmKey::fromFile(other_key_path);
  Child view({viewBinary(), "--lcm-url", kTestLcmUrl, "--swarm-key", key_path, "--port", std::to_string(kPort)},
             logPath("view_signed"));
  // The test's own ear: the key, so it hears the view's signed heartbeat.
  LcmBus listener(kTestLcmUrl);
  glint::runtime::installSigning(listener, key, "glint-test", 1);
  glint::testing::Heartbeats beats(listener, "STATUS_VIEW_ALL", "glint-view");
  ASSERT_TRUE(beats.awaitCount(1, 5s)) << view.output();
  const int64_t rejected_before = beats.last.rejected_inputs;

  // Honest senders with the key, and an attacker's buses: none, and another key.
  MessageSigner sim(key, "glint-sim", 1), estimator(key, "glint-estimator/1", 1), agent(key, "glint-agent/1", 1);
  MessageSigner forger(other_key, "glint-sim", 1'000'000);
  LcmBus out(kTestLcmUrl);
  const auto send = [&](const std::string& channel, const std::vector<uint8_t>& bytes) {
    out.publishBytes(channel, bytes.data(), static_cast<uint32_t>(bytes.size()));
    std::this_thread::sleep_for(2ms);  // paced: nothing lost to a full socket buffer
  };
  int64_t bad = 0;
  const int64_t wall0 = std::chrono::duration_cast<std::chrono::microseconds>(
                            std::chrono::system_clock::now().time_since_epoch()).count();
  for (int k = 0; k < 50; ++k) {
    const int64_t t = 1'000'000 + k * 20'000;
    // Verified: three aircraft, observer 1's estimates of 0 and 2, aircraft 1's estimator heartbeat.
    send("TRUTH", signedBytes(sim, "TRUTH", truth(t, 3, 0.0)));
    if (k % 5 == 0) send("REL_POSE_1", signedBytes(estimator, "REL_POSE_1", estimates(t, 1, {0, 2})));
    if (k % 25 == 0)
      send("STATUS_ESTIMATOR_1", signedBytes(estimator, "STATUS_ESTIMATOR_1", heartbeat(wall0 + k * 20'000, "glint-estimator", 1)));
    // Unsigned: aircraft 10 and 11 (truth lists them by id), observer 5, a heartbeat.
    glint::truth_t fake = truth(t + 1000, 2, 50.0);
    fake.agent_id = {10, 11};
    send("TRUTH", encode(fake));
    send("REL_POSE_5", encode(estimates(t, 5, {0, 1})));
    send("STATUS_FAKE_5", encode(heartbeat(wall0, "glint-fake", 5)));
    bad += 3;
    // Forged with another key: aircraft 20, observer 6.
    fake.agent_id = {20, 21};
    send("TRUTH", signedBytes(forger, "TRUTH", fake));
    send("REL_POSE_6", signedBytes(forger, "REL_POSE_6", estimates(t, 6, {0})));
    bad += 2;
    // Signed with the key, then altered (aircraft 2's position moved 100 m): the HMAC fails.
    auto altered = signedBytes(sim, "TRUTH", truth(t + 2000, 3, 0.0));
    glint::truth_t moved = truth(t + 2000, 3, 100.0);
    const auto moved_bytes = encode(moved);
    std::copy(moved_bytes.begin(), moved_bytes.end(), altered.begin());  // same size: the payload swapped
    send("TRUTH", altered);
    // A verified message of aircraft 1's agent moved to another channel (the HMAC covers it).
    glint::agent_state_t state{};
    state.utime = t;
    state.sender_id = 3;
    send("AGENT_STATE_3", signedBytes(agent, "AGENT_STATE_1", state));
    bad += 2;
    // A verified message sent again: a replay.
    if (k % 10 == 0) {
      const auto once = signedBytes(estimator, "REL_POSE_1", estimates(t + 5000, 1, {0, 2}));
      send("REL_POSE_1", once);
      send("REL_POSE_1", once);
      ++bad;
    }
  }
  std::this_thread::sleep_for(300ms);
  ASSERT_TRUE(view.alive()) << view.describeExit() << view.output();

  // Drawn: what the page gets (/state, and the same on /events).
  const auto s = state(kPort);
  ASSERT_FALSE(s.is_null());
  EXPECT_EQ(idsOf(s["aircraft"]), (std::set<int>{0, 1, 2})) << s["aircraft"].dump().substr(0, 400);
  EXPECT_EQ(idsOf(s["observers"]), (std::set<int>{1}));
  for (const auto& a : s["aircraft"]) {
    EXPECT_LT(std::abs(a["p"][0].get<double>() - a["id"].get<int>()), 1e-6) << "an altered or forged position is shown";
    for (const auto& p : a["trail"]) EXPECT_LT(std::abs(p[0].get<double>() - a["id"].get<int>()), 1e-2);
  }
  std::set<int> targets;
  for (const auto& o : s["observers"])
    for (const auto& e : o["estimates"]) targets.insert(e["target"].get<int>());
  EXPECT_EQ(targets, (std::set<int>{0, 2}));
  std::set<std::string> health;
  for (const auto& h : s["health"]) health.insert(h["channel"].get<std::string>());
  EXPECT_EQ(health.count("STATUS_ESTIMATOR_1"), 1u);
  EXPECT_EQ(health.count("STATUS_FAKE_5"), 0u);
  std::set<std::string> rate_channels;
  for (const auto& r : s["rates"]) rate_channels.insert(r["channel"].get<std::string>());
  EXPECT_EQ(rate_channels.count("REL_POSE_5") + rate_channels.count("REL_POSE_6") + rate_channels.count("AGENT_STATE_3"), 0u);

  // Counted: every refused message is in the view's heartbeat as rejected.
  ASSERT_TRUE(beats.awaitNext(3s));
  ASSERT_TRUE(beats.awaitNext(3s));
  const int64_t rejected = beats.last.rejected_inputs - rejected_before;
  std::printf("signed view: %lld bad messages sent (unsigned, other key, altered, other channel, replayed); the view "
              "rejected %lld, shows aircraft %s\n",
              static_cast<long long>(bad), static_cast<long long>(rejected), s["aircraft"].size() == 3 ? "0 1 2" : "?");
  EXPECT_EQ(rejected, bad);
  view.signal(SIGINT);
  EXPECT_EQ(view.waitExit(3s), 0) << view.output();
  const std::string log = view.output();
  EXPECT_NE(log.find("refused"), std::string::npos) << log.substr(0, 2000);
}

TEST_F(InNamespace, ViewReplayButtonsPauseSeekAndChangeSpeed) {
  if (!chromiumPresent()) GTEST_SKIP() << "chromium missing (apt-get install -y chromium): replay page test skipped";
  // A 60 s log: three aircraft's truth at 50 Hz, log time = message time.
  const std::string log_path = ::testing::TempDir() + "/glint_view_replay_" + std::to_string(getpid()) + ".lcmlog";
  constexpr int64_t kFirstUs = 1'000'000;
  {
    glint::runtime::LogWriter log(log_path);
    for (int k = 0; k <= 3000; ++k) {
      const int64_t t = kFirstUs + k * 20'000;
      const auto bytes = encode(truth(t, 3, 0.01 * k));
      log.write(t, "TRUTH", bytes.data(), static_cast<uint32_t>(bytes.size()));
    }
    ASSERT_TRUE(log.sync());
  }
  Child view({viewBinary(), "--log", log_path, "--port", std::to_string(kPort)}, logPath("view_replay"));
  for (int k = 0; k < 50 && state(kPort).is_null(); ++k) std::this_thread::sleep_for(100ms);
  ASSERT_FALSE(state(kPort).is_null()) << view.output();

  glint::view::testing::ChromiumPipe browser(::testing::TempDir() + "/glint_view_cdp_" + std::to_string(getpid()),
                                            logPath("view_replay_chromium"));
  ASSERT_TRUE(browser.started());
  ASSERT_TRUE(browser.open("http://127.0.0.1:" + std::to_string(kPort) + "/"));
  // The shown time: the page's message time (µs) and its replay position (s, as displayed).
  const auto shown = [&] {
    const auto v = browser.evaluate(
        "JSON.stringify([Number(document.getElementById('msg-time').dataset.utime),"
        " Number(document.getElementById('position').textContent), document.getElementById('play').textContent,"
        " document.getElementById('replay').hidden])");
    return v.is_string() ? nlohmann::json::parse(v.get<std::string>(), nullptr, false) : nlohmann::json(nullptr);
  };
  const auto shownS = [&] {
    const auto v = shown();
    return v.is_array() ? (v[0].get<double>() - kFirstUs) * 1e-6 : NAN;
  };
  const auto waitFor = [&](auto pred, std::chrono::milliseconds timeout) {
    const auto until = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < until) {
      if (pred()) return true;
      std::this_thread::sleep_for(50ms);
    }
    return false;
  };
  // The rate of advance of the shown time over wall time, s/s.
  const auto rateOver = [&](std::chrono::milliseconds wall) {
    const double t0 = shownS();
    const auto w0 = std::chrono::steady_clock::now();
    std::this_thread::sleep_for(wall);
    const double t1 = shownS();
    return (t1 - t0) / std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  };
  const auto press = [&](const char* id) { browser.evaluate(std::string("document.getElementById('") + id + "').click()"); };
  const auto choose = [&](const char* id, const std::string& value) {
    browser.evaluate(std::string("(() => { const e = document.getElementById('") + id + "'); e.value = '" + value +
                     "'; e.dispatchEvent(new Event('change')); })()");
  };

  // Playing from the start: the replay controls are shown and time runs.
  ASSERT_TRUE(waitFor([&] { const auto v = shown(); return v.is_array() && !v[3].get<bool>() && v[0].get<double>() > kFirstUs; }, 10s))
      << shown().dump() << view.output();
  // Pause: the shown time stops.
  ASSERT_TRUE(waitFor([&] { return shown()[2] == "pause"; }, 3s));
  press("play");
  ASSERT_TRUE(waitFor([&] { return shown()[2] == "play"; }, 3s)) << "the page did not show the pause";
  std::this_thread::sleep_for(300ms);
  const double paused_at_s = shownS();
  std::this_thread::sleep_for(1500ms);
  const double paused_later_s = shownS();
  EXPECT_EQ(paused_later_s, paused_at_s) << "pause did not freeze the shown time";
  // Play: it runs again, at about real time.
  press("play");
  ASSERT_TRUE(waitFor([&] { return shown()[2] == "pause"; }, 3s));
  std::this_thread::sleep_for(300ms);
  const double rate_1 = rateOver(2000ms);
  EXPECT_GT(shownS(), paused_at_s + 1.5);
  EXPECT_NEAR(rate_1, 1.0, 0.3);
  // Speed 5: five times the rate of advance.
  choose("speed", "5");
  std::this_thread::sleep_for(300ms);
  const double rate_5 = rateOver(2000ms);
  EXPECT_GT(rate_5 / rate_1, 3.8);
  EXPECT_LT(rate_5 / rate_1, 6.2);
  choose("speed", "0.25");
  std::this_thread::sleep_for(300ms);
  const double rate_quarter = rateOver(2000ms);
  EXPECT_GT(rate_quarter / rate_1, 0.15);
  EXPECT_LT(rate_quarter / rate_1, 0.35);
  // Seek, paused: forward to 40 s, then back to 10 s (the model replayed from the start).
  press("play");
  ASSERT_TRUE(waitFor([&] { return shown()[2] == "play"; }, 3s));
  choose("seek", "40");
  EXPECT_TRUE(waitFor([&] { return std::abs(shownS() - 40.0) < 0.05; }, 3s)) << shownS();
  EXPECT_NEAR(shown()[1].get<double>(), 40.0, 0.05);
  choose("seek", "10");
  EXPECT_TRUE(waitFor([&] { return std::abs(shownS() - 10.0) < 0.05; }, 3s)) << shownS();
  EXPECT_NEAR(shown()[1].get<double>(), 10.0, 0.05);
  // The page after a seek back draws the aircraft where they were at 10 s (x = 0.01 k, k = 500).
  const auto x0 = browser.evaluate("document.querySelector('#aircraft tbody tr').children[1].textContent");
  ASSERT_TRUE(x0.is_string());
  EXPECT_NEAR(std::stod(x0.get<std::string>()), 5.0, 0.011);
  std::printf("replay page: paused %.3f -> %.3f s; rate at speed 1 %.2f, at 5 %.2f (x%.2f), at 0.25 %.2f (x%.2f); "
              "seek 40 -> %.3f, seek 10 -> %.3f s\n",
              paused_at_s, paused_later_s, rate_1, rate_5, rate_5 / rate_1, rate_quarter, rate_quarter / rate_1, 40.0,
              shownS());
  EXPECT_TRUE(view.alive());
  view.signal(SIGINT);
  EXPECT_EQ(view.waitExit(3s), 0) << view.output();
}

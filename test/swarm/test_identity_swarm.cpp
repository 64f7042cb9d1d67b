// Identities in live processes, each test in a private network namespace.
//
// A compromised aircraft: aircraft 2's real keys (its controller's, its autopilot bridge's, its
// agent's) in an attacker's hands publish CMD_VEL_1, ODOM_0 and a fake FORMATION at ~100 Hz each.
// The permissions refuse them before any signature is checked; the swarm flies as a clean run
// does (within run-to-run noise), and the deterministic proof is glint-eval and glint-replay on
// the attacked log: with the permissions they give exactly what the log without the attacker's
// records gives. Without the permissions the fake formation in the log is believed.
//
// A flood of forged signatures: the leader's controller hears thousands of forged REL_POSE
// messages a second claiming its estimator's identity; it keeps commanding at 10 Hz of its
// odometry's time, verifies at most the budget's worth of the forged ones and counts the rest.
#include <gtest/gtest.h>
#include <unistd.h>

#include <glint/formation_t.hpp>
#include <glint/odometry_t.hpp>
#include <glint/relative_poses_t.hpp>
#include <glint/status_t.hpp>
#include <glint/truth_t.hpp>
#include <glint/velocity_cmd_t.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <regex>
#include <sstream>
#include <thread>

#include "process_harness.hpp"
#include "signed_run_harness.hpp"
#include "runtime/bus.hpp"
#include "runtime/identity.hpp"
#include "runtime/process.hpp"
#include "runtime/log_file.hpp"
#include "runtime/signing.hpp"

namespace fs = std::filesystem;
using glint::runtime::IdentityKey;
using glint::runtime::LcmBus;
using glint::runtime::Permissions;
using glint::testing::Child;
using glint::testing::InNamespace;
using glint::testing::readJson;
using glint::testing::SwarmRun;
using glint::testing::formationMean;
using glint::testing::rejectedOn;
using namespace std::chrono_literals;

namespace {

std::string scratch(const std::string& name) {
  return ::testing::TempDir() + "/glint_identity_swarm_" + std::to_string(getpid()) + "_" + name;
}

// glint-keys make for n aircraft, into a fresh folder.
std::string makeKeys(int aircraft) {
  const std::string dir = scratch("keys");
  fs::remove_all(dir);
  Child keys({glint::testing::binDir() + "/glint-keys", "make", "--aircraft", std::to_string(aircraft), "--out", dir},
             dir + ".log");
  EXPECT_EQ(keys.waitExit(20000ms), 0) << keys.output();
  return dir;
}

// A bus that signs as one identity with its key from the folder (what holding that key allows),
// on the given buses (a launched swarm's every bus; a lone process's one).
std::unique_ptr<LcmBus> busAs(const std::string& dir, const std::string& identity,
                              const glint::runtime::BusUrls& urls = glint::testing::launchedBuses(3)) {
  auto bus = std::make_unique<LcmBus>(urls);
  auto permissions = std::make_shared<const Permissions>(Permissions::fromFile(dir + "/permissions.yaml"));
  auto key = std::make_unique<IdentityKey>(
      IdentityKey::fromFile(dir + "/keys/" + glint::runtime::identityKeyFileName(identity)));
  glint::runtime::installSigning(*bus, std::move(key), permissions, identity,
                                 static_cast<uint64_t>(glint::runtime::wallClockMicros()));
  return bus;
}



// 3 aircraft, 10 s at speed 2, seed 5, with identities; with attack, aircraft 2's stolen keys.
SwarmRun launch(const std::string& name, const std::string& keys, bool attack) {
  SwarmRun run;
  run.dir = scratch(name);
  fs::remove_all(run.dir);
  Child child({glint::testing::binDir() + "/glint-launch", "--lcm-url", glint::testing::kTestLcmUrl, "--agents", "3",
               "--duration", "10", "--speed", "2", "--seed", "5", "--out", run.dir, "--identities", keys},
              run.dir + ".log");
  auto controller2 = busAs(keys, "glint-controller/2");
  auto bridge2 = busAs(keys, "glint-mavlink/2");
  auto agent2 = busAs(keys, "glint-agent/2");
  int64_t sim_utime = 0;
  controller2->subscribe<glint::truth_t>("TRUTH", [&](const glint::truth_t& t, const std::string&) { sim_utime = t.utime; }, 100);
  controller2->subscribe<glint::status_t>("STATUS_.*", [&](const glint::status_t& s, const std::string& channel) {
    run.rejected[channel] = std::max(run.rejected[channel], s.rejected_inputs);
  }, 1000);
  const auto deadline = std::chrono::steady_clock::now() + 60s;
  while (child.alive() && std::chrono::steady_clock::now() < deadline) {
    controller2->spinOnce(10);
    if (!attack || sim_utime == 0) continue;
    glint::velocity_cmd_t cmd{};
    cmd.utime = sim_utime;
    cmd.sender_id = 1;
    cmd.target_id = 1;
    cmd.mode = glint::velocity_cmd_t::MODE_VELOCITY;
    cmd.vel_mps[0] = 1.0;
    controller2->publish("CMD_VEL_1", cmd);  // controller 2's own key, aircraft 1's motors
    glint::odometry_t odom{};
    odom.utime = sim_utime;
    odom.sender_id = 0;
    odom.vel_mps[0] = 2.0;
    odom.height_m = 1.0;
    bridge2->publish("ODOM_0", odom);  // bridge 2's own key, aircraft 0's odometry
    glint::formation_t f{};
    f.utime = sim_utime;
    f.sender_id = 2;
    f.leader_id = 0;
    f.num_agents = 3;
    f.agent_id = {0, 1, 2};
    f.offset_m = {{0, 0, 0}, {25, 0, 0}, {0, 25, 0}};
    agent2->publish("FORMATION", f);  // agent 2's own key, the swarm's shape
    run.attacks += 3;
  }
  run.exit_code = child.waitExit(10000ms);
  run.output = child.output();
  run.formation_error_m = formationMean(run.output);
  return run;
}

// The log without the records the permissions refuse (the attacker's), and how many were cut.
int64_t withoutRefused(const std::string& in, const std::string& out, const Permissions& permissions) {
  glint::runtime::SignatureTrailer t;
  return glint::testing::copyLogWithout(in, out, [&](const glint::runtime::LogRecord& r) {
    if (glint::testing::trailerOf(r, &t) != glint::runtime::TrailerParse::kOk) return false;
    const int k = permissions.find(t.sender);
    return k < 0 || !permissions.mayPublish(static_cast<std::size_t>(k), r.channel);
  });
}

// What glint-replay published (its records are the unsigned ones), channel and bytes in order.
std::string replayOutput(const std::string& path) {
  glint::runtime::SignatureTrailer t;
  return glint::testing::recordsWhere(path, [&](const glint::runtime::LogRecord& r) {
    return glint::testing::trailerOf(r, &t) == glint::runtime::TrailerParse::kNone && r.channel.rfind("STATUS_", 0) != 0 &&
           r.channel != "LCM_SELF_TEST";
  });
}

std::optional<double> evalFormationMean(const std::string& log, const std::string& permissions, const std::string& out) {
  return glint::testing::evalFormationMean(
      log, permissions.empty() ? std::vector<std::string>{} : std::vector<std::string>{"--permissions", permissions}, out);
}


// A number from a heartbeat's "key=value" detail (-1 when absent).
int64_t detailValue(const std::string& detail, const std::string& key) {
  const auto at = detail.find(key + "=");
  return at == std::string::npos ? -1 : std::stoll(detail.substr(at + key.size() + 1));
}

double cpuSeconds(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto close = text.rfind(')');
  if (close == std::string::npos) return NAN;
  std::istringstream fields(text.substr(close + 2));
  std::string f;
  double ticks = 0;
  for (int k = 0; k < 13 && fields >> f; ++k)
    if (k == 11 || k == 12) ticks += std::stod(f);
  return ticks / static_cast<double>(::sysconf(_SC_CLK_TCK));
}

}  // namespace

TEST_F(InNamespace, ACompromisedAircraftsOwnKeysCommandAndSpoofNobodyElse) {
  const std::string keys = makeKeys(3);
  const SwarmRun clean = launch("clean", keys, false);
  ASSERT_EQ(clean.exit_code, 0) << clean.output;
  const SwarmRun attacked = launch("attacked", keys, true);
  ASSERT_EQ(attacked.exit_code, 0) << attacked.output;
  std::printf("formation error over the run: clean %.3f m, attacked %.3f m; %lld messages signed with aircraft 2's keys\n",
              clean.formation_error_m, attacked.formation_error_m, static_cast<long long>(attacked.attacks));
  ASSERT_TRUE(std::isfinite(clean.formation_error_m)) << clean.output;
  ASSERT_GT(attacked.attacks, 1000);
  // Live runs differ by scheduling; the exact proof is the log below.
  EXPECT_NEAR(attacked.formation_error_m, clean.formation_error_m, 0.2 + 0.6 * clean.formation_error_m);
  for (const auto& [channel, count] : attacked.rejected) std::printf("  %s rejected %lld\n", channel.c_str(), static_cast<long long>(count));
  // Refused where each was aimed: the simulator (aircraft 1's commands), agent 0 and controller 0
  // (aircraft 0's odometry), the controllers and the launcher (the formation).
  EXPECT_GT(rejectedOn(attacked, "STATUS_SIM_ALL"), 200);
  EXPECT_GT(rejectedOn(attacked, "STATUS_AGENT_0"), 200);
  for (int id = 0; id < 3; ++id) EXPECT_GT(rejectedOn(attacked, "STATUS_CONTROLLER_" + std::to_string(id)), 200) << id;
  EXPECT_GT(rejectedOn(attacked, "STATUS_LAUNCH_ALL"), 200);
  EXPECT_EQ(rejectedOn(clean, "STATUS_"), 0);  // every process's own traffic verifies
  EXPECT_GE(clean.rejected.size(), 10u);

  // The log: with the permissions glint-eval scores the attacked log exactly as the log without
  // the attacker's records; without them the fake formation is believed.
  const std::string permissions = keys + "/permissions.yaml";
  const std::string log = attacked.dir + "/swarm.lcmlog";
  const std::string cleaned = attacked.dir + "/without_refused.lcmlog";
  const int64_t cut = withoutRefused(log, cleaned, Permissions::fromFile(permissions));
  EXPECT_GT(cut, 1000);
  const auto with = evalFormationMean(log, permissions, attacked.dir + "/eval_permissions");
  const auto cleaned_eval = evalFormationMean(cleaned, permissions, attacked.dir + "/eval_cleaned");
  const auto without = evalFormationMean(log, "", attacked.dir + "/eval_trusting");
  ASSERT_TRUE(with && cleaned_eval && without);
  std::printf("glint-eval formation error: attacked log with permissions %.3f m, without the attacker's records %.3f m, "
              "trusting every record %.3f m\n",
              *with, *cleaned_eval, *without);
  EXPECT_DOUBLE_EQ(*with, *cleaned_eval);
  EXPECT_GT(*without, 3.0 * *with);

  // glint-replay with the permissions: what it publishes is byte-identical from both logs.
  std::vector<std::string> outputs;
  for (const std::string& in : {log, cleaned}) {
    const std::string out = in + ".replay.lcmlog";
    Child replay({glint::testing::binDir() + "/glint-replay", in, "--out", out, "--controllers", "--permissions", permissions},
                 out + ".log");
    ASSERT_EQ(replay.waitExit(60000ms), 0) << replay.output();
    EXPECT_NE(replay.output().find("0 bad signature, 0 replayed, 0 truncated, 0 unknown sender"), std::string::npos)
        << replay.output();
    outputs.push_back(replayOutput(out));
  }
  ASSERT_GT(outputs[0].size(), 10000u);
  EXPECT_TRUE(outputs[0] == outputs[1]) << "the refused messages changed the replay";
}

TEST_F(InNamespace, AFloodOfForgedSignaturesDoesNotStarveAController) {
  const std::string keys = makeKeys(2);
  Child controller({glint::testing::binDir() + "/glint-controller", "--id", "0", "--leader", "--lcm-url",
                    glint::testing::kTestLcmUrl, "--identities", keys},
                   scratch("controller.log"));
  auto sim = busAs(keys, "glint-sim", glint::runtime::BusUrls{glint::testing::kTestLcmUrl, {}, "", {}});
  int64_t commands = 0;
  std::string detail;
  int beats = 0;
  sim->subscribe<glint::velocity_cmd_t>("CMD_VEL_0", [&](const glint::velocity_cmd_t&, const std::string&) { ++commands; }, 1000);
  sim->subscribe<glint::status_t>("STATUS_CONTROLLER_0", [&](const glint::status_t& s, const std::string&) {
    detail = s.detail;
    ++beats;
  }, 100);
  ASSERT_TRUE(glint::testing::spinUntil(*sim, [&] { return beats >= 1; }, 10000ms)) << controller.output();
  // The forger: estimator 0's name on REL_POSE_0, a key of its own, fresh counters (a failed
  // signature moves no window, so a pool sent over and over costs what fresh forgeries would).
  glint::runtime::MessageSigner forger(IdentityKey::generate(), "glint-estimator/0", 1);
  glint::relative_poses_t poses{};
  poses.sender_id = 0;
  std::vector<std::vector<uint8_t>> pool;
  for (int k = 0; k < 64; ++k) {
    poses.utime = 1'000'000 + k;
    std::vector<uint8_t> bytes(static_cast<std::size_t>(poses.getEncodedSize()));
    poses.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
    forger.sign("REL_POSE_0", &bytes);
    pool.push_back(std::move(bytes));
  }
  LcmBus raw(glint::testing::kTestLcmUrl);  // the forger's bus: sends the bytes as they are
  const double cpu_before = cpuSeconds(controller.pid());
  const auto start = std::chrono::steady_clock::now();
  int64_t forged = 0, odometry = 0;
  int64_t utime = 2'000'000;
  auto next_odom = start;
  while (std::chrono::steady_clock::now() - start < 5s) {
    for (int k = 0; k < 10; ++k, ++forged) {
      const auto& m = pool[static_cast<std::size_t>(forged) % pool.size()];
      raw.publishBytes("REL_POSE_0", m.data(), static_cast<uint32_t>(m.size()));
    }
    if (std::chrono::steady_clock::now() >= next_odom) {  // 50 Hz of honest odometry, the shape each second
      if (odometry % 50 == 0) {
        glint::formation_t f{};
        f.utime = utime;
        f.sender_id = -1;
        f.leader_id = 0;
        f.num_agents = 2;
        f.agent_id = {0, 1};
        f.offset_m = {{0, 0, 0}, {2, 0, 0}};
        sim->publish("FORMATION", f);
      }
      glint::odometry_t odom{};
      odom.utime = utime += 20'000;
      odom.sender_id = 0;
      odom.height_m = 1.0;
      sim->publish("ODOM_0", odom);
      ++odometry;
      next_odom += 20ms;
    }
    sim->spinOnce(0);
    std::this_thread::sleep_for(1ms);
  }
  const double flood_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double cpu_s = cpuSeconds(controller.pid()) - cpu_before;
  glint::testing::spinUntil(*sim, [&] { return false; }, 1500ms);  // the last commands and a heartbeat
  const int64_t verified = detailValue(detail, "verified"), bad = detailValue(detail, "bad_signature"),
                over = detailValue(detail, "over_budget");
  std::printf("%lld forged in %.1f s (%.0f/s), %lld odometry: %lld commands back; the controller verified %lld, "
              "%lld bad, %lld over budget; its CPU %.1f %% of a core\n",
              static_cast<long long>(forged), flood_s, forged / flood_s, static_cast<long long>(odometry),
              static_cast<long long>(commands), static_cast<long long>(verified), static_cast<long long>(bad),
              static_cast<long long>(over), 100.0 * cpu_s / flood_s);
  EXPECT_EQ(controller.stop(2000ms), 0) << controller.output();
  ASSERT_GT(forged / flood_s, 3000.0);
  // The leader commands on every fifth odometry message (10 Hz of its 50 Hz): all of them came,
  // the flood never delays the honest sender.
  EXPECT_GE(commands, odometry / 5 * 95 / 100) << controller.output();
  // The forged ones cost at most the budget (50 + 200/s, with the heartbeat's second of slack)
  // beside the honest ones; the rest are counted unverified.
  ASSERT_GE(verified, 0) << detail;
  EXPECT_LE(verified, odometry + 50 + static_cast<int64_t>(200 * (flood_s + 2.5))) << detail;
  EXPECT_GT(over, forged / 2) << detail;
  EXPECT_GT(bad, 0) << detail;
  // Without the budget the forged messages alone would take forged/s x ~75 us of a core.
  EXPECT_LT(cpu_s / flood_s, 0.5);
}

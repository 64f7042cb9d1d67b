// A swarm with a key, inside a private network namespace, while a process without the key
// injects a fake CMD_VEL_1, fake UWB_RANGE and a fake FORMATION: without the key the spoofing
// moves the swarm (and the formation error is scored against the fake shape); with it the
// swarm's processes refuse and count every spoofed message and the run's formation error equals
// a clean run's within noise. The recorder (glint-record) keeps the signed traffic; glint-eval reads the log
// (with the key: only signed messages count); glint-replay of the signed log is byte-identical,
// and byte-identical to the replay of the same log with every spoofed message cut out: the
// deterministic proof that the refused messages changed nothing (two live runs differ by
// scheduling, so they are compared only within noise).
#include <gtest/gtest.h>
#include <unistd.h>

#include <glint/formation_t.hpp>
#include <glint/status_t.hpp>
#include <glint/truth_t.hpp>
#include <glint/uwb_range_t.hpp>
#include <glint/velocity_cmd_t.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <regex>
#include <sstream>

#include "runtime/bus.hpp"
#include "runtime/log_file.hpp"
#include "runtime/signing.hpp"
#include "process_harness.hpp"
#include "signed_run_harness.hpp"

namespace fs = std::filesystem;
using glint::runtime::LcmBus;
using glint::testing::Child;
using glint::testing::InNamespace;
using namespace std::chrono_literals;

namespace {

using glint::testing::readFile;  // process_harness.hpp
using glint::testing::readJson;
using glint::testing::SwarmRun;
using glint::testing::formationMean;
using glint::testing::rejectedOn;


std::string keyFile() {
  const std::string path = ::testing::TempDir() + "/glint_swarm_key_" + std::to_string(getpid());
  std::mt19937_64 rng(std::random_device{}());
  std::ofstream out(path);
  for (int k = 0; k < 32; ++k) {
    char hex[3];
    std::snprintf(hex, sizeof(hex), "%02x", static_cast<unsigned>(rng() & 0xff));
    out << hex;
  }
  out << "\n";
  return path;
}


// One glint-launch run (3 aircraft, 10 s at speed 2, seed 5); with spoof, this keyless process
// publishes a fake command to aircraft 1, a fake range 0-1 and a fake formation shape at ~100 Hz
// each, on the simulator's message time.
SwarmRun launch(const std::string& name, const std::string& key, bool spoof) {
  SwarmRun run;
  run.dir = ::testing::TempDir() + "/glint_signed_" + name + "_" + std::to_string(getpid());
  fs::remove_all(run.dir);
  std::vector<std::string> argv{glint::testing::binDir() + "/glint-launch", "--lcm-url", glint::testing::kTestLcmUrl,
                                "--agents", "3", "--duration", "10", "--speed", "2", "--seed", "5", "--out", run.dir};
  if (!key.empty()) argv.insert(argv.end(), {"--swarm-key", key});
  Child child(argv, ::testing::TempDir() + "/glint_signed_" + name + "_" + std::to_string(getpid()) + ".log");
  LcmBus bus(glint::testing::launchedBuses(3));  // no key: what anyone on the aircraft's host can do
  int64_t sim_utime = 0;
  bus.subscribe<glint::truth_t>("TRUTH", [&](const glint::truth_t& t, const std::string&) { sim_utime = t.utime; }, 100);
  bus.subscribe<glint::status_t>("STATUS_.*", [&](const glint::status_t& s, const std::string& channel) {
    run.rejected[channel] = std::max(run.rejected[channel], s.rejected_inputs);
  }, 1000);
  const auto deadline = std::chrono::steady_clock::now() + 60s;
  while (child.alive() && std::chrono::steady_clock::now() < deadline) {
    bus.spinOnce(10);
    if (!spoof || sim_utime == 0) continue;
    glint::velocity_cmd_t cmd{};
    cmd.utime = sim_utime;
    cmd.sender_id = 1;
    cmd.target_id = 1;
    cmd.mode = glint::velocity_cmd_t::MODE_VELOCITY;
    cmd.vel_mps[0] = 1.0;
    bus.publish("CMD_VEL_1", cmd);
    glint::uwb_range_t range{};
    range.utime = sim_utime;
    range.sender_id = -1;
    range.initiator_id = 0;
    range.responder_id = 1;
    range.range_m = 30.0;
    bus.publish("UWB_RANGE", range);
    glint::formation_t f{};
    f.utime = sim_utime;
    f.sender_id = -1;
    f.leader_id = 0;
    f.num_agents = 3;
    f.agent_id = {0, 1, 2};
    f.offset_m = {{0, 0, 0}, {25, 0, 0}, {0, 25, 0}};
    bus.publish("FORMATION", f);
    run.attacks += 3;
  }
  run.exit_code = child.waitExit(10000ms);
  run.output = child.output();
  run.formation_error_m = formationMean(run.output);
  return run;
}

// Copies the log without its unsigned records (what the keyless process sent); returns how many
// were cut.
int64_t withoutUnsigned(const std::string& in, const std::string& out) {
  glint::runtime::SignatureTrailer t;
  return glint::testing::copyLogWithout(in, out, [&](const glint::runtime::LogRecord& r) {
    return glint::testing::trailerOf(r, &t) == glint::runtime::TrailerParse::kNone;
  });
}

// The signed records of a log, in order: channel and bytes of each; the status reports left out
// (they count the refusals, so they are meant to differ).
std::string signedRecords(const std::string& path) {
  glint::runtime::SignatureTrailer t;
  return glint::testing::recordsWhere(path, [&](const glint::runtime::LogRecord& r) {
    return glint::testing::trailerOf(r, &t) != glint::runtime::TrailerParse::kNone && r.channel.rfind("STATUS_", 0) != 0;
  });
}


std::optional<double> evalFormationMean(const std::string& dir, const std::string& key, const std::string& out,
                                        std::string log = "") {
  if (log.empty()) log = dir + "/swarm.lcmlog";
  return glint::testing::evalFormationMean(log, key.empty() ? std::vector<std::string>{} : std::vector<std::string>{"--swarm-key", key}, out);
}

}  // namespace

TEST_F(InNamespace, SwarmKeyMakesSpoofedCommandRangesAndFormationChangeNothing) {
  const std::string key = keyFile();
  const SwarmRun clean = launch("clean", key, false);
  ASSERT_EQ(clean.exit_code, 0) << clean.output;
  const SwarmRun attacked = launch("attacked", key, true);
  ASSERT_EQ(attacked.exit_code, 0) << attacked.output;
  const SwarmRun open = launch("open", "", true);  // the same attack on a swarm without a key
  ASSERT_EQ(open.exit_code, 0) << open.output;
  std::printf("formation error over the run: clean (key) %.3f m, attacked (key) %.3f m, attacked (no key) %.3f m; "
              "%lld spoofed messages\n",
              clean.formation_error_m, attacked.formation_error_m, open.formation_error_m,
              static_cast<long long>(attacked.attacks));
  ASSERT_TRUE(std::isfinite(clean.formation_error_m)) << clean.output;
  ASSERT_GT(attacked.attacks, 1000);

  // Without the key the spoofing works: the run is scored against the fake 25 m shape.
  EXPECT_GT(open.formation_error_m, clean.formation_error_m + 5.0);
  // With it the attacked run's error is the clean run's, within run-to-run noise: live processes
  // on a loaded machine are not repeatable (0.49 against 0.71 m seen under a parallel suite), so
  // this bound only tells the keyed runs from the keyless one; the exact proof is the replay below.
  EXPECT_NEAR(attacked.formation_error_m, clean.formation_error_m, 0.2 + 0.6 * clean.formation_error_m);

  // Every spoofed message is refused and counted, where it was aimed: the simulator (commands),
  // the agents (ranges), the controllers and the launcher (formation).
  for (const auto& [channel, count] : attacked.rejected) std::printf("  %s rejected %lld\n", channel.c_str(), static_cast<long long>(count));
  EXPECT_GT(rejectedOn(attacked, "STATUS_SIM_ALL"), 200);
  EXPECT_GT(rejectedOn(attacked, "STATUS_AGENT_0"), 200);
  EXPECT_GT(rejectedOn(attacked, "STATUS_AGENT_1"), 200);
  for (int id = 0; id < 3; ++id) EXPECT_GT(rejectedOn(attacked, "STATUS_CONTROLLER_" + std::to_string(id)), 200) << id;
  EXPECT_GT(rejectedOn(attacked, "STATUS_LAUNCH_ALL"), 200);
  // A clean run with the key refuses nothing: every process's own traffic verifies.
  EXPECT_EQ(rejectedOn(clean, "STATUS_"), 0);
  EXPECT_GE(clean.rejected.size(), 10u);  // 9 swarm processes and the launcher heard

  // The recorder kept the signed traffic; glint-eval reads it. With the key it counts only
  // the swarm's own messages and scores the real formation; without it the fake shape in the
  // log is believed (the log holds what anyone published).
  const auto clean_eval = evalFormationMean(clean.dir, key, clean.dir + "/eval_key");
  const auto attacked_eval = evalFormationMean(attacked.dir, key, attacked.dir + "/eval_key");
  const auto attacked_eval_keyless = evalFormationMean(attacked.dir, "", attacked.dir + "/eval_nokey");
  ASSERT_TRUE(clean_eval && attacked_eval && attacked_eval_keyless);
  std::printf("glint-eval formation error: clean %.3f m, attacked (key) %.3f m, attacked (no key) %.3f m\n", *clean_eval,
              *attacked_eval, *attacked_eval_keyless);
  EXPECT_NEAR(*attacked_eval, *clean_eval, 0.2 + 0.6 * *clean_eval);
  // The attacked log with the spoofed messages cut out scores exactly the same with the key.
  const std::string log = attacked.dir + "/swarm.lcmlog";
  const std::string log_signed_only = attacked.dir + "/signed_only.lcmlog";
  const int64_t cut = withoutUnsigned(log, log_signed_only);
  EXPECT_GT(cut, 1000);
  const auto signed_only_eval = evalFormationMean(attacked.dir, key, attacked.dir + "/eval_signed_only", log_signed_only);
  ASSERT_TRUE(signed_only_eval);
  EXPECT_DOUBLE_EQ(*signed_only_eval, *attacked_eval);
  // (How far depends on how the fake and the real shape interleave in the log: 5 to 23 m seen.)
  EXPECT_GT(*attacked_eval_keyless, 3.0 * *clean_eval);

  // glint-replay of the signed log: verified with the key, byte-identical run to run, and
  // byte-identical to the replay of the log without the spoofed messages.
  std::vector<std::string> outputs;
  for (int k = 0; k < 3; ++k) {
    const std::string out = attacked.dir + "/replay" + std::to_string(k) + ".lcmlog";
    Child replay({glint::testing::binDir() + "/glint-replay", k < 2 ? log : log_signed_only, "--out", out, "--controllers",
                  "--swarm-key", key},
                 attacked.dir + "/replay" + std::to_string(k) + ".log");
    ASSERT_EQ(replay.waitExit(60000ms), 0) << replay.output();
    // Only the spoofed messages are refused; the log's own, fanned out to three estimators and
    // three controllers, verify once each.
    EXPECT_NE(replay.output().find(", 0 bad signature, 0 replayed, 0 truncated"), std::string::npos) << replay.output();
    EXPECT_EQ(replay.output().find("refused 0 unsigned") == std::string::npos, k < 2) << replay.output();
    // The replay passes its input through; its signed records are the log's own and what it
    // published. (Their log timestamps are the latest input's, a refused one included, so only
    // channels and bytes are compared.)
    outputs.push_back(signedRecords(out));
  }
  ASSERT_GT(outputs[0].size(), 100000u);
  EXPECT_TRUE(outputs[0] == outputs[1]) << "glint-replay with a swarm key is not byte-identical run to run";
  EXPECT_TRUE(outputs[0] == outputs[2]) << "the refused spoofed messages changed the replay";
}

// Replay of a recorded run, inside a private network namespace: glint-replay gives a
// byte-identical log every time and the live run's figures; lcm-logplayer of the recorded
// sensor channels drives live glint-estimator processes to the offline replay's poses.
//
// One swarm run (glint-launch, 3 aircraft, 8 s of simulated time at speed 4) is recorded once and
// shared by the tests of this file.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <unistd.h>

#include <glint/agent_state_t.hpp>
#include <glint/relative_poses_t.hpp>
#include <glint/status_t.hpp>
#include <lcm/lcm-cpp.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

#include "runtime/bus.hpp"
#include "process_harness.hpp"

namespace fs = std::filesystem;
using glint::runtime::Bus;
using glint::testing::Child;
using glint::testing::InNamespace;
using namespace std::chrono_literals;

namespace {

using glint::testing::readFile;  // process_harness.hpp
using glint::testing::readJson;

// The run every test of this file uses, recorded (and evaluated) on first use. ctest runs each
// test in a process of its own: the run is kept in TempDir and reused while the binaries that
// made it are unchanged (a stamp of their sizes and times), under a lock for parallel ctest.
struct RecordedRun {
  std::string dir, log, error;
};

std::string binariesStamp() {
  std::string stamp;
  for (const char* name : {"glint-launch", "glint-sim", "glint-agent", "glint-estimator", "glint-controller", "glint-eval",
                           "glint-replay"}) {
    std::error_code ec;
    const fs::path p = fs::path(glint::testing::binDir()) / name;
    const auto size = fs::file_size(p, ec);
    const auto time = fs::last_write_time(p, ec).time_since_epoch().count();
    stamp += std::string(name) + " " + std::to_string(size) + " " + std::to_string(time) + "\n";
  }
  return stamp;
}

const RecordedRun& recordedRun() {
  static RecordedRun run;
  static bool done = false;
  if (done) return run;
  done = true;
  // One run folder per build tree: parallel builds (or checkouts) must not share a recording.
  const std::string tag = std::to_string(std::hash<std::string>{}(glint::testing::binDir()) % 1000000007u);
  run.dir = ::testing::TempDir() + "/glint_replay_run_" + tag;
  run.log = run.dir + "/swarm.lcmlog";
  const int lock = ::open((run.dir + ".lock").c_str(), O_CREAT | O_RDWR, 0644);
  if (lock >= 0) ::flock(lock, LOCK_EX);
  const std::string stamp = binariesStamp(), stamp_path = run.dir + "/stamp";
  if (readFile(stamp_path) != stamp) {
    fs::remove_all(run.dir);
    Child launch({glint::testing::binDir() + "/glint-launch", "--lcm-url", glint::testing::kTestLcmUrl, "--agents", "3",
                  "--duration", "8", "--speed", "4", "--out", run.dir},
                 run.dir + ".launch.log");
    if (launch.waitExit(40000ms) != 0) {
      run.error = "glint-launch failed:\n" + launch.output();
    } else {
      Child eval({glint::testing::binDir() + "/glint-eval", run.log, "--out", run.dir + "/eval-live", "--no-plots"},
                 run.dir + ".eval_live.log");
      if (eval.waitExit(30000ms) != 0) run.error = "glint-eval of the live log failed:\n" + eval.output();
    }
    if (run.error.empty()) std::ofstream(stamp_path) << stamp;
  }
  if (lock >= 0) ::close(lock);  // releases the lock
  return run;
}

// glint-replay LOG --out OUT [extra...]; the exit code, the output in *output.
int runReplay(const std::string& in, const std::string& out, std::vector<std::string> extra, std::string* output) {
  std::vector<std::string> argv{glint::testing::binDir() + "/glint-replay", in, "--out", out};
  argv.insert(argv.end(), extra.begin(), extra.end());
  Child replay(argv, out + ".stderr");
  const int code = replay.waitExit(30000ms);
  if (output != nullptr) *output = replay.output();
  return code;
}

using PoseKey = std::tuple<int, int64_t, int>;  // observer, utime (µs), target
std::map<PoseKey, glint::relative_pose_t> posesIn(const std::string& log, std::map<std::string, int>* channels = nullptr) {
  std::map<PoseKey, glint::relative_pose_t> poses;
  lcm::LogFile file(log, "r");
  while (const lcm::LogEvent* e = file.readNextEvent()) {
    if (channels != nullptr) ++(*channels)[e->channel];
    if (e->channel.rfind("REL_POSE_", 0) != 0) continue;
    glint::relative_poses_t msg;
    if (msg.decode(e->data, 0, e->datalen) < 0) continue;
    for (const auto& p : msg.poses) poses[{msg.sender_id, msg.utime, p.target_id}] = p;
  }
  return poses;
}

// Largest position / yaw difference over the poses of `reference` that `other` also holds (both
// valid); *missing counts the reference poses `other` lacks.
struct PoseDiff {
  double max_position_m = 0, max_yaw_rad = 0;
  int compared = 0, missing = 0, validity_differs = 0;
};
PoseDiff comparePoses(const std::map<PoseKey, glint::relative_pose_t>& reference,
                      const std::map<PoseKey, glint::relative_pose_t>& other) {
  PoseDiff d;
  for (const auto& [key, a] : reference) {
    auto it = other.find(key);
    if (it == other.end()) {
      ++d.missing;
      continue;
    }
    const auto& b = it->second;
    if (a.valid != b.valid || a.stale != b.stale) {
      ++d.validity_differs;
      continue;
    }
    if (!a.valid) continue;
    ++d.compared;
    const double dp = std::sqrt(std::pow(a.position_m[0] - b.position_m[0], 2) + std::pow(a.position_m[1] - b.position_m[1], 2) +
                                std::pow(a.position_m[2] - b.position_m[2], 2));
    const double dyaw = std::abs(std::remainder(a.yaw_rad - b.yaw_rad, 2 * M_PI));
    d.max_position_m = std::max(d.max_position_m, dp);
    d.max_yaw_rad = std::max(d.max_yaw_rad, dyaw);
  }
  return d;
}

class Replay : public InNamespace {
 protected:
  void SetUp() override {
    InNamespace::SetUp();
    if (IsSkipped()) return;
    const auto& run = recordedRun();
    ASSERT_TRUE(run.error.empty()) << run.error;
  }
  const RecordedRun& run() const { return recordedRun(); }
};

}  // namespace

// (a) The same log gives a byte-identical output log every time, with and without controllers;
// the recorded REL_POSE_* are replaced by the replay's own, every other event is copied.
TEST_F(Replay, TwoOfflineReplaysAreByteIdentical) {
  const std::string r1 = run().dir + "/replay1.lcmlog", r2 = run().dir + "/replay2.lcmlog";
  std::string output;
  ASSERT_EQ(runReplay(run().log, r1, {}, &output), 0) << output;
  EXPECT_NE(output.find("0 malformed"), std::string::npos) << output;
  ASSERT_EQ(runReplay(run().log, r2, {"--quiet"}, &output), 0) << output;
  EXPECT_TRUE(output.empty()) << "--quiet printed: " << output;
  const std::string a = readFile(r1), b = readFile(r2);
  ASSERT_GT(a.size(), 10000u);
  EXPECT_TRUE(a == b) << "two replays of one log differ (" << a.size() << " vs " << b.size() << " bytes)";

  std::map<std::string, int> in_channels, out_channels;
  const auto recorded = posesIn(run().log, &in_channels);
  const auto replayed = posesIn(r1, &out_channels);
  for (const auto& [channel, count] : in_channels) {
    if (channel.rfind("REL_POSE_", 0) == 0 || channel.rfind("POSE_SUMMARY_", 0) == 0) continue;  // replaced
    EXPECT_EQ(out_channels[channel], count) << channel << " not copied one to one";
  }
  for (int i = 0; i < 3; ++i) {  // one REL_POSE_<i> per own AGENT_STATE_<i>
    const std::string id = std::to_string(i);
    EXPECT_EQ(out_channels["REL_POSE_" + id], in_channels["AGENT_STATE_" + id]) << "observer " << i;
    EXPECT_EQ(out_channels["POSE_SUMMARY_" + id], in_channels["POSE_SUMMARY_" + id]) << "observer " << i;  // 2 Hz of message time
  }
  EXPECT_GT(replayed.size(), 400u);  // 3 observers x 2 neighbours x 10 Hz x ~8 s

  const std::string c1 = run().dir + "/replay_ctl1.lcmlog", c2 = run().dir + "/replay_ctl2.lcmlog";
  ASSERT_EQ(runReplay(run().log, c1, {"--controllers", "--quiet"}, &output), 0) << output;
  ASSERT_EQ(runReplay(run().log, c2, {"--controllers", "--quiet"}, &output), 0) << output;
  EXPECT_TRUE(readFile(c1) == readFile(c2)) << "two replays with --controllers differ";
  std::map<std::string, int> ctl_channels;
  posesIn(c1, &ctl_channels);
  for (int i = 0; i < 3; ++i) EXPECT_GT(ctl_channels["CMD_VEL_" + std::to_string(i)], 50) << "CMD_VEL_" << i;
}

// (b) glint-eval reads the replayed log; its figures match the live run's. The replay feeds
// every EstimatorNode the AGENT_STATE sequence lcm-logger recorded, which on loopback is the
// sequence each live estimator received (one multicast group, no drops at 30 messages/s), so the
// poses are the live ones to the last bit unless a datagram was lost; 5 % (the tolerance glint
// promises for replayed figures) is the test's limit, and the pose-by-pose comparison below shows
// how close it really is.
TEST_F(Replay, ReplayedFiguresMatchTheLiveRun) {
  const std::string r = run().dir + "/replay_eval.lcmlog";
  std::string output;
  ASSERT_EQ(runReplay(run().log, r, {"--quiet"}, &output), 0) << output;
  Child eval({glint::testing::binDir() + "/glint-eval", r, "--out", run().dir + "/eval-replay", "--no-plots"},
             run().dir + ".eval_replay.log");
  ASSERT_EQ(eval.waitExit(30000ms), 0) << eval.output();
  const auto live = readJson(run().dir + "/eval-live/summary.json");
  const auto replay = readJson(run().dir + "/eval-replay/summary.json");
  ASSERT_TRUE(live.is_object() && replay.is_object());

  auto within = [](const nlohmann::json& a, const nlohmann::json& b, const std::string& what) {
    ASSERT_TRUE(a.is_number() && b.is_number()) << what << ": live " << a << ", replay " << b;
    const double x = a.get<double>(), y = b.get<double>();
    EXPECT_LE(std::abs(x - y), 0.05 * std::abs(x) + 1e-9) << what << ": live " << x << ", replay " << y;
    std::printf("  %-32s live %.6f  replay %.6f  (%.3g %%)\n", what.c_str(), x, y, x != 0 ? 100 * std::abs(x - y) / std::abs(x) : 0.0);
  };
  within(live["relative_error_m"]["mean"], replay["relative_error_m"]["mean"], "relative_error_m.mean");
  within(live["heading_error_deg"]["mean"], replay["heading_error_deg"]["mean"], "heading_error_deg.mean");
  for (int a = 0; a < 3; ++a)
    within(live["mae_m"]["uwb"][a], replay["mae_m"]["uwb"][a], "mae_m.uwb[" + std::to_string(a) + "]");
  within(live["num_estimates"], replay["num_estimates"], "num_estimates");
  within(live["formation_error_m"]["mean"], replay["formation_error_m"]["mean"], "formation_error_m.mean");
  if (live["convergence_time_s"].is_number() || replay["convergence_time_s"].is_number()) {
    ASSERT_TRUE(live["convergence_time_s"].is_number() && replay["convergence_time_s"].is_number())
        << live["convergence_time_s"] << " vs " << replay["convergence_time_s"];
    // 0.1 s bins: one bin either way, or 5 %.
    EXPECT_LE(std::abs(live["convergence_time_s"].get<double>() - replay["convergence_time_s"].get<double>()),
              std::max(0.1 + 1e-9, 0.05 * live["convergence_time_s"].get<double>()));
  }

  // Pose by pose. A recorder starved of CPU can still lose an AGENT_STATE the live estimators
  // did get (glint-record counts it; lcm-logger would not): then the live REL_POSE_<j> of
  // that time has no AGENT_STATE_<j> in the log, and the replay lacks that pose (and drifts from
  // the live estimates for a while after). Concurrent senders may also reach two receivers in a
  // different order. Both are properties of the recording, not of the replay; they are counted.
  std::set<std::pair<int, int64_t>> states_in_log;  // (sender, utime)
  {
    lcm::LogFile file(run().log, "r");
    while (const lcm::LogEvent* e = file.readNextEvent()) {
      if (e->channel.rfind("AGENT_STATE_", 0) != 0) continue;
      glint::agent_state_t msg;
      if (msg.decode(e->data, 0, e->datalen) >= 0) states_in_log.insert({msg.sender_id, msg.utime});
    }
  }
  const auto recorded = posesIn(run().log), replayed = posesIn(r);
  int logger_lost = 0, unexplained_missing = 0, exact = 0, valid_both = 0;
  for (const auto& [key, pose] : recorded) {
    const auto& [observer, utime, target] = key;
    const bool state_logged = states_in_log.count({observer, utime}) > 0;
    auto it = replayed.find(key);
    if (it == replayed.end()) {
      (state_logged ? unexplained_missing : logger_lost) += 1;
      continue;
    }
    if (!pose.valid || !it->second.valid) continue;
    ++valid_both;
    const auto& q = it->second;
    if (pose.position_m[0] == q.position_m[0] && pose.position_m[1] == q.position_m[1] &&
        pose.position_m[2] == q.position_m[2] && pose.yaw_rad == q.yaw_rad)
      ++exact;
  }
  const auto d = comparePoses(recorded, replayed);
  std::printf("  live vs replay: %zu live poses, %d missing from the replay (%d: the logger lost the observer's "
              "own agent state), %d of %d valid poses bit-identical, max |dp| %.3g m, max |dyaw| %.3g rad\n",
              recorded.size(), d.missing, logger_lost, exact, valid_both, d.max_position_m, d.max_yaw_rad);
  EXPECT_EQ(unexplained_missing, 0) << "the replay lacks live poses whose agent state is in the log";
}

// The launcher's progress line and glint-eval's summary.json compute the formation error with
// one function (FormationErrorMean): the run mean the launcher prints last equals the summary's.
TEST_F(Replay, ProgressLineFormationErrorEqualsTheSummary) {
  const std::string launch_output = readFile(run().dir + ".launch.log");
  const std::string key = "formation error over the run: mean ";
  const auto at = launch_output.rfind(key);
  ASSERT_NE(at, std::string::npos) << launch_output;
  const double printed_m = std::stod(launch_output.substr(at + key.size()));
  const auto live = readJson(run().dir + "/eval-live/summary.json");
  ASSERT_TRUE(live["formation_error_m"]["mean"].is_number());
  // The same samples give the same mean; a loaded machine can make the launcher or the logger
  // miss a TRUTH message (UDP), and then only the samples both heard agree.
  const auto samples_at = launch_output.find("(", at);
  ASSERT_NE(samples_at, std::string::npos) << launch_output;
  const long printed_samples = std::stol(launch_output.substr(samples_at + 1));
  const long logged_samples = live["formation_error_m"]["samples"].get<long>();
  ASSERT_GT(logged_samples, 100);
  if (printed_samples == logged_samples) {
    EXPECT_NEAR(printed_m, live["formation_error_m"]["mean"].get<double>(), 1e-6);
  } else {
    std::printf("  the launcher took %ld TRUTH samples, the log holds %ld\n", printed_samples, logged_samples);
    EXPECT_LE(std::abs(printed_samples - logged_samples), logged_samples / 50);
    EXPECT_NEAR(printed_m, live["formation_error_m"]["mean"].get<double>(), 0.02 * printed_m);
  }
}

// (c) lcm-logplayer plays the recorded run minus the estimators' own output channels (REL_POSE_*
// and their heartbeats) into three live glint-estimator processes. The live estimators receive
// the AGENT_STATE sequence in the log's order from a single sender, and their code is the offline
// replay's (EstimatorNode), so every offline pose must come out, to within 1e-9 m and 1e-9 rad
// (LCM carries doubles bit-exact; the tolerance only absorbs nothing-but-rounding). A lost
// datagram would break the sequence and fail the test — which is what it is meant to catch.
TEST_F(Replay, LogplayerDrivesLiveEstimatorsToTheOfflinePoses) {
  const std::string offline_log = run().dir + "/replay_offline.lcmlog";
  std::string output;
  ASSERT_EQ(runReplay(run().log, offline_log, {"--quiet"}, &output), 0) << output;
  const auto offline = posesIn(offline_log);
  ASSERT_GT(offline.size(), 400u);

  glint::runtime::LcmBus bus(glint::testing::kTestLcmUrl);
  std::map<PoseKey, glint::relative_pose_t> live;
  int recorded_channel_heard = 0;
  std::set<int> estimators_up;
  bus.subscribe<glint::relative_poses_t>("REL_POSE_[0-9]+", [&](const glint::relative_poses_t& msg, const std::string&) {
    for (const auto& p : msg.poses) live[{msg.sender_id, msg.utime, p.target_id}] = p;
  }, 10000);
  bus.subscribe<glint::status_t>("STATUS_ESTIMATOR_[0-9]+", [&](const glint::status_t& s, const std::string&) {
    if (s.process == "glint-estimator") estimators_up.insert(s.sender_id);
  }, 100);
  // Something the player must play (it is not an estimator output): proves the regex lets it through.
  bus.subscribe<glint::status_t>("STATUS_SIM_.*", [&](const glint::status_t&, const std::string&) { ++recorded_channel_heard; }, 100);

  std::vector<std::unique_ptr<Child>> estimators;
  for (int i = 0; i < 3; ++i) {
    const std::string id = std::to_string(i);
    estimators.push_back(std::make_unique<Child>(
        std::vector<std::string>{glint::testing::binDir() + "/glint-estimator", "--id", id, "--lcm-url",
                                 glint::testing::kTestLcmUrl, "--estimator", "aml", "--tau", "8"},
        logPath("logplayer_estimator_" + id)));
  }
  const auto up_deadline = std::chrono::steady_clock::now() + 5s;
  while (estimators_up.size() < 3 && std::chrono::steady_clock::now() < up_deadline) bus.spinOnce(20);
  ASSERT_EQ(estimators_up.size(), 3u) << "not every glint-estimator sent a heartbeat";

  // The README's command.
  Child player({"lcm-logplayer", "--lcm-url=" + std::string(glint::testing::kTestLcmUrl),
                "--regexp=(?!REL_POSE_|STATUS_ESTIMATOR_).*", run().log},
               logPath("lcm_logplayer"));
  const auto deadline = std::chrono::steady_clock::now() + 20s;
  while (player.alive() && std::chrono::steady_clock::now() < deadline) bus.spinOnce(20);
  ASSERT_FALSE(player.alive()) << "lcm-logplayer did not finish within 20 s";
  EXPECT_EQ(player.exitCode(), 0) << player.output();
  const auto drain_until = std::chrono::steady_clock::now() + 500ms;
  while (std::chrono::steady_clock::now() < drain_until) bus.spinOnce(20);
  for (auto& e : estimators) {
    e->signal(SIGTERM);
    EXPECT_EQ(e->waitExit(1000ms), 0) << e->output();
  }

  EXPECT_GT(recorded_channel_heard, 0) << "the player's regex held back channels it should play";
  const auto d = comparePoses(offline, live);
  std::printf("  logplayer vs offline: %zu live poses, %d compared, %d missing, %d validity differs, max |dp| %.3g m, "
              "max |dyaw| %.3g rad\n", live.size(), d.compared, d.missing, d.validity_differs, d.max_position_m, d.max_yaw_rad);
  EXPECT_EQ(d.missing, 0);
  EXPECT_EQ(d.validity_differs, 0);
  EXPECT_EQ(live.size(), offline.size()) << "the live estimators published poses the offline replay did not";
  EXPECT_GT(d.compared, 300);
  EXPECT_LE(d.max_position_m, 1e-9);
  EXPECT_LE(d.max_yaw_rad, 1e-9);
}

// glint-eval's reading of a log (swarm/eval_log.cpp) on a small log written here: each pose
// sorted into evaluated / invalid / stale / non-finite / self, the estimate's time and covariance
// taken from the pose, repeated FORMATION shapes kept once, commands' speeds, the first DATASET,
// heartbeats per channel, garbage counted per channel; the REL_POSE channel names parsed
// strictly; an unreadable log a clear error.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <string>

#include <glint/agent_state_t.hpp>
#include <glint/dataset_info_t.hpp>
#include <glint/formation_t.hpp>
#include <glint/status_t.hpp>
#include <glint/velocity_cmd_t.hpp>

#include "eval_fixture.hpp"
#include "swarm/eval_log.hpp"

namespace fs = std::filesystem;
namespace ev = glint::eval;
using namespace glint::eval::testing;

namespace {

fs::path tempLog(const std::string& name) {
  const fs::path d = fs::path(::testing::TempDir()) / ("glint_eval_log_" + std::to_string(getpid()));
  fs::create_directories(d);
  return d / name;
}

glint::formation_t formation(int64_t utime, double offset_x_m) {
  glint::formation_t f{};
  f.utime = utime;
  f.sender_id = -1;
  f.leader_id = 0;
  f.num_agents = 2;
  f.agent_id = {0, 1};
  f.offset_m = {{0.0, 0.0, 0.0}, {offset_x_m, 0.0, 0.0}};
  return f;
}

// The log: TRUTH at kT0 and kT0 + 0.1 s; FORMATION three times (the second a repeat); one
// REL_POSE_0 with six poses of every kind; one REL_POSE_1 with a fused pose; CMD_VEL_1, two
// DATASETs, two heartbeats on one channel, AGENT_STATE_0, and 20 garbage bytes on TRUTH.
void writeSmallLog(const fs::path& path) {
  lcm::LogFile log(path.string(), "w");
  ASSERT_TRUE(log.good());
  writeMsg(log, "FORMATION", formation(kT0, 1.0));
  writeMsg(log, "TRUTH", truthMsg(kT0));
  writeMsg(log, "FORMATION", formation(kT0 + 10000, 1.0));  // the simulator's repeat: kept once
  writeMsg(log, "FORMATION", formation(kT0 + 20000, 2.0));  // a change

  glint::relative_poses_t poses{};
  poses.utime = kT0 + 50000;
  poses.sender_id = 0;
  glint::relative_pose_t good = poseOf1(kT0 + 40000);      // refers to 10 ms before the message
  glint::relative_pose_t no_time = poseOf1(0);             // utime 0: the message's time is used
  no_time.target_id = 2;
  for (int k = 0; k < 16; ++k) no_time.covariance[k] = std::numeric_limits<double>::quiet_NaN();  // no covariance
  glint::relative_pose_t invalid = poseOf1(kT0 + 50000);
  invalid.valid = false;
  glint::relative_pose_t stale = poseOf1(kT0 + 50000);
  stale.stale = true;
  glint::relative_pose_t non_finite = poseOf1(kT0 + 50000);
  non_finite.yaw_rad = std::numeric_limits<double>::infinity();
  glint::relative_pose_t self = poseOf1(kT0 + 50000);
  self.target_id = 0;
  poses.poses = {good, no_time, invalid, stale, non_finite, self};
  poses.num_poses = static_cast<int32_t>(poses.poses.size());
  writeMsg(log, "REL_POSE_0", poses);

  glint::relative_poses_t fused{};
  fused.utime = kT0 + 60000;
  fused.sender_id = 1;
  glint::relative_pose_t f = poseOf1(kT0 + 60000);
  f.sender_id = 1;
  f.target_id = 0;
  f.source = glint::relative_pose_t::SOURCE_FUSED;
  f.sources = glint::relative_pose_t::SOURCE_BIT_UWB | glint::relative_pose_t::SOURCE_BIT_MARKER_BASELINE;
  fused.poses = {f};
  fused.num_poses = 1;
  writeMsg(log, "REL_POSE_1", fused);

  glint::velocity_cmd_t cmd{};
  cmd.utime = kT0 + 70000;
  cmd.sender_id = 1;
  cmd.target_id = 1;
  cmd.mode = glint::velocity_cmd_t::MODE_HOVER;
  cmd.vel_mps[0] = 3.0;
  cmd.vel_mps[1] = 4.0;
  writeMsg(log, "CMD_VEL_1", cmd);

  glint::dataset_info_t first{};
  first.utime = kT0;
  first.sender_id = -1;
  first.format = "tiers";
  glint::dataset_info_t second = first;
  second.format = "miluv";
  writeMsg(log, "DATASET", first);
  writeMsg(log, "DATASET", second);

  glint::status_t beat{};
  beat.utime = kT0 + 80000;
  beat.sender_id = 1;
  beat.process = "glint-estimator";
  beat.detail = "first";
  writeMsg(log, "STATUS_ESTIMATOR_1", beat);
  beat.detail = "second";
  beat.messages_received = 42;
  writeMsg(log, "STATUS_ESTIMATOR_1", beat);

  glint::agent_state_t state{};
  state.utime = kT0 + 90000;
  state.sender_id = 0;
  writeMsg(log, "AGENT_STATE_0", state);

  writeEvent(log, "TRUTH", kT0 + 95000, std::vector<uint8_t>(20, 0xAB));  // not a truth_t
  writeMsg(log, "TRUTH", truthMsg(kT0 + 100000));
}

}  // namespace

TEST(EvalLogChannels, RelPoseObserverParsesOnlyDigits) {
  EXPECT_EQ(ev::relPoseObserver("REL_POSE_3"), 3);
  EXPECT_EQ(ev::relPoseObserver("REL_POSE_0"), 0);
  EXPECT_EQ(ev::relPoseObserver("REL_POSE_0042"), 42);
  EXPECT_EQ(ev::relPoseObserver("REL_POSE_999999999"), 999999999);  // nine digits: the most taken
  for (const char* bad : {"REL_POSE_", "REL_POSE", "REL_POSE_1234567890", "REL_POSE_-1", "REL_POSE_+1", "REL_POSE_3a",
                          "REL_POSE_ 3", "XREL_POSE_3", "rel_pose_3", "REL_POSE_3\n", ""})
    EXPECT_EQ(ev::relPoseObserver(bad), std::nullopt) << '"' << bad << '"';
}

TEST(EvalLogRead, EachPoseKindIsCountedAndOnlyUsableOnesEvaluated) {
  const fs::path path = tempLog("small.lcm");
  writeSmallLog(path);
  ev::LogContents log;
  std::string error;
  ASSERT_TRUE(ev::readLog(path.string(), log, error, "", "", /*output_times=*/false)) << error;

  EXPECT_EQ(log.poses_total, 7);
  EXPECT_EQ(log.poses_invalid, 1);
  EXPECT_EQ(log.poses_stale, 1);
  EXPECT_EQ(log.poses_non_finite, 1);
  EXPECT_EQ(log.poses_self, 1);
  EXPECT_EQ(log.observers, (std::set<int>{0, 1}));
  ASSERT_EQ(log.estimates.size(), 3u);
  const ev::Estimate& good = log.estimates[0];
  EXPECT_EQ(good.observer, 0);
  EXPECT_EQ(good.target, 1);
  EXPECT_EQ(good.utime, kT0 + 40000);  // the pose's own time
  EXPECT_EQ(good.msg_utime, kT0 + 50000);
  EXPECT_EQ(good.source, ev::Source::kUwb);
  EXPECT_DOUBLE_EQ(good.position_m.x(), 3.3);
  EXPECT_DOUBLE_EQ(good.position_m.y(), 4.4);
  EXPECT_DOUBLE_EQ(good.yaw_rad, 0.1);
  ASSERT_TRUE(good.has_cov);
  EXPECT_EQ(good.cov_m2, Eigen::Matrix3d(0.25 * Eigen::Matrix3d::Identity()));  // the 4x4's position block, row-major
  const ev::Estimate& no_time = log.estimates[1];
  EXPECT_EQ(no_time.target, 2);
  EXPECT_EQ(no_time.utime, kT0 + 50000);  // no time of its own: the message's
  EXPECT_FALSE(no_time.has_cov);          // a NaN covariance is none
  const ev::Estimate& fused = log.estimates[2];
  EXPECT_EQ(fused.observer, 1);
  EXPECT_EQ(fused.source, ev::Source::kFused);
  // Only the valid fused poses are counted by the sources they rest on.
  EXPECT_EQ(log.fused_sources, (std::map<std::string, int64_t>{{"uwb+marker_baseline", 1}}));
}

TEST(EvalLogRead, ShapesCommandsDatasetHeartbeatsAndGarbage) {
  const fs::path path = tempLog("facts.lcm");
  writeSmallLog(path);
  ev::LogContents log;
  std::string error;
  ASSERT_TRUE(ev::readLog(path.string(), log, error, "", "", false)) << error;

  ASSERT_EQ(log.truth.size(), 2u);  // the garbage between them is skipped
  EXPECT_EQ(log.truth[0].utime, kT0);
  EXPECT_EQ(log.truth[1].utime, kT0 + 100000);
  EXPECT_EQ(log.truth[1].agents.at(1).position_m, Eigen::Vector3d(3, 4, 1));
  EXPECT_EQ(log.decode_errors, (std::map<std::string, int64_t>{{"TRUTH", 1}}));
  EXPECT_EQ(log.corrupt_records, 0);

  ASSERT_EQ(log.shapes.size(), 2u);  // the repeat is not a change
  EXPECT_EQ(log.shapes[0].utime, kT0);
  EXPECT_EQ(log.shapes[1].utime, kT0 + 20000);
  EXPECT_EQ(log.shapes[1].offsets_m.at(1), Eigen::Vector3d(2, 0, 0));

  ASSERT_EQ(log.commands.size(), 1u);
  EXPECT_DOUBLE_EQ(log.commands[0].t_s, (kT0 + 70000) * 1e-6);
  EXPECT_DOUBLE_EQ(log.commands[0].speed_mps, 5.0);  // |(3, 4, 0)|
  EXPECT_TRUE(log.commands[0].hover);

  ASSERT_TRUE(log.dataset.has_value());
  EXPECT_EQ(log.dataset->format, "tiers");  // the first one

  ASSERT_EQ(log.last_status.count("STATUS_ESTIMATOR_1"), 1u);
  EXPECT_EQ(log.last_status.at("STATUS_ESTIMATOR_1").detail, "second");
  EXPECT_EQ(log.last_status.at("STATUS_ESTIMATOR_1").messages_received, 42);

  // Record counts, per channel and in all, and the recorder's clock span.
  EXPECT_EQ(log.events, 14);
  EXPECT_EQ(log.messages.at("TRUTH"), 3);
  EXPECT_EQ(log.messages.at("FORMATION"), 3);
  EXPECT_EQ(log.messages.at("STATUS_ESTIMATOR_1"), 2);
  EXPECT_EQ(log.first_record_us, kT0);
  EXPECT_EQ(log.last_record_us, kT0 + 100000);
  EXPECT_GT(log.bytes.at("REL_POSE_0"), log.bytes.at("REL_POSE_1"));  // six poses against one

  // Without output_times only the REL_POSE times are kept; with it the agents' too.
  EXPECT_EQ(log.output_utimes.count("AGENT_STATE_0"), 0u);
  EXPECT_EQ(log.output_utimes.at("REL_POSE_0"), (std::vector<int64_t>{kT0 + 50000}));
  ev::LogContents timed;
  ASSERT_TRUE(ev::readLog(path.string(), timed, error, "", "", true)) << error;
  EXPECT_EQ(timed.output_utimes.at("AGENT_STATE_0"), (std::vector<int64_t>{kT0 + 90000}));
  EXPECT_EQ(timed.output_utimes.at("CMD_VEL_1"), (std::vector<int64_t>{kT0 + 70000}));
}

TEST(EvalLogRead, UnreadableLogOrKeyIsAClearError) {
  ev::LogContents log;
  std::string error;
  const std::string missing = tempLog("missing.lcm").string();
  EXPECT_FALSE(ev::readLog(missing, log, error, "", "", false));
  EXPECT_NE(error.find("cannot open the log " + missing), std::string::npos) << error;

  const fs::path path = tempLog("keyed.lcm");
  writeSmallLog(path);
  error.clear();
  const std::string no_key = tempLog("no.key").string();
  EXPECT_FALSE(ev::readLog(path.string(), log, error, no_key, "", false));
  EXPECT_NE(error.find("cannot read the swarm key file " + no_key), std::string::npos) << error;
}

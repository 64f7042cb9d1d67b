// swarm/live_recovery.cpp: the launcher's live view of its kills -- a process name to the channel
// whose output it waits for (estimator: REL_POSE_i, agent: AGENT_STATE_i, controller: CMD_VEL_i;
// anything else ignored), one "back" line when that output is first heard after the kill time, the
// truth's origin from the first well-formed TRUTH, and the end-of-run lines built from the same
// figures as summary.json's (restarted and output back after, hand-computed).
#include <gtest/gtest.h>

#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include "swarm/live_recovery.hpp"

using glint::swarm::LiveRecovery;

namespace {
// Captures what spdlog's default logger says during the test.
struct LogCapture {
  std::ostringstream out;
  std::shared_ptr<spdlog::logger> previous = spdlog::default_logger();
  LogCapture() {
    auto sink = std::make_shared<spdlog::sinks::ostream_sink_mt>(out);
    sink->set_pattern("%v");
    spdlog::set_default_logger(std::make_shared<spdlog::logger>("capture", sink));
  }
  ~LogCapture() { spdlog::set_default_logger(previous); }
  std::string text() {
    spdlog::default_logger()->flush();
    return out.str();
  }
};

glint::truth_t truth(int64_t utime) {
  glint::truth_t t{};
  t.utime = utime;
  t.sender_id = -1;
  t.num_agents = 2;
  t.agent_id = {0, 1};
  t.position_m = {{0, 0, 1}, {3, 0, 1}};
  t.vel_mps = {{0, 0, 0}, {0, 0, 0}};
  t.yaw_rad = {0, 0};
  t.frame_yaw_rad = {0, 0};
  return t;
}
}  // namespace

TEST(LiveRecovery, BackLineOncePerKillOnTheRightChannel) {
  LogCapture log;
  LiveRecovery r;
  r.onTruth(truth(2'000'000));  // t0 = 2 s
  r.noteKill("glint-agent-4", 1.0);
  r.noteKill("glint-estimator-1", 1.0);
  r.noteKill("glint-uwb-0", 1.0);     // no output channel: ignored
  r.noteKill("mavlink-3", 1.0);       // not a glint process
  r.onOutput("AGENT_STATE_4", 2'500'000);  // 0.5 s: before the kill
  EXPECT_EQ(log.text().find("back"), std::string::npos);
  r.onOutput("AGENT_STATE_4", 3'750'000);  // 1.75 s: 0.75 s after
  r.onOutput("AGENT_STATE_4", 3'850'000);  // once only
  r.onOutput("AGENT_STATE_3", 3'850'000);  // another aircraft's
  glint::relative_poses_t poses{};
  poses.utime = 4'200'000;
  r.onRelPoses(1, poses, "REL_POSE_1");
  const std::string text = log.text();
  EXPECT_NE(text.find("AGENT_STATE_4 back 0.75 s after its kill"), std::string::npos) << text;
  EXPECT_NE(text.find("REL_POSE_1 back 1.20 s after its kill"), std::string::npos) << text;
  EXPECT_EQ(text.find("AGENT_STATE_4 back", text.find("AGENT_STATE_4 back") + 1), std::string::npos) << text;
  EXPECT_EQ(text.find("AGENT_STATE_3"), std::string::npos);
}

TEST(LiveRecovery, NoTruthNoLines) {
  LiveRecovery r;
  glint::truth_t bad = truth(1'000'000);
  bad.num_agents = 5;  // more than its arrays: refused
  r.onTruth(bad);
  EXPECT_TRUE(r.summaryLines("").empty());
}

TEST(LiveRecovery, SummaryLinePerKill) {
  const std::string path = ::testing::TempDir() + "live_recovery_" + std::to_string(::getpid()) + ".json";
  std::ofstream(path) << R"({"total": 1, "kills": [{"process": "glint-controller-1", "sim_s": 2.0, "sent": true}],
      "events": [{"event": "restarted", "process": "glint-controller-1", "sim_s": 2.5}]})";
  LiveRecovery r;
  for (int k = 0; k <= 50; ++k) r.onTruth(truth(1'000'000 + k * 100'000));  // 5 s of truth from t0 = 1 s
  r.noteKill("glint-controller-1", 2.0);
  r.onOutput("CMD_VEL_1", 1'000'000 + 1'500'000);
  r.onOutput("CMD_VEL_1", 1'000'000 + 2'800'000);  // 0.8 s after the kill
  const auto lines = r.summaryLines(path);
  std::remove(path.c_str());
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0].rfind("recovery of glint-controller-1: restarted after 0.50 s, output back after 0.80 s", 0), 0u)
      << lines[0];
  // Without a kill in restarts.json: nothing to report.
  EXPECT_TRUE(r.summaryLines("").empty());
}

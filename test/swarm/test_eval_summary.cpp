// glint-eval's summary.json (swarm/eval_summary.cpp) for the hand-built run of eval_fixture.hpp:
// the headline, per-source and NEES figures against the hand-computed ones (0.5 m, 5.73 deg,
// NEES 1), the traffic per channel, kind and bus from made-up byte counts over a 2 s span, what
// the log held (counts, heartbeats, decode errors, the formation), and the launcher's files
// beside the log (recorder.json, processes.json, buses.json) read like hostile input.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "eval_fixture.hpp"
#include "swarm/eval_summary.hpp"

namespace fs = std::filesystem;
namespace ev = glint::eval;
using nlohmann::json;
using namespace glint::eval::testing;

namespace {

fs::path runDir(const std::string& name) {
  const fs::path d = fs::path(::testing::TempDir()) / ("glint_eval_summary_" + std::to_string(getpid())) / name;
  fs::create_directories(d);
  return d;
}

void writeText(const fs::path& path, const std::string& text) { std::ofstream(path) << text; }

ev::FormationShape shape() {
  ev::FormationShape s;
  s.utime = kT0;
  s.leader_id = 0;
  s.offsets_m = {{0, Eigen::Vector3d::Zero()}, {1, Eigen::Vector3d(3, 4, 0.5)}};
  return s;
}

// What the log held besides the estimates: made-up counts, a 2 s span of the recorder's clock.
ev::LogContents logContents() {
  ev::LogContents log;
  log.estimates = estimatesOf1();
  log.shapes = {shape()};
  log.bytes = {{"REL_POSE_0", 1000}, {"REL_POSE_1", 3000}, {"TRUTH", 6000}, {"STATUS_ESTIMATOR_1", 200}};
  log.messages = {{"REL_POSE_0", 2}, {"REL_POSE_1", 6}, {"TRUTH", 12}, {"STATUS_ESTIMATOR_1", 2}};
  log.first_record_us = kT0;
  log.last_record_us = kT0 + 2000000;
  log.decode_errors = {{"TRUTH", 2}, {"REL_POSE_1", 1}};
  log.corrupt_records = 4;
  log.poses_total = 27;
  log.poses_invalid = 3;
  log.poses_stale = 2;
  log.poses_non_finite = 1;
  log.poses_self = 1;
  log.observers = {0};
  glint::status_t beat{};
  beat.process = "glint-estimator";
  beat.sender_id = 0;
  beat.state = glint::status_t::STATE_RUNNING;
  beat.messages_received = 99;
  beat.detail = "estimator aml";
  log.last_status["STATUS_ESTIMATOR_0"] = beat;
  return log;
}

struct TinyRun {
  ev::TruthTrack truth{truthSamples()};
  ev::LogContents log = logContents();
  ev::RunReport report = ev::evaluateRun(truth, log.estimates, log.shapes, kT0);
};

json summaryIn(const fs::path& dir, const TinyRun& run, const std::string& processes = "", const std::string& name = "tiny") {
  return ev::summaryJson(run.report, run.truth, run.log, ev::EvalParams{},
                         ev::SummarySources{(dir / "run.lcm").string(), processes, "", name});
}

}  // namespace

TEST(EvalSummary, HeadlineAndSourceFiguresAreTheHandComputedOnes) {
  const TinyRun run;
  const fs::path dir = runDir("figures");
  const json s = summaryIn(dir, run);
  EXPECT_EQ(s["scenario"], "tiny");
  EXPECT_EQ(s["log"], (dir / "run.lcm").string());
  EXPECT_EQ(s["agents"], 2);
  EXPECT_EQ(s["agent_ids"], json::array({0, 1}));
  EXPECT_DOUBLE_EQ(s["duration_s"].get<double>(), 2.0);
  EXPECT_EQ(s["t0_utime"].get<int64_t>(), kT0);
  EXPECT_EQ(s["convergence"]["source"], "uwb");
  EXPECT_NEAR(s["relative_error_m"]["mean"].get<double>(), 0.5, 1e-9);
  EXPECT_NEAR(s["heading_error_deg"]["mean"].get<double>(), 0.1 * 180.0 / M_PI, 1e-9);
  EXPECT_NEAR(s["formation_error_m"]["mean"].get<double>(), 0.5, 1e-9);  // 0.5 m below its place
  EXPECT_EQ(s["formation_error_m"]["samples"], 21);
  const json& uwb = s["sources"]["uwb"];
  EXPECT_EQ(uwb["num_estimates"], 20);
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(uwb["mae_m"][a].get<double>(), (Eigen::Vector3d(0.3, 0.4, 0.0))(a), 1e-9);
  ASSERT_EQ(uwb["pairs"].size(), 1u);
  EXPECT_EQ(uwb["pairs"][0]["observer"], 0);
  EXPECT_EQ(uwb["pairs"][0]["target"], 1);
  EXPECT_NEAR(uwb["pairs"][0]["mean_err_m"].get<double>(), 0.5, 1e-9);
  EXPECT_EQ(s["mae_m"]["uwb"], uwb["mae_m"]);
  // NEES: (0.3² + 0.4²) / 0.25 = 1 for every estimate.
  const json& nees = s["nees"]["uwb"]["run"];
  EXPECT_EQ(nees["n"], 20);
  EXPECT_NEAR(nees["mean"].get<double>(), 1.0, 1e-9);
  EXPECT_NEAR(nees["median"].get<double>(), 1.0, 1e-9);
  EXPECT_NEAR(nees["inside_95"].get<double>(), 1.0, 1e-12);  // 1 is inside [0.216, 9.348]
  // No reflection estimates: neither the camera pairs nor the Table III comparison.
  EXPECT_FALSE(s.contains("camera_pairs"));
  EXPECT_FALSE(s.contains("reflection_vs_baseline"));
  EXPECT_EQ(s["num_estimates"], 20);

  const ev::Headline h = ev::headline(run.report);
  ASSERT_TRUE(h.rel_mean.has_value());
  EXPECT_NEAR(*h.rel_mean, 0.5, 1e-9);
  const ev::Headline none = ev::headline(ev::RunReport{});
  EXPECT_FALSE(none.rel_mean || none.rel_after || none.heading_mean || none.heading_after);
  EXPECT_EQ(summaryIn(dir, run, "", "")["scenario"], "unknown");
}

TEST(EvalSummary, WhatTheLogHeld) {
  const TinyRun run;
  const json s = summaryIn(runDir("facts"), run);
  const json& est = s["estimates"];
  EXPECT_EQ(est["poses_total"], 27);
  EXPECT_EQ(est["invalid"], 3);
  EXPECT_EQ(est["stale"], 2);
  EXPECT_EQ(est["non_finite"], 1);
  EXPECT_EQ(est["self"], 1);
  EXPECT_EQ(est["without_truth"], 0);
  EXPECT_EQ(est["evaluated"], 20);
  EXPECT_EQ(est["observers"], json::array({0}));
  EXPECT_EQ(s["decode_errors"]["total"], 3);
  EXPECT_EQ(s["decode_errors"]["per_channel"]["TRUTH"], 2);
  EXPECT_EQ(s["corrupt_log_records"], 4);
  EXPECT_EQ(s["heartbeats"]["STATUS_ESTIMATOR_0"]["messages_received"], 99);
  EXPECT_EQ(s["heartbeats"]["STATUS_ESTIMATOR_0"]["detail"], "estimator aml");
  EXPECT_EQ(s["heartbeats"]["STATUS_ESTIMATOR_0"]["state"], glint::status_t::STATE_RUNNING);
  const json& f = s["formation"];
  EXPECT_EQ(f["leader_id"], 0);
  EXPECT_EQ(f["num_changes"], 1);
  EXPECT_EQ(f["offsets_m"]["1"], json::parse("[3.0, 4.0, 0.5]"));
  EXPECT_NEAR(f["final_yaw_deg"].get<double>(), 0.0, 1e-6);
  EXPECT_FALSE(s.contains("recorder"));  // no recorder.json beside the log
  EXPECT_EQ(s["processes"], json::parse(R"({"started": 0, "crashed": 0})"));  // no processes.json
}

TEST(EvalSummary, TrafficPerChannelKindAndBusOverTheRecordedSpan) {
  const TinyRun run;
  const fs::path dir = runDir("traffic");
  {
    const json t = summaryIn(dir, run)["traffic"];
    EXPECT_DOUBLE_EQ(t["span_s"].get<double>(), 2.0);
    EXPECT_EQ(t["bytes"], 10200);
    EXPECT_DOUBLE_EQ(t["bytes_per_s"].get<double>(), 5100.0);
    EXPECT_DOUBLE_EQ(t["bytes_per_s_per_aircraft"].get<double>(), 2550.0);  // two aircraft
    EXPECT_DOUBLE_EQ(t["per_channel"]["TRUTH"]["bytes_per_s"].get<double>(), 3000.0);
    EXPECT_EQ(t["per_channel"]["REL_POSE_1"]["messages"], 6);
    const json& rel = t["per_kind"]["REL_POSE"];  // REL_POSE_0 and REL_POSE_1
    EXPECT_EQ(rel["bytes"], 4000);
    EXPECT_EQ(rel["messages"], 8);
    EXPECT_DOUBLE_EQ(rel["bytes_per_s"].get<double>(), 2000.0);
    EXPECT_DOUBLE_EQ(rel["bytes_per_message"].get<double>(), 500.0);
    EXPECT_EQ(t["per_kind"]["STATUS_ESTIMATOR"]["bytes"], 200);
    EXPECT_FALSE(t.contains("per_bus"));  // no buses.json: one bus
  }
  // A split run (buses.json as glint-launch writes it, the default placement): relative poses
  // onboard, truth on the simulator's bus, heartbeats on telemetry.
  writeText(dir / "buses.json", R"({"mode": "split", "placement": ""})");
  const json bus = summaryIn(dir, run)["traffic"]["per_bus"];
  EXPECT_DOUBLE_EQ(bus["onboard"]["bytes_per_s"].get<double>(), 2000.0);
  EXPECT_DOUBLE_EQ(bus["onboard"]["bytes_per_s_per_aircraft"].get<double>(), 1000.0);
  EXPECT_DOUBLE_EQ(bus["onboard"]["per_aircraft_bytes_per_s"]["0"].get<double>(), 500.0);
  EXPECT_DOUBLE_EQ(bus["onboard"]["per_aircraft_bytes_per_s"]["1"].get<double>(), 1500.0);
  EXPECT_DOUBLE_EQ(bus["sim"]["bytes_per_s"].get<double>(), 3000.0);
  EXPECT_DOUBLE_EQ(bus["telemetry"]["per_kind_bytes_per_s"]["STATUS_ESTIMATOR"].get<double>(), 100.0);
  EXPECT_FALSE(bus.contains("swarm"));  // the tiny log has no agent state
  // A bad buses.json is no split: nothing made up.
  for (const char* bad : {"not json", R"({"mode": "one"})", R"({"mode": "split", "placement": 3})",
                          R"({"mode": "split", "placement": "ODOM=moon"})", "[1, 2]"}) {
    writeText(dir / "buses.json", bad);
    EXPECT_FALSE(summaryIn(dir, run)["traffic"].contains("per_bus")) << bad;
  }
  // No span (one record): rates are null, not infinite.
  TinyRun one;
  one.log.last_record_us = one.log.first_record_us;
  fs::remove(dir / "buses.json");
  const json t = summaryIn(dir, one)["traffic"];
  EXPECT_TRUE(t["bytes_per_s"].is_null());
  EXPECT_TRUE(t["per_kind"]["REL_POSE"]["bytes_per_s"].is_null());
}

TEST(EvalSummary, RecorderFileIsCheckedFieldByField) {
  const TinyRun run;
  const fs::path dir = runDir("recorder");
  const std::string long_why(600, 'w');
  writeText(dir / "recorder.json", json{{"received", 10},
                                        {"recorded", -3},
                                        {"bytes", "many"},
                                        {"dropped_queue_full", 1.5},
                                        {"socket_drops", 0},
                                        {"stopped_why", long_why}}
                                       .dump());
  const json r = summaryIn(dir, run)["recorder"];
  EXPECT_EQ(r["received"], 10);
  EXPECT_TRUE(r["recorded"].is_null());            // negative
  EXPECT_TRUE(r["bytes"].is_null());               // not a number
  EXPECT_TRUE(r["dropped_queue_full"].is_null());  // not an integer
  EXPECT_EQ(r["socket_drops"], 0);
  EXPECT_TRUE(r["not_recorded"].is_null());        // missing
  EXPECT_EQ(r["stopped_why"].get<std::string>(), std::string(500, 'w'));  // cut
  writeText(dir / "recorder.json", "[1, 2, 3]");
  EXPECT_EQ(summaryIn(dir, run)["recorder"], json({{"error", "recorder.json is not a JSON object"}}));
}

TEST(EvalSummary, ProcessesFileKeepsTheLaunchersNotesAndNothingHalfRead) {
  const TinyRun run;
  const fs::path dir = runDir("processes");
  writeText(dir / "processes.json", R"({"started": 7, "crashed": 1, "names": ["glint-sim"], "speed": 2})");
  const json p = summaryIn(dir, run, (dir / "processes.json").string())["processes"];
  EXPECT_EQ(p["started"], 7);
  EXPECT_EQ(p["crashed"], 1);
  EXPECT_EQ(p["names"], json::array({"glint-sim"}));
  EXPECT_EQ(p["speed"], 2);  // anything else the launcher noted
  EXPECT_FALSE(p.contains("error"));

  // A file missing a field, of the wrong type, or no JSON at all: the counts stay at zero (as
  // the warning says), with the error noted; never one count from the file and one not.
  for (const char* bad : {R"({"started": 7})", R"({"started": 7, "crashed": "x"})", "{", R"({"crashed": 2})"}) {
    writeText(dir / "processes.json", bad);
    ::testing::internal::CaptureStderr();
    const json q = summaryIn(dir, run, (dir / "processes.json").string())["processes"];
    const std::string err = ::testing::internal::GetCapturedStderr();
    EXPECT_EQ(q["started"], 0) << bad;
    EXPECT_EQ(q["crashed"], 0) << bad;
    EXPECT_TRUE(q.contains("error")) << bad;
    EXPECT_NE(err.find("processes left at zero"), std::string::npos) << err;
  }
  const json missing = summaryIn(dir, run, (dir / "none.json").string())["processes"];
  EXPECT_EQ(missing["started"], 0);
  EXPECT_EQ(missing["error"], "cannot open");
}

// An estimator publishes once per broadcast of its own aircraft: the share it kept up with is its
// relative poses over its aircraft's states in the log.
TEST(EvalSummary, EstimatorRatesAreRelativePosesOverOwnBroadcasts) {
  TinyRun run;
  run.log.messages = {{"AGENT_STATE_0", 100}, {"REL_POSE_0", 100}, {"AGENT_STATE_1", 200},
                      {"REL_POSE_1", 150}, {"AGENT_STATE_2", 50}, {"STATUS_ESTIMATOR_2", 9}};
  const json r = summaryIn(runDir("rates"), run)["estimator_rates"];
  EXPECT_DOUBLE_EQ(r["per_observer"]["0"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(r["per_observer"]["1"].get<double>(), 0.75);
  EXPECT_DOUBLE_EQ(r["per_observer"]["2"].get<double>(), 0.0);  // its estimator published nothing
  EXPECT_DOUBLE_EQ(r["min"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(r["mean"].get<double>(), 1.75 / 3);
  // No states in the log (a dataset without broadcasts): no figure, not a zero.
  run.log.messages = {{"REL_POSE_0", 10}};
  const json none = summaryIn(runDir("rates_none"), run)["estimator_rates"];
  EXPECT_TRUE(none["min"].is_null());
  EXPECT_TRUE(none["per_observer"].empty());
}

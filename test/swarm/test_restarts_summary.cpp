// swarm/restarts_summary.cpp: summary.json's "restarts" from glint-launch's restarts.json written
// here -- zeros without a file, an "error" for a file that is not a JSON object, the totals,
// per-process counts and hangs copied, and one recovery entry per kill that was sent (restart and
// first output after it, hand-computed); malformed kills skipped.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "swarm/restarts_summary.hpp"

using glint::eval::restartsSummary;
using glint::eval::RunReport;

namespace {
std::string writeFile(const std::string& text) {
  static int n = 0;
  const std::string path = ::testing::TempDir() + "restarts_" + std::to_string(::getpid()) + "_" + std::to_string(n++) + ".json";
  std::ofstream(path) << text;
  return path;
}
}  // namespace

TEST(RestartsSummary, NoFileIsZeros) {
  for (const std::string& path : {std::string(), std::string("/nonexistent/restarts.json")}) {
    const auto j = restartsSummary(path, {}, 0, RunReport{});
    EXPECT_EQ(j["total"], 0);
    EXPECT_EQ(j["hangs"], 0);
    EXPECT_TRUE(j["per_process"].empty());
    EXPECT_TRUE(j["hangs_per_process"].empty());
    EXPECT_FALSE(j.contains("recovery"));
    EXPECT_FALSE(j.contains("error"));
  }
}

TEST(RestartsSummary, BadFileIsAnErrorAndZeros) {
  for (const char* text : {"{oops", "[1, 2]", "\"text\""}) {
    const std::string path = writeFile(text);
    testing::internal::CaptureStderr();
    const auto j = restartsSummary(path, {}, 0, RunReport{});
    const std::string err = testing::internal::GetCapturedStderr();
    std::remove(path.c_str());
    EXPECT_TRUE(j.contains("error")) << text;
    EXPECT_EQ(j["total"], 0);
    EXPECT_NE(err.find("restarts left at zero"), std::string::npos);
  }
}

TEST(RestartsSummary, CountsCopiedAndNoKillsNoRecovery) {
  const std::string path = writeFile(R"({"total": 3, "restarts": {"glint-agent-1": 2, "glint-uwb-0": 1},
      "total_hangs": 1, "hangs": {"glint-uwb-0": 1}, "policy": {"max": 5}, "events": [], "kills": [],
      "total_ignored": "x"})");
  const auto j = restartsSummary(path, {}, 0, RunReport{});
  std::remove(path.c_str());
  EXPECT_EQ(j["total"], 3);
  EXPECT_EQ(j["per_process"]["glint-agent-1"], 2);
  EXPECT_EQ(j["hangs"], 1);
  EXPECT_EQ(j["hangs_per_process"]["glint-uwb-0"], 1);
  EXPECT_EQ(j["policy"]["max"], 5);
  EXPECT_TRUE(j["events"].is_array());
  EXPECT_FALSE(j.contains("recovery"));
  EXPECT_FALSE(j.contains("total_ignored"));
}

TEST(RestartsSummary, NonIntegerTotalsAreIgnored) {
  const std::string path = writeFile(R"({"total": 2.5, "restarts": [1], "total_hangs": "1"})");
  const auto j = restartsSummary(path, {}, 0, RunReport{});
  std::remove(path.c_str());
  EXPECT_EQ(j["total"], 0);
  EXPECT_TRUE(j["per_process"].is_object());
  EXPECT_EQ(j["hangs"], 0);
}

TEST(RestartsSummary, OneRecoveryPerSentKill) {
  const std::string path = writeFile(R"({"total": 1, "restarts": {"glint-controller-2": 1},
      "kills": [{"process": "glint-controller-2", "sim_s": 10.0, "sent": true},
                {"process": "glint-agent-1", "sim_s": 12.0, "sent": false},
                {"process": "glint-agent-1", "sim_s": "12"},
                {"sim_s": 3.0, "sent": true},
                {"process": "glint-agent-3", "sim_s": -1.0, "sent": true}],
      "events": [{"event": "died", "process": "glint-controller-2", "sim_s": 10.05},
                 {"event": "restarted", "process": "glint-controller-2", "sim_s": 10.4}]})");
  // t0 = 1 s: CMD_VEL_2 at 9.9 s (before the kill), then 10.6 and 10.7 s after t0.
  const std::map<std::string, std::vector<int64_t>> outputs = {
      {"CMD_VEL_2", {10'900'000, 11'600'000, 11'700'000}}};
  const auto j = restartsSummary(path, outputs, 1'000'000, RunReport{});
  std::remove(path.c_str());
  ASSERT_TRUE(j.contains("recovery"));
  ASSERT_EQ(j["recovery"].size(), 1u);
  const auto& r = j["recovery"][0];
  EXPECT_EQ(r["process"], "glint-controller-2");
  EXPECT_EQ(r["kind"], "controller");
  EXPECT_EQ(r["killed_at_s"], 10.0);
  EXPECT_NEAR(r["restarted_after_s"].get<double>(), 0.4, 1e-9);
  EXPECT_NEAR(r["output_back_after_s"].get<double>(), 0.6, 1e-9);
  EXPECT_TRUE(r["valid_estimate_back_after_s"].is_null());  // not an estimator
  EXPECT_TRUE(r["errors"].is_array());
  EXPECT_TRUE(j.contains("recovery_definition"));
}

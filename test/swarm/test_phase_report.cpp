// swarm/phase_report.hpp: readPhases on faults.json files written here -- the spans shifted to the
// run's t0, no "phases" key is none, and every malformed file refused naming what is wrong (not
// JSON, not a list, missing or mistyped fields, from >= to, negative, beyond a day); phasesJson's
// fields (unset and non-finite figures as null); printPhases' line.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <string>

#include "swarm/phase_report.hpp"

using namespace glint::eval;

namespace {
std::string writeFile(const std::string& text) {
  static int n = 0;
  const std::string path = ::testing::TempDir() + "phases_" + std::to_string(::getpid()) + "_" + std::to_string(n++) + ".json";
  std::ofstream(path) << text;
  return path;
}
std::string refusal(const std::string& text) {
  const std::string path = writeFile(text);
  try {
    readPhases(path, 0);
  } catch (const std::runtime_error& e) {
    std::remove(path.c_str());
    return e.what();
  }
  std::remove(path.c_str());
  return "";
}
}  // namespace

TEST(PhaseReport, ReadsAndShiftsToTheRunOrigin) {
  const std::string path = writeFile(R"({"phases": [{"name": "loss", "from_s": 10, "to_s": 20.5},
                                                   {"name": "silent leader", "from_s": 30, "to_s": 31}]})");
  const auto p = readPhases(path, 2'500'000);  // t0 = 2.5 s
  std::remove(path.c_str());
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0].name, "loss");
  EXPECT_DOUBLE_EQ(p[0].from_s, 7.5);
  EXPECT_DOUBLE_EQ(p[0].to_s, 18.0);
  EXPECT_EQ(p[1].name, "silent leader");
  EXPECT_DOUBLE_EQ(p[1].from_s, 27.5);
}

TEST(PhaseReport, NoPhasesKeyIsNone) {
  for (const char* text : {"{}", R"({"faults": []})", "[]", "3"}) {
    const std::string path = writeFile(text);
    EXPECT_TRUE(readPhases(path, 0).empty()) << text;
    std::remove(path.c_str());
  }
}

TEST(PhaseReport, MalformedFilesAreRefused) {
  EXPECT_NE(refusal("{not json").find("not JSON"), std::string::npos);
  EXPECT_NE(refusal(R"({"phases": {}})").find("expected a list"), std::string::npos);
  EXPECT_NE(refusal(R"({"phases": [3]})").find("expected {name, from_s, to_s}"), std::string::npos);
  EXPECT_NE(refusal(R"({"phases": [{"name": 1, "from_s": 0, "to_s": 1}]})").find("expected {name"), std::string::npos);
  EXPECT_NE(refusal(R"({"phases": [{"name": "a", "from_s": "0", "to_s": 1}]})").find("expected {name"), std::string::npos);
  EXPECT_NE(refusal(R"({"phases": [{"name": "a", "from_s": 0}]})").find("expected {name"), std::string::npos);
  EXPECT_NE(refusal(R"({"phases": [{"name": "a", "from_s": 5, "to_s": 5}]})").find("phase a: needs 0 <= from_s < to_s"),
            std::string::npos);
  EXPECT_NE(refusal(R"({"phases": [{"name": "b", "from_s": -1, "to_s": 5}]})").find("phase b"), std::string::npos);
  EXPECT_NE(refusal(R"({"phases": [{"name": "c", "from_s": 0, "to_s": 86401}]})").find("phase c"), std::string::npos);
  EXPECT_EQ(refusal(R"({"phases": [{"name": "d", "from_s": 0, "to_s": 86400}]})"), "");  // the bound itself
  std::string many = R"({"phases": [)";
  for (int k = 0; k < 1001; ++k) many += std::string(k ? "," : "") + R"({"name": "x", "from_s": 0, "to_s": 1})";
  EXPECT_NE(refusal(many + "]}").find("expected a list"), std::string::npos);
  try {
    readPhases("/nonexistent/faults.json", 0);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "cannot read the phases file /nonexistent/faults.json");
  }
}

TEST(PhaseReport, JsonFields) {
  PhaseFigures f;
  f.span = {"loss", 1.5, 4.0};
  f.rel_err_mean_m = 0.25;
  f.heading_err_mean_deg = std::numeric_limits<double>::quiet_NaN();  // non-finite: null
  f.formation_err_mean_m = 0.5;
  f.formation_err_max_m = 1.0;
  f.hover_fraction = 0.75;
  f.following_after_s = 2.0;
  const auto j = phasesJson({f});
  ASSERT_EQ(j.size(), 1u);
  EXPECT_EQ(j[0]["name"], "loss");
  EXPECT_EQ(j[0]["from_s"], 1.5);
  EXPECT_EQ(j[0]["to_s"], 4.0);
  EXPECT_EQ(j[0]["relative_error_m"], 0.25);
  EXPECT_TRUE(j[0]["heading_error_deg"].is_null());
  EXPECT_EQ(j[0]["formation_error_m"]["mean"], 0.5);
  EXPECT_EQ(j[0]["formation_error_m"]["max"], 1.0);
  EXPECT_TRUE(j[0]["formation_error_m"]["last_second"].is_null());
  EXPECT_TRUE(j[0]["formation_error_m"]["before"].is_null());
  EXPECT_EQ(j[0]["follower_hover_fraction"], 0.75);
  EXPECT_TRUE(j[0]["all_followers_hovering_after_s"].is_null());
  EXPECT_EQ(j[0]["followers_following_after_end_s"], 2.0);
  EXPECT_TRUE(j[0]["formation_resumed_after_end_s"].is_null());
  EXPECT_TRUE(phasesJson({}).is_array());
  EXPECT_TRUE(phasesJson({}).empty());
}

TEST(PhaseReport, PrintedLine) {
  PhaseFigures f;
  f.span = {"loss", 1.5, 4.0};
  f.rel_err_mean_m = 0.25;
  f.formation_err_mean_m = 0.5;
  f.hover_fraction = 0.4;
  f.all_hovering_after_s = 0.75;
  testing::internal::CaptureStdout();
  printPhases({f});
  std::fflush(stdout);
  const std::string out = testing::internal::GetCapturedStdout();
  EXPECT_EQ(out, "  phase loss             1.5-  4.0 s: relative 0.250 m, formation 0.500 m (max -), hovering 40%, all "
                 "hovering after 0.8 s\n");
}

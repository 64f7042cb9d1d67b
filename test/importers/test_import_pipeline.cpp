// glint-import -> glint-replay -> glint-eval on the real excerpts in test/data, as a user runs
// them: the TIERS moving pair against motion capture (the AML estimator with the joint refinement
// next to the plain EKF baseline), the MILUV excerpt per pair, and glint-import's refusals.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "test_data.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const std::string kBin = GLINT_BIN_DIR;

struct CmdResult {
  int rc = -1;
  std::string out;  // stdout and stderr
};

CmdResult run(const std::string& cmd) {
  CmdResult r;
  FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return r;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int status = ::pclose(p);
  r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("glint_pipeline_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// import (once per folder), replay with the given estimator options, eval: summary.json.
json importReplayEval(const std::string& format, const fs::path& src, const fs::path& dir, const std::string& replay_opts,
                      const std::string& tag) {
  const fs::path log = dir / (format + ".lcmlog");
  if (!fs::exists(log)) {
    const CmdResult imp = run(kBin + "/glint-import " + format + " " + src.string() + " --out " + log.string());
    EXPECT_EQ(imp.rc, 0) << imp.out;
  }
  const fs::path replayed = dir / (tag + ".lcmlog");
  const CmdResult rep = run(kBin + "/glint-replay " + log.string() + " --out " + replayed.string() + " --quiet " + replay_opts);
  EXPECT_EQ(rep.rc, 0) << rep.out;
  const CmdResult ev = run(kBin + "/glint-eval " + replayed.string() + " --out " + (dir / tag).string() + " --no-plots");
  EXPECT_EQ(ev.rc, 0) << ev.out;
  std::printf("%s", ev.out.c_str());
  std::ifstream in(dir / tag / "summary.json");
  return in ? json::parse(in) : json();
}

const json* pair(const json& summary, int observer, int target) {
  for (const json& p : summary["per_pair"]["pairs"])
    if (p["observer"] == observer && p["target"] == target) return &p;
  return nullptr;
}

}  // namespace

// TIERS short bag (17 s, ground robots, wheel odometry, ranges biased +0.2..0.5 m): the moving
// pair turtlebot1/turtlebot3 (ids 1, 3) against OptiTrack, horizontal (no heights measured).
TEST(ImportPipeline, TiersMovingPairAgainstMocapNextToTheEkfBaseline) {
  const fs::path dir = scratch("tiers");
  const fs::path src = glint::test::testDataDir() / "tiers-uwb";
  const json aml = importReplayEval("tiers", src, dir, "", "aml");
  const json ekf = importReplayEval("tiers", src, dir, "--estimator ekf", "ekf");
  ASSERT_TRUE(aml.contains("per_pair"));
  EXPECT_EQ(aml["dataset"]["format"], "tiers");
  EXPECT_EQ(aml["dataset"]["odometry"], "dataset odometry");
  EXPECT_EQ(aml["dataset"]["heights"], "unobserved");
  EXPECT_NE(aml["dataset"]["vertical_error"].get<std::string>().find("not reported"), std::string::npos);
  const json* a13 = pair(aml, 1, 3);
  const json* e13 = pair(ekf, 1, 3);
  ASSERT_TRUE(a13 && e13);
  EXPECT_TRUE((*a13)["mae_m"][2].is_null());  // no vertical figure on a floor
  const double aml_late = (*a13)["relative_error_median_second_half_m"].get<double>();
  const double ekf_late = (*e13)["relative_error_median_second_half_m"].get<double>();
  std::printf("TIERS 1->3 second-half median: aml %.3f m, ekf %.3f m\n", aml_late, ekf_late);
  EXPECT_GT((*a13)["estimates"].get<int>(), 50);
  // Measured: aml 0.63 m, the ekf baseline 7.7 m (it loses the heading on this short, biased log).
  EXPECT_LT(aml_late, 1.0);
  EXPECT_LT(aml_late, ekf_late);
  fs::remove_all(dir);
}

// MILUV excerpt (20 s, three quadcopters, two tags each, mocap-derived odometry): every pair has
// figures, and the summary says the odometry came from motion capture.
TEST(ImportPipeline, MiluvExcerptPerPair) {
  const fs::path dir = scratch("miluv");
  const json s = importReplayEval("miluv", glint::test::testDataDir() / "miluv-excerpt", dir, "", "aml");
  ASSERT_TRUE(s.contains("dataset"));
  EXPECT_EQ(s["dataset"]["odometry"], "mocap-derived odometry");
  EXPECT_TRUE(s["dataset"]["mocap_derived_odometry"].get<bool>());
  EXPECT_EQ(s["dataset"]["heights"], "measured");
  int pairs = 0;
  for (const json& p : s["per_pair"]["pairs"]) {
    ++pairs;
    EXPECT_TRUE(p["relative_error_median_m"].is_number()) << p.dump();
    EXPECT_TRUE(p["mae_m"][2].is_number()) << p.dump();
  }
  EXPECT_GE(pairs, 2);
  fs::remove_all(dir);
}

TEST(ImportPipeline, BadInputExitsOneNamingFileAndLine) {
  const fs::path dir = scratch("bad");
  fs::copy(glint::test::testDataDir() / "tiers-uwb" / "shortbag_csv", dir / "src");
  {
    std::ofstream(dir / "src" / "uwb_ranges.csv", std::ios::app) << "1.0,1665477220.0,n_7,n_3,-3.5\n";
  }
  const CmdResult r = run(kBin + "/glint-import tiers " + (dir / "src").string() + " --out " + (dir / "x.lcmlog").string());
  EXPECT_EQ(r.rc, 1) << r.out;
  EXPECT_NE(r.out.find("uwb_ranges.csv:4022: column 'range_m': -3.5 is out of"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir / "x.lcmlog"));
  const CmdResult usage = run(kBin + "/glint-import kitti " + (dir / "src").string() + " --out " + (dir / "x.lcmlog").string());
  EXPECT_EQ(usage.rc, 2) << usage.out;
  fs::remove_all(dir);
}

// glint-eval's files (swarm/eval_output.cpp) for the hand-built run of eval_fixture.hpp: every
// CSV's rows against the figures computed by hand (0.5 m of error, 5.73 deg of heading, the
// formation 0.5 m off in height), the line-of-sight frame and NEES of consistency.csv, the
// number helpers, the plots step without its script (a warning, stale plots removed), and an
// unwritable folder a clear error.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "eval_fixture.hpp"
#include "swarm/eval_output.hpp"

namespace fs = std::filesystem;
namespace ev = glint::eval;
using namespace glint::eval::testing;

namespace {

constexpr double kHeadingErrDeg = 0.1 * 180.0 / M_PI;  // 5.7296

fs::path outDir(const std::string& name) {
  const fs::path d = fs::path(::testing::TempDir()) / ("glint_eval_output_" + std::to_string(getpid())) / name;
  fs::create_directories(d);
  return d;
}

struct Csv {
  std::string header;
  std::vector<std::vector<std::string>> rows;
};

Csv readCsv(const fs::path& path) {
  Csv csv;
  std::ifstream in(path);
  std::getline(in, csv.header);
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> fields;
    std::stringstream s(line);
    for (std::string f; std::getline(s, f, ',');) fields.push_back(f);
    if (!line.empty() && line.back() == ',') fields.emplace_back();
    csv.rows.push_back(fields);
  }
  return csv;
}

double number(const std::string& field) { return std::stod(field); }

// The fixture's run, and a formation whose follower is meant to be 0.5 m higher than it flies.
ev::RunReport fixtureReport(const ev::TruthTrack& truth) {
  ev::FormationShape shape;
  shape.utime = kT0;
  shape.leader_id = 0;
  shape.offsets_m = {{0, Eigen::Vector3d::Zero()}, {1, Eigen::Vector3d(3, 4, 0.5)}};
  return ev::evaluateRun(truth, estimatesOf1(), {shape}, kT0);
}

}  // namespace

TEST(EvalOutputHelpers, NumbersForTextAndJson) {
  EXPECT_EQ(ev::num(2.0 / 3.0), "0.6667");
  EXPECT_EQ(ev::num(2.0 / 3.0, 1), "0.7");
  EXPECT_EQ(ev::num(-1.25, 0), "-1");  // round half to even
  EXPECT_EQ(ev::num(std::numeric_limits<double>::quiet_NaN()), "");
  EXPECT_EQ(ev::num(std::numeric_limits<double>::infinity()), "");
  EXPECT_TRUE(ev::opt(std::nullopt).is_null());
  EXPECT_TRUE(ev::opt(std::numeric_limits<double>::infinity()).is_null());
  EXPECT_EQ(ev::opt(1.5), nlohmann::json(1.5));
  EXPECT_EQ(ev::vec3(Eigen::Vector3d(1, -2, 3.5)), nlohmann::json::parse("[1.0, -2.0, 3.5]"));
}

TEST(EvalOutputCsv, RelativeErrorRowsAreTheHandComputedErrorsInTimeOrder) {
  const ev::TruthTrack truth(truthSamples());
  ev::RunReport report = fixtureReport(truth);
  ASSERT_EQ(report.errors.size(), 20u);
  std::reverse(report.errors.begin(), report.errors.end());  // the file sorts them back
  const fs::path dir = outDir("relative");
  ev::writeRelativeErrorCsv(report, dir);
  const Csv csv = readCsv(dir / "relative_error.csv");
  EXPECT_EQ(csv.header, "t_s,observer,target,source,err_x,err_y,err_z,err_norm_m,heading_err_deg");
  ASSERT_EQ(csv.rows.size(), 20u);
  for (std::size_t k = 0; k < csv.rows.size(); ++k) {
    const auto& r = csv.rows[k];
    ASSERT_EQ(r.size(), 9u);
    EXPECT_NEAR(number(r[0]), 0.02 + 0.1 * k, 1e-9) << "row " << k;
    EXPECT_EQ(r[1], "0");
    EXPECT_EQ(r[2], "1");
    EXPECT_EQ(r[3], "uwb");
    EXPECT_NEAR(number(r[4]), 0.3, 1e-4);
    EXPECT_NEAR(number(r[5]), 0.4, 1e-4);
    EXPECT_NEAR(number(r[6]), 0.0, 1e-4);
    EXPECT_EQ(r[7], "0.5000");
    EXPECT_EQ(r[8], ev::num(kHeadingErrDeg, 3));
    EXPECT_EQ(r[8], "5.730");
  }
}

TEST(EvalOutputCsv, ConsistencyInTheLineOfSightFrame) {
  // Truth straight along y: depth = y, lateral = -x (z cross the line of sight), up = z.
  ev::RunReport report;
  ev::EstimateError e;
  e.t_s = 1.5;
  e.observer = 2;
  e.target = 5;
  e.source = ev::Source::kReflection;
  e.true_local_m = Eigen::Vector3d(0, 5, 0);
  e.err_local_m = Eigen::Vector3d(0.2, 0.3, -0.1);
  e.has_cov = true;
  e.cov_m2 = Eigen::Vector3d(0.04, 0.09, 0.01).asDiagonal();
  report.errors.push_back(e);
  ev::EstimateError without = e;
  without.has_cov = false;  // no covariance: no row
  report.errors.push_back(without);
  const fs::path dir = outDir("consistency");
  ev::writeConsistencyCsv(report, dir);
  const Csv csv = readCsv(dir / "consistency.csv");
  EXPECT_EQ(csv.header, "t_s,observer,target,source,range_m,e_depth,e_lat,e_up,sd_depth,sd_lat,sd_up,nees");
  ASSERT_EQ(csv.rows.size(), 1u);
  const auto& r = csv.rows[0];
  ASSERT_EQ(r.size(), 12u);
  EXPECT_EQ(r[0], "1.500");
  EXPECT_EQ(r[1], "2");
  EXPECT_EQ(r[2], "5");
  EXPECT_EQ(r[3], "reflection");
  EXPECT_NEAR(number(r[4]), 5.0, 1e-9);
  EXPECT_NEAR(number(r[5]), 0.3, 1e-9);   // along y
  EXPECT_NEAR(number(r[6]), -0.2, 1e-9);  // lateral = -x
  EXPECT_NEAR(number(r[7]), -0.1, 1e-9);
  EXPECT_NEAR(number(r[8]), 0.3, 1e-9);   // sqrt(0.09)
  EXPECT_NEAR(number(r[9]), 0.2, 1e-9);   // sqrt(0.04)
  EXPECT_NEAR(number(r[10]), 0.1, 1e-9);
  EXPECT_NEAR(number(r[11]), 3.0, 1e-4);  // 0.04/0.04 + 0.09/0.09 + 0.01/0.01
}

TEST(EvalOutputCsv, ErrorsOverTimeAndFormationOnTheGrid) {
  const ev::TruthTrack truth(truthSamples());
  const ev::RunReport report = fixtureReport(truth);
  const fs::path dir = outDir("over_time");
  ev::writeErrorsOverTimeCsv(report, ev::EvalParams{}, dir);
  const Csv csv = readCsv(dir / "errors_over_time.csv");
  EXPECT_EQ(csv.header, "t_s,rel_err_mean_m,rel_err_ma2s_m,heading_err_mean_deg,formation_err_m,num_pairs");
  // Bins 0.0 .. 1.9 s hold one estimate each; TRUTH (formation) at 0.0 .. 2.0 s.
  ASSERT_EQ(csv.rows.size(), 21u);
  for (std::size_t k = 0; k < 20; ++k) {
    const auto& r = csv.rows[k];
    ASSERT_EQ(r.size(), 6u) << "row " << k;
    EXPECT_NEAR(number(r[0]), 0.1 * k, 1e-9);
    EXPECT_EQ(r[1], "0.5000");
    EXPECT_EQ(r[2], "0.5000");
    EXPECT_EQ(r[3], "5.730");
    EXPECT_EQ(r[4], "0.5000");  // the follower 0.5 m below its place
    EXPECT_EQ(r[5], "1");
  }
  const auto& last = csv.rows[20];
  ASSERT_EQ(last.size(), 6u);
  EXPECT_EQ(last[0], "2.0");
  EXPECT_EQ(last[1], "");  // no estimate there
  EXPECT_EQ(last[4], "0.5000");
  EXPECT_EQ(last[5], "0");

  ev::writeFormationAndTrajectoryCsv(report, truth, kT0, dir);
  const Csv formation = readCsv(dir / "formation_error.csv");
  EXPECT_EQ(formation.header, "t_s,id,err_m");
  ASSERT_EQ(formation.rows.size(), 21u);  // the follower at every TRUTH sample; not the leader
  EXPECT_EQ(formation.rows[3], (std::vector<std::string>{"0.300", "1", "0.5000"}));
  const Csv traj = readCsv(dir / "trajectories.csv");
  EXPECT_EQ(traj.header, "t_s,id,x,y,z,yaw_rad");
  ASSERT_EQ(traj.rows.size(), 42u);
  EXPECT_EQ(traj.rows[0], (std::vector<std::string>{"0.000", "0", "0.0000", "0.0000", "1.0000", "0.0000"}));
  EXPECT_EQ(traj.rows[41], (std::vector<std::string>{"2.000", "1", "3.0000", "4.0000", "1.0000", "0.0000"}));
}

TEST(EvalOutputFiles, JsonRoundTripAndUnwritableFolderIsAClearError) {
  const fs::path dir = outDir("json");
  const nlohmann::json j = {{"a", 1.25}, {"b", {1, 2}}};
  ev::writeJson(dir / "x.json", j);
  std::ifstream in(dir / "x.json");
  EXPECT_EQ(nlohmann::json::parse(in), j);

  const fs::path missing = dir / "no" / "such" / "folder";
  try {
    ev::writeJson(missing / "summary.json", j);
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "cannot write " + (missing / "summary.json").string());
  }
  try {
    ev::writeRelativeErrorCsv(ev::RunReport{}, missing);
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "cannot write " + (missing / "relative_error.csv").string());
  }
}

TEST(EvalOutputFiles, PlotsWithoutTheScriptWarnAndLeaveNoStalePlot) {
  const fs::path dir = outDir("plots");
  const fs::path scripts = outDir("empty_scripts");  // no plot_run.py in it
  std::ofstream(dir / "relative_error.png") << "an earlier run's plot";
  std::ofstream(dir / "other.png") << "not ours";
  const char* before = std::getenv("GLINT_SCRIPTS_DIR");
  const std::string saved = before ? before : "";
  setenv("GLINT_SCRIPTS_DIR", scripts.c_str(), 1);
  nlohmann::json summary = {{"plots", nlohmann::json::array()}};
  ::testing::internal::CaptureStderr();
  ev::writePlots(dir, summary);
  const std::string err = ::testing::internal::GetCapturedStderr();
  if (before) setenv("GLINT_SCRIPTS_DIR", saved.c_str(), 1);
  else unsetenv("GLINT_SCRIPTS_DIR");
  EXPECT_NE(err.find("warning: " + (scripts / "plot_run.py").string() + " not found"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir / "relative_error.png"));  // a stale plot would pass for this run's
  EXPECT_TRUE(fs::exists(dir / "other.png"));
  EXPECT_EQ(summary["plots"], nlohmann::json::array());
  EXPECT_FALSE(fs::exists(dir / "summary.json"));  // not rewritten without plots
}

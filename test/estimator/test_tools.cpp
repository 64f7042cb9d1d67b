// The CSV contracts of glint-trilaterate and glint-pose (estimator/csv_io.hpp), in-process and through
// the binaries.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "estimator/csv_io.hpp"
#include "flight_sim.hpp"

namespace ge = glint::estimator;

namespace {

std::vector<std::vector<std::string>> parseCsv(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) rows.push_back(ge::splitCsvLine(line));
  return rows;
}

std::string runBinary(const std::string& cmd, const std::string& input, std::string* err_text) {
  const auto dir = std::filesystem::temp_directory_path();
  const auto in_path = dir / ("glint_est_in_" + std::to_string(::getpid()) + ".csv");
  const auto err_path = dir / ("glint_est_err_" + std::to_string(::getpid()) + ".txt");
  std::ofstream(in_path) << input;
  const std::string full = cmd + " < " + in_path.string() + " 2> " + err_path.string();
  FILE* p = ::popen(full.c_str(), "r");
  std::string out;
  char buf[4096];
  size_t n;
  while (p && (n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  if (p) ::pclose(p);
  std::ifstream e(err_path);
  std::stringstream es;
  es << e.rdbuf();
  if (err_text) *err_text = es.str();
  std::filesystem::remove(in_path);
  std::filesystem::remove(err_path);
  return out;
}

const char* kTrilatInput =
    "case,x,y,z,range\n"
    "good,0,0,0,2.1656407827707715\n"
    "good,4,0,0,2.947880594596735\n"
    "good,0,4,0,3.3301651610693423\n"
    "good,0,0,3,2.7730849247724096\n"
    "broken,0,0,0,1\n"
    "broken,4,zero,0,1\n"
    "broken,0,4,0,1\n"
    "line,0,0,0,1\n"
    "line,1,0,0,1\n"
    "line,2,0,0,1.5\n"
    "line,3,0,0,2.5\n"
    "nan,0,0,0,nan\n"
    "nan,4,0,0,1\n"
    "nan,0,4,0,1\n"
    "nan,0,0,3,1\n"
    "flat,0,0,0,2.1656407827707715\n"
    "flat,4,0,0,2.947880594596735\n"
    "flat,0,4,0,3.3301651610693423\n"
    "flat,4,4,0,3.8845849199110063\n"
    "neg,0,0,0,1\n"
    "neg,4,0,0,-1\n"
    "neg,0,4,0,1\n"
    "neg,0,0,3,1\n"
    "short,0,0,0,1\n";

}  // namespace

TEST(TrilaterateCsv, ContractStatusesOrderAndEmptyCoordinates) {
  std::istringstream in(kTrilatInput);
  std::ostringstream out, err;
  const int n = ge::runTrilaterateCsv(in, out, err, {});
  EXPECT_EQ(n, 7);
  const auto rows = parseCsv(out.str());
  ASSERT_EQ(rows.size(), 8u);
  EXPECT_EQ(rows[0], (std::vector<std::string>{"case", "x", "y", "z", "status"}));
  const std::vector<std::pair<std::string, std::string>> want = {
      {"good", "ok"},    {"broken", "invalid"},   {"line", "degenerate"}, {"nan", "invalid"},
      {"flat", "ambiguous"}, {"neg", "invalid"}, {"short", "degenerate"}};
  for (size_t k = 0; k < want.size(); ++k) {
    ASSERT_EQ(rows[k + 1].size(), 5u);
    EXPECT_EQ(rows[k + 1][0], want[k].first);
    EXPECT_EQ(rows[k + 1][4], want[k].second) << want[k].first;
    const bool has_xyz = want[k].second == "ok" || want[k].second == "ambiguous";
    EXPECT_EQ(rows[k + 1][1].empty(), !has_xyz) << want[k].first;
  }
  EXPECT_NEAR(std::stod(rows[1][1]), 1.5, 1e-6);
  EXPECT_NEAR(std::stod(rows[1][2]), 1.2, 1e-6);
  EXPECT_NEAR(std::stod(rows[1][3]), 1.0, 1e-6);
  for (const char* c : {"broken", "line", "nan", "flat", "neg", "short"})
    EXPECT_NE(err.str().find(std::string("case ") + c), std::string::npos) << c;
}

TEST(TrilaterateCsv, HeaderIsOptional) {
  std::string text = kTrilatInput;
  text = text.substr(text.find('\n') + 1);
  std::istringstream in(text);
  std::ostringstream out, err;
  EXPECT_EQ(ge::runTrilaterateCsv(in, out, err, {}), 7);
}

TEST(PoseCsv, ContractEveryKLastRowBadRowsAndAccuracy) {
  glint::test::FlightConfig cfg;
  cfg.seed = 8;
  cfg.sigma_range_m = 0.1;
  cfg.sigma_vel_mps = 0.05;
  cfg.yaw_true_rad = 211.3 * M_PI / 180.0;
  cfg.heights = true;
  const auto fl = glint::test::simulateFlight(cfg);
  std::ostringstream csv;
  csv.precision(17);
  csv << "range,t,zj,vix,viy,viz,vjx,vjy,vjz,zi\n";  // any column order
  for (size_t k = 0; k < fl.steps.size(); ++k) {
    const auto& s = fl.steps[k];
    csv << s.range_m << "," << s.t_s << "," << *s.z_j_m << "," << s.v_i_mps.x() << "," << s.v_i_mps.y()
        << "," << s.v_i_mps.z() << "," << s.v_j_mps.x() << "," << s.v_j_mps.y() << "," << s.v_j_mps.z()
        << "," << *s.z_i_m << "\n";
    if (k == 100) csv << "-1," << s.t_s + 0.05 << ",0,0,0,0,0,0,0,0\n";      // negative range
    if (k == 150) csv << "3," << s.t_s << ",0,0,0,0,0,0,0,0\n";               // repeated time
    if (k == 200) csv << "abc," << s.t_s + 0.05 << ",0,0,0,0,0,0,0,0\n";      // not a number
  }
  std::istringstream in(csv.str());
  std::ostringstream out, err;
  ASSERT_EQ(ge::runPoseCsv(in, out, err, "aml", {}, 10), 3);  // rows were rejected
  const auto rows = parseCsv(out.str());
  EXPECT_EQ(rows[0], (std::vector<std::string>{"t", "px", "py", "pz", "yaw_deg", "cost"}));
  const long data_rows = static_cast<long>(fl.steps.size()) + 3;  // 304: rows 10, 20, …, 300 and 303
  EXPECT_EQ(rows.size(), 1u + 30u + 1u);
  EXPECT_EQ(rows.back()[0], std::to_string(fl.steps.back().t_s).substr(0, 2));
  (void)data_rows;
  for (size_t k = 1; k < rows.size(); ++k) {
    ASSERT_EQ(rows[k].size(), 6u);
    const double yaw = std::stod(rows[k][4]);
    EXPECT_GE(yaw, 0.0);
    EXPECT_LT(yaw, 360.0);
  }
  const auto& last = rows.back();
  const Eigen::Vector3d p(std::stod(last[1]), std::stod(last[2]), std::stod(last[3]));
  EXPECT_LT((p - fl.p_true_m.back()).norm(), 0.4);
  EXPECT_LT(glint::test::headingErrorDeg(std::stod(last[4]) * M_PI / 180, cfg.yaw_true_rad), 3.0);
  EXPECT_NE(err.str().find("not positive"), std::string::npos) << err.str();
  EXPECT_NE(err.str().find("time not increasing"), std::string::npos);
  EXPECT_NE(err.str().find("not a number"), std::string::npos);
  // The EKF answers in the same format.
  std::istringstream in2(csv.str());
  std::ostringstream out2, err2;
  ASSERT_EQ(ge::runPoseCsv(in2, out2, err2, "ekf", {}, 10), 3);
  EXPECT_EQ(parseCsv(out2.str()).size(), rows.size());
}

TEST(PoseCsv, MissingColumnIsAnError) {
  std::istringstream in("t,vix,viy,viz,vjx,vjy,range\n0,0,0,0,0,0,1\n");
  std::ostringstream out, err;
  EXPECT_EQ(ge::runPoseCsv(in, out, err, "aml", {}, 1), 2);
  EXPECT_NE(err.str().find("vjz"), std::string::npos);
}

TEST(Binaries, TrilaterateAndPoseRun) {
  std::string err;
  const std::string out = runBinary(std::string(GLINT_TRILATERATE_EXE) + " --method ml", kTrilatInput, &err);
  const auto rows = parseCsv(out);
  ASSERT_EQ(rows.size(), 8u);
  EXPECT_EQ(rows[1][4], "ok");
  EXPECT_NE(err.find("case broken"), std::string::npos);
  for (const char* m : {"aml", "dos"}) {
    const auto r = parseCsv(runBinary(std::string(GLINT_TRILATERATE_EXE) + " --method " + m, kTrilatInput, nullptr));
    ASSERT_EQ(r.size(), 8u) << m;
    EXPECT_NEAR(std::stod(r[1][1]), 1.5, 1e-6) << m;
  }
  const std::string pose_in =
      "t,vix,viy,viz,vjx,vjy,vjz,range\n0,0,0,0,0,0,0,3\n0.1,1,0,0,0,1,0,3.1\n0.2,1,0,0,0,1,0,3.2\n";
  const auto pr = parseCsv(runBinary(std::string(GLINT_POSE_EXE) + " --tau 10 --every 1 --estimator aml", pose_in, &err));
  ASSERT_EQ(pr.size(), 3u);
  EXPECT_EQ(pr[0][0], "t");
  EXPECT_EQ(pr[1][0], "0.1");
  EXPECT_EQ(pr[2][0], "0.2");
}

namespace {
// The exit code of cmd with input on stdin (stdout and stderr discarded).
int exitCode(const std::string& cmd, const std::string& input) {
  const auto in_path = std::filesystem::temp_directory_path() / ("glint_est_rc_" + std::to_string(::getpid()) + ".csv");
  std::ofstream(in_path) << input;
  const int rc = std::system((cmd + " < " + in_path.string() + " > /dev/null 2>&1").c_str());
  std::filesystem::remove(in_path);
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}
}  // namespace

TEST(Binaries, ExitCodesSayWhetherInputWasRejected) {
  const std::string good = "case,x,y,z,range\ngood,0,0,0,2.1656407827707715\ngood,4,0,0,2.947880594596735\n"
                           "good,0,4,0,3.3301651610693423\ngood,0,0,3,2.7730849247724096\n";
  EXPECT_EQ(exitCode(GLINT_TRILATERATE_EXE, good), 0);
  EXPECT_EQ(exitCode(GLINT_TRILATERATE_EXE, kTrilatInput), 3);  // broken, line, nan, neg, short
  int without = 0;
  std::istringstream in(kTrilatInput);
  std::ostringstream out, err;
  ge::runTrilaterateCsv(in, out, err, {}, &without);
  EXPECT_EQ(without, 5);  // broken, line (degenerate), nan, neg, short; flat is ambiguous
  const std::string pose_good = "t,vix,viy,viz,vjx,vjy,vjz,range\n0,0,0,0,0,0,0,3\n0.1,1,0,0,0,1,0,3.1\n";
  EXPECT_EQ(exitCode(GLINT_POSE_EXE, pose_good), 0);
  EXPECT_EQ(exitCode(GLINT_POSE_EXE, pose_good + "0.2,1,0,0,0,1,0,abc\n"), 3);
  // Options: finite and in range, else exit 2 before any input is read.
  EXPECT_EQ(exitCode(std::string(GLINT_TRILATERATE_EXE) + " --sigma nan", good), 2);
  EXPECT_EQ(exitCode(std::string(GLINT_TRILATERATE_EXE) + " --sigma -1", good), 2);
  EXPECT_EQ(exitCode(std::string(GLINT_POSE_EXE) + " --tau inf", pose_good), 2);
  EXPECT_EQ(exitCode(std::string(GLINT_POSE_EXE) + " --range-sigma 0", pose_good), 2);
  EXPECT_EQ(exitCode(std::string(GLINT_POSE_EXE) + " --every 0", pose_good), 2);
}

TEST(TrilaterateCsv, InconsistentRangesAreFlaggedNotOk) {
  // Six anchors around the target (1.5, 1.2, 0.9), the range to (4, 0, 0) 3 m too long: no point
  // explains them all (with four anchors a wrong point can still fit within noise).
  const std::string csv = "case,x,y,z,range\n"
                          "wild,0,0,0,2.1213203435596424\n"
                          "wild,4,0,0,5.9154759474226504\n"
                          "wild,0,4,0,3.3015148038438356\n"
                          "wild,0,0,3,2.8460498941515415\n"
                          "wild,4,4,0,3.8600518131237562\n"
                          "wild,4,4,3,4.3011626335213133\n"
                          "good,0,0,0,2.1656407827707715\n"
                          "good,4,0,0,2.947880594596735\n"
                          "good,0,4,0,3.3301651610693423\n"
                          "good,0,0,3,2.7730849247724096\n";
  std::istringstream in(csv);
  std::ostringstream out, err;
  int without = 0;
  EXPECT_EQ(ge::runTrilaterateCsv(in, out, err, {}, &without), 2);
  const auto rows = parseCsv(out.str());
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[1][0], "wild");
  EXPECT_EQ(rows[1][4], "inconsistent");
  EXPECT_FALSE(rows[1][1].empty());  // the best fit is still given
  EXPECT_EQ(rows[2][4], "ok");
  EXPECT_EQ(without, 1);
  EXPECT_NE(err.str().find("case wild: inconsistent"), std::string::npos) << err.str();
  EXPECT_EQ(exitCode(GLINT_TRILATERATE_EXE, csv), 3);
  // A gate wide enough accepts it.
  EXPECT_EQ(exitCode(std::string(GLINT_TRILATERATE_EXE) + " --gate 1000", csv), 0);
}

namespace {

// The flight of ContractEveryKLastRowBadRowsAndAccuracy as glint-pose input; `extra` may add a
// row after row k.
template <class Extra>
std::string poseInput(Extra extra) {
  glint::test::FlightConfig cfg;
  cfg.seed = 8;
  cfg.sigma_range_m = 0.1;
  cfg.sigma_vel_mps = 0.05;
  cfg.yaw_true_rad = 211.3 * M_PI / 180.0;
  const auto fl = glint::test::simulateFlight(cfg);
  std::ostringstream csv;
  csv.precision(17);
  csv << "t,vix,viy,viz,vjx,vjy,vjz,range\n";
  for (size_t k = 0; k < fl.steps.size(); ++k) {
    const auto& s = fl.steps[k];
    csv << s.t_s << "," << s.v_i_mps.x() << "," << s.v_i_mps.y() << "," << s.v_i_mps.z() << "," << s.v_j_mps.x()
        << "," << s.v_j_mps.y() << "," << s.v_j_mps.z() << "," << s.range_m << "\n";
    extra(k, s, csv);
  }
  return csv.str();
}

std::vector<std::string> lastPoseRow(const std::string& input, std::string* err_text = nullptr) {
  std::istringstream in(input);
  std::ostringstream out, err;
  ge::runPoseCsv(in, out, err, "aml", {}, 1000000);  // 3 when a row was refused, 0 otherwise
  if (err_text) *err_text = err.str();
  return parseCsv(out.str()).back();
}

}  // namespace

// One row with a far-future time once froze glint-pose for the rest of the input (every later
// row "not increasing"): refused alone, the last estimate is the clean run's, bit for bit.
TEST(PoseCsv, FarFutureTimeDoesNotFreezeTheRest) {
  const auto clean = lastPoseRow(poseInput([](size_t, const ge::RangeStep&, std::ostream&) {}));
  std::string err;
  const auto poisoned = lastPoseRow(poseInput([](size_t k, const ge::RangeStep& s, std::ostream& o) {
    if (k == 100) o << "1e9,0,0,0,0,0,0," << s.range_m << "\n";
  }), &err);
  ASSERT_EQ(clean.size(), 6u);
  ASSERT_FALSE(clean[1].empty());
  for (int c = 1; c < 6; ++c) EXPECT_EQ(poisoned[c], clean[c]) << c;
  EXPECT_NE(err.find("jumped ahead"), std::string::npos) << err;
  EXPECT_EQ(err.find("not increasing"), std::string::npos) << err;
}

// A velocity of 1e20 m/s once made glint-pose print positions of -5e18 m.
TEST(PoseCsv, AbsurdVelocityIsRefused) {
  const auto clean = lastPoseRow(poseInput([](size_t, const ge::RangeStep&, std::ostream&) {}));
  std::string err;
  const auto poisoned = lastPoseRow(poseInput([](size_t k, const ge::RangeStep& s, std::ostream& o) {
    if (k == 100) o << s.t_s + 0.01 << ",1e20,0,0,0,0,0," << s.range_m << "\n";
  }), &err);
  for (int c = 1; c < 6; ++c) EXPECT_EQ(poisoned[c], clean[c]) << c;
  EXPECT_NE(err.find("beyond 50 m/s"), std::string::npos) << err;
}

// The input's time restarts at 0 (two files concatenated): after 5 rows the estimator starts
// over on the new time and estimates again.
TEST(PoseCsv, RestartedTimeIsTakenAfterFiveRows) {
  const std::string once = poseInput([](size_t, const ge::RangeStep&, std::ostream&) {});
  const std::string twice = once + once.substr(once.find('\n') + 1);
  std::string err;
  const auto last = lastPoseRow(twice, &err);
  const auto clean = lastPoseRow(once);
  EXPECT_NE(err.find("starts over"), std::string::npos) << err;
  ASSERT_FALSE(last[1].empty());
  EXPECT_NEAR(std::stod(last[1]), std::stod(clean[1]), 0.5);
  EXPECT_NEAR(std::stod(last[2]), std::stod(clean[2]), 0.5);
}

// glint-trilaterate once said `ok` for ranges no point fits.
TEST(Trilaterate, InconsistentRangesAreFlagged) {
  const std::vector<Eigen::Vector3d> anchors{{0, 0, 0}, {4, 0, 0}, {0, 4, 0}, {0, 0, 3}, {4, 4, 1}};
  const Eigen::Vector3d p(1.5, 1.0, 0.7);
  std::vector<double> ranges;
  for (const auto& a : anchors) ranges.push_back((a - p).norm());
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::vector<double> noisy = ranges;
  for (auto& r : noisy) r += 0.1 * n01(rng);  // honest noise at the assumed sigma
  EXPECT_EQ(ge::trilaterate(anchors, noisy).status, ge::TrilaterationStatus::kOk);
  std::vector<double> wild = ranges;
  wild[1] = 40.0;
  wild[3] = 0.2;
  const auto r = ge::trilaterate(anchors, wild);
  EXPECT_EQ(r.status, ge::TrilaterationStatus::kInconsistent) << r.reason;
  EXPECT_STREQ(ge::toString(r.status), "inconsistent");
  std::istringstream in("case,x,y,z,range\nw,0,0,0,1\nw,4,0,0,50\nw,0,4,0,1\nw,0,0,3,50\nw,4,4,1,1\n");
  std::ostringstream out, err;
  ge::runTrilaterateCsv(in, out, err, {});
  EXPECT_EQ(parseCsv(out.str()).back().back(), "inconsistent");
}

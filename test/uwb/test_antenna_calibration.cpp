// The antenna-delay calibration (uwb/antenna_calibration.hpp) on ranges drawn from a known model —
// D = 5 m, bias 0.12 m, sigma 0.05 m, 10 % NLOS outliers adding U(0.3, 1.0) m, seeded —, the
// CI's coverage over 200 seeds (normal and bootstrap), the refusals, and glint-uwb-calibrate end to
// end on a capture file built with encodeNodeFrame2 and on a glint log.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <glint/uwb_range_t.hpp>

#include "runtime/log_file.hpp"
#include "uwb/antenna_calibration.hpp"
#include "uwb/linktrack.hpp"

namespace {

using glint::uwb::CalibrationParams;
using glint::uwb::CalibrationResult;
using glint::uwb::CiMethod;

constexpr double kD = 5.0, kBias = 0.12, kSigma = 0.05, kNlosShare = 0.10;

std::vector<double> draw(std::size_t n, uint64_t seed, double sigma = kSigma, double nlos = kNlosShare) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::vector<double> r(n);
  for (double& x : r) {
    x = kD + kBias + sigma * gauss(rng);
    if (uni(rng) < nlos) x += 0.3 + 0.7 * uni(rng);
  }
  return r;
}

CalibrationParams params(CiMethod ci = CiMethod::kNormal) {
  CalibrationParams p;
  p.distance_m = kD;
  p.ci = ci;
  return p;
}

TEST(AntennaCalibration, RecoversTheBiasWithin1cmAndItsCi) {
  for (uint64_t seed : {1u, 2u, 3u}) {
    const std::vector<double> r = draw(2000, seed);
    const CalibrationResult c = glint::uwb::calibrateAntennaDelay(r, params());
    ASSERT_TRUE(c.ok) << c.why;
    EXPECT_NEAR(c.bias_m, kBias, 0.01);
    EXPECT_LE(c.ci_low_m, kBias);
    EXPECT_GE(c.ci_high_m, kBias);
    EXPECT_LT(c.ci_high_m - c.ci_low_m, 0.01);  // 2 · 1.96 · 0.05 / sqrt(1800) ≈ 4.6 mm
    EXPECT_NEAR(c.robust_sigma_m, kSigma, 0.01);
    EXPECT_EQ(c.n_used + c.nRejected(), 2000u);
    EXPECT_NEAR(static_cast<double>(c.n_rejected_high), 200.0, 45.0);  // the NLOS share, and a few Gaussian tails
    // The median is pulled up by the one-sided outliers; the trimmed mean is not.
    EXPECT_GT(c.median_bias_m, c.bias_m);
    std::printf("seed %llu: bias %.4f CI [%.4f, %.4f] median bias %.4f sigma %.4f used %zu rejected %zu\n",
                static_cast<unsigned long long>(seed), c.bias_m, c.ci_low_m, c.ci_high_m, c.median_bias_m,
                c.robust_sigma_m, c.n_used, c.nRejected());
  }
}

double coverage(CiMethod ci, std::size_t n, int seeds) {
  int covered = 0;
  CalibrationParams p = params(ci);
  p.bootstrap_resamples = 400;
  for (int s = 0; s < seeds; ++s) {
    const CalibrationResult c = glint::uwb::calibrateAntennaDelay(draw(n, 1000 + static_cast<uint64_t>(s)), p);
    EXPECT_TRUE(c.ok) << c.why;
    if (c.ci_low_m <= kBias && kBias <= c.ci_high_m) ++covered;
  }
  return static_cast<double>(covered) / seeds;
}

TEST(AntennaCalibration, NormalCiCoversTheTruthNear95PercentOver200Seeds) {
  const double cov = coverage(CiMethod::kNormal, 300, 200);
  std::printf("normal CI coverage, n = 300, 200 seeds: %.3f\n", cov);
  EXPECT_GE(cov, 0.90);
  EXPECT_LE(cov, 0.99);
}

TEST(AntennaCalibration, BootstrapCiCoversTheTruthNear95PercentOver200Seeds) {
  const double cov = coverage(CiMethod::kBootstrap, 300, 200);
  std::printf("bootstrap CI coverage, n = 300, 400 resamples, 200 seeds: %.3f\n", cov);
  EXPECT_GE(cov, 0.90);
  EXPECT_LE(cov, 0.99);
}

TEST(AntennaCalibration, BootstrapIsRepeatableWithItsSeed) {
  const std::vector<double> r = draw(500, 9);
  const CalibrationResult a = glint::uwb::calibrateAntennaDelay(r, params(CiMethod::kBootstrap));
  const CalibrationResult b = glint::uwb::calibrateAntennaDelay(r, params(CiMethod::kBootstrap));
  EXPECT_EQ(a.ci_low_m, b.ci_low_m);
  EXPECT_EQ(a.ci_high_m, b.ci_high_m);
  const CalibrationResult n = glint::uwb::calibrateAntennaDelay(r, params());
  EXPECT_NEAR(a.ci_high_m - a.ci_low_m, n.ci_high_m - n.ci_low_m, 0.3 * (n.ci_high_m - n.ci_low_m));
}

TEST(AntennaCalibration, RefusesTooFewRanges) {
  std::vector<double> r = draw(29, 5, kSigma, 0.0);
  CalibrationResult c = glint::uwb::calibrateAntennaDelay(r, params());
  EXPECT_FALSE(c.ok);
  EXPECT_NE(c.why.find("too few"), std::string::npos) << c.why;
  // Invalid distances are dropped and counted, not used: 29 good + 3 invalid is still too few.
  r.insert(r.end(), {0.0, -0.2, std::numeric_limits<double>::quiet_NaN()});
  c = glint::uwb::calibrateAntennaDelay(r, params());
  EXPECT_FALSE(c.ok);
  EXPECT_EQ(c.n_invalid, 3u);
  r.push_back(kD + kBias);
  c = glint::uwb::calibrateAntennaDelay(r, params());
  EXPECT_TRUE(c.ok) << c.why;
  EXPECT_EQ(c.n_input, 33u);
}

TEST(AntennaCalibration, RefusesWhatIsNotALineOfSight) {
  CalibrationResult c = glint::uwb::calibrateAntennaDelay(draw(1000, 6, 0.30, 0.0), params());
  EXPECT_FALSE(c.ok);
  EXPECT_NE(c.why.find("robust sigma"), std::string::npos) << c.why;
  c = glint::uwb::calibrateAntennaDelay(draw(1000, 7, kSigma, 0.45), params());
  EXPECT_FALSE(c.ok);
  EXPECT_NE(c.why.find("line of sight"), std::string::npos) << c.why;  // the MAD itself is blown up by 45 %
  CalibrationParams wrong_d = params();
  wrong_d.distance_m = 4.0;  // D mistyped by a metre
  c = glint::uwb::calibrateAntennaDelay(draw(1000, 8), wrong_d);
  EXPECT_FALSE(c.ok);
  EXPECT_NE(c.why.find("check the distance"), std::string::npos) << c.why;
  wrong_d.distance_m = 0.0;
  EXPECT_THROW(glint::uwb::calibrateAntennaDelay(draw(100, 8), wrong_d), std::invalid_argument);
}

// ---- glint-uwb-calibrate end to end ----

struct ToolRun {
  int code = -1;
  std::string out;
};

ToolRun run(const std::string& args) {
  const std::string cmd = std::string(GLINT_BIN_DIR) + "/glint-uwb-calibrate " + args + " 2>&1";
  ToolRun r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  std::size_t got = 0;
  while ((got = std::fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, got);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

double field(const std::string& out, const std::string& key) {
  const std::size_t at = out.find("\n" + key + ": ");
  if (at == std::string::npos) return std::numeric_limits<double>::quiet_NaN();
  return std::stod(out.substr(at + key.size() + 3));
}

std::string tempPath(const std::string& name) {
  return ::testing::TempDir() + "glint_calib_" + name;
}

// Module 1's NodeFrame2s, one range to node 2 each, with a little garbage between some frames.
std::vector<double> writeCapture(const std::string& path, const std::vector<double>& ranges) {
  std::ofstream f(path, std::ios::binary);
  std::vector<double> as_sent;
  for (std::size_t i = 0; i < ranges.size(); ++i) {
    glint::linktrack::LinkTrackFrame fr;
    fr.role = glint::linktrack::role::kTag;
    fr.id = 1;
    fr.system_time_ms = static_cast<uint32_t>(1000 + 20 * i);
    glint::linktrack::LinkTrackNode n;
    n.role = glint::linktrack::role::kTag;
    n.id = 2;
    n.distance_m = ranges[i];
    n.rx_rssi_dbm = -80.0;
    n.fp_rssi_dbm = -82.0;
    fr.nodes.push_back(n);
    const std::vector<uint8_t> bytes = glint::linktrack::encodeNodeFrame2(fr);
    f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    if (i % 97 == 0) f.write("\x55\x04garbage", 9);
    as_sent.push_back(std::round(ranges[i] * 1000.0) / 1000.0);  // the format's mm
  }
  return as_sent;
}

TEST(AntennaCalibrationTool, CaptureFileEndToEnd) {
  const std::string path = tempPath("capture.bin");
  const std::vector<double> sent = writeCapture(path, draw(1500, 11));
  const ToolRun r = run("--distance-m 5 --capture " + path);
  ASSERT_EQ(r.code, 0) << r.out;
  const CalibrationResult c = glint::uwb::calibrateAntennaDelay(sent, params());
  EXPECT_EQ(field(r.out, "ranges"), 1500.0) << r.out;
  EXPECT_EQ(field(r.out, "used"), static_cast<double>(c.n_used));
  EXPECT_EQ(field(r.out, "rejected"), static_cast<double>(c.nRejected()));
  EXPECT_NEAR(field(r.out, "bias_m"), c.bias_m, 1e-4);
  EXPECT_NEAR(field(r.out, "bias_m"), kBias, 0.01);
  EXPECT_NEAR(field(r.out, "median_m"), c.median_m, 1e-4);
  EXPECT_NEAR(field(r.out, "robust_sigma_m"), c.robust_sigma_m, 1e-4);
  EXPECT_NE(r.out.find("result: ok"), std::string::npos);
  EXPECT_NE(r.out.find("NAssistant"), std::string::npos);
  std::printf("%s", r.out.c_str());
  // The same with --node, and a node that is not there.
  EXPECT_EQ(run("--distance-m 5 --capture " + path + " --node 2").code, 0);
  EXPECT_EQ(run("--distance-m 5 --capture " + path + " --node 3").code, 1);
}

TEST(AntennaCalibrationTool, ExitCodes) {
  const std::string path = tempPath("short.bin");
  writeCapture(path, draw(20, 12));
  const ToolRun few = run("--distance-m 5 --capture " + path);
  EXPECT_EQ(few.code, 1) << few.out;
  EXPECT_NE(few.out.find("too few"), std::string::npos) << few.out;
  EXPECT_EQ(run("--distance-m nan --capture " + path).code, 2);
  EXPECT_EQ(run("--distance-m -1 --capture " + path).code, 2);
  EXPECT_EQ(run("--capture " + path).code, 2);                                  // no distance
  EXPECT_EQ(run("--distance-m 5").code, 2);                                     // no input
  EXPECT_EQ(run("--distance-m 5 --capture " + path + " --log " + path).code, 2);  // both
  EXPECT_EQ(run("--distance-m 5 --capture " + path + " --pair 1:2").code, 2);   // --pair needs --log
  EXPECT_EQ(run("--distance-m 5 --capture " + path + " --node 300").code, 2);
  EXPECT_EQ(run("--distance-m 5 --capture " + path + " --node 2.5").code, 2);
  EXPECT_EQ(run("--distance-m 5 --capture " + path + " --k 0").code, 2);
  EXPECT_EQ(run("--distance-m 5 --capture /nonexistent/x").code, 1);
}

TEST(AntennaCalibrationTool, GlintLogEndToEnd) {
  const std::string path = tempPath("ranges.lcmlog");
  const std::vector<double> r12 = draw(800, 13);
  {
    glint::runtime::LogWriter w(path);
    ASSERT_TRUE(w.good());
    auto put = [&](int a, int b, double range, int64_t t) {
      glint::uwb_range_t m{};
      m.utime = t;
      m.sender_id = -1;
      m.initiator_id = a;
      m.responder_id = b;
      m.range_m = range;
      m.initiator_tag = m.responder_tag = -1;
      std::vector<uint8_t> buf(static_cast<std::size_t>(m.getEncodedSize()));
      m.encode(buf.data(), 0, static_cast<int>(buf.size()));
      w.write(t, "UWB_RANGE", buf.data(), static_cast<uint32_t>(buf.size()));
    };
    for (std::size_t i = 0; i < r12.size(); ++i) {
      put(i % 2 ? 1 : 2, i % 2 ? 2 : 1, r12[i], static_cast<int64_t>(1000 * i));  // both directions
      put(1, 3, 7.0, static_cast<int64_t>(1000 * i + 500));                      // another pair
    }
  }
  EXPECT_EQ(run("--distance-m 5 --log " + path).code, 1);  // two pairs: choose one
  const ToolRun r = run("--distance-m 5 --log " + path + " --pair 2:1");
  ASSERT_EQ(r.code, 0) << r.out;
  const CalibrationResult c = glint::uwb::calibrateAntennaDelay(r12, params());
  EXPECT_EQ(field(r.out, "ranges"), 800.0) << r.out;
  EXPECT_NEAR(field(r.out, "bias_m"), c.bias_m, 1e-4);
  EXPECT_NEAR(field(r.out, "bias_m"), kBias, 0.015);
}

}  // namespace

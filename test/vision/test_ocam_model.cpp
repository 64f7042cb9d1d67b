// OCamCalib model: golden vectors from the reference implementation, round trips, parser errors.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "test_data.hpp"
#include "vision/ocam_model.hpp"

namespace fs = std::filesystem;
using glint::vision::OcamModel;
using glint::vision::OcamParseError;

namespace {

// The three other real calibrations and the golden vectors are not redistributable (shared data).
fs::path calibDir() { return glint::test::sharedDataDir() / "ocamcalib"; }

std::string readText(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

#define REQUIRE_SHARED(path) GLINT_SKIP_WITHOUT_SHARED(path)

std::vector<std::vector<double>> readCsvSection(const fs::path& p, const std::string& marker) {
  std::ifstream in(p);
  std::vector<std::vector<double>> rows;
  bool on = false;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("#", 0) == 0) {
      on = line.find(marker) != std::string::npos;
      continue;
    }
    if (!on || line.empty()) continue;
    std::vector<double> r;
    std::stringstream ss(line);
    for (std::string f; std::getline(ss, f, ',');) r.push_back(std::stod(f));
    rows.push_back(r);
  }
  return rows;
}

// The upstream file as copied into test/data (identical to the shipped config/cameras default).
const std::string kDefault = (glint::test::testDataDir() / "ocamcalib" / "calib_results_bf_uv_fe.txt").string();

}  // namespace

TEST(OcamModel, DefaultCalibrationParses) {
  const OcamModel m = OcamModel::fromFile(kDefault);
  EXPECT_EQ(m.height(), 480);
  EXPECT_EQ(m.width(), 752);
  ASSERT_EQ(m.forwardPoly().size(), 5u);
  EXPECT_DOUBLE_EQ(m.forwardPoly()[0], -2.595395e+02);
  ASSERT_EQ(m.inversePoly().size(), 10u);
  EXPECT_DOUBLE_EQ(m.inversePoly()[9], 3.593416);
  EXPECT_DOUBLE_EQ(m.centerRow(), 229.581672);
  EXPECT_DOUBLE_EQ(m.centerCol(), 364.430465);
  EXPECT_DOUBLE_EQ(m.c(), 1.000314);
  EXPECT_DOUBLE_EQ(m.d(), -0.000012);
  EXPECT_DOUBLE_EQ(m.e(), -0.000158);
}

TEST(OcamModel, GoldenCam2World) {
  const fs::path golden = calibDir() / "calib_results_bf_uv_fe.golden.csv";
  REQUIRE_SHARED(golden);
  const OcamModel m = OcamModel::fromFile(kDefault);
  const auto rows = readCsvSection(golden, "cam2world");
  ASSERT_EQ(rows.size(), 36u);
  double worst = 0.0;
  for (const auto& r : rows) {
    const Eigen::Vector3d v = m.cam2world(r[0], r[1]);
    EXPECT_NEAR(v.norm(), 1.0, 1e-12);
    for (int i = 0; i < 3; ++i) {
      // The golden file prints 12 decimals: rounding alone is <= 5e-13.
      EXPECT_NEAR(v[i], r[2 + static_cast<std::size_t>(i)], 1e-9) << "pixel " << r[0] << "," << r[1];
      worst = std::max(worst, std::abs(v[i] - r[2 + static_cast<std::size_t>(i)]));
    }
  }
  RecordProperty("max_abs_error", std::to_string(worst));
}

TEST(OcamModel, GoldenWorld2Cam) {
  const fs::path golden = calibDir() / "calib_results_bf_uv_fe.golden.csv";
  REQUIRE_SHARED(golden);
  const OcamModel m = OcamModel::fromFile(kDefault);
  const auto rows = readCsvSection(golden, "world2cam");
  ASSERT_EQ(rows.size(), 6u);
  for (const auto& r : rows) {
    const Eigen::Vector2d px = m.world2cam(Eigen::Vector3d(r[0], r[1], r[2]));
    // 9 printed decimals: rounding <= 5e-10 px.
    EXPECT_NEAR(px.x(), r[3], 1e-9);
    EXPECT_NEAR(px.y(), r[4], 1e-9);
  }
}

TEST(OcamModel, OpticalAxisAndCentre) {
  const OcamModel m = OcamModel::fromFile(kDefault);
  const Eigen::Vector3d v = m.cam2world(m.centerRow(), m.centerCol());
  EXPECT_NEAR((v - Eigen::Vector3d(0, 0, -1)).norm(), 0.0, 1e-15);
  const Eigen::Vector2d px = m.world2cam(Eigen::Vector3d(0, 0, -3));
  EXPECT_DOUBLE_EQ(px.x(), m.centerRow());
  EXPECT_DOUBLE_EQ(px.y(), m.centerCol());
  // Scale invariance of world2cam.
  const Eigen::Vector3d d(0.3, -0.2, -0.7);
  EXPECT_NEAR((m.world2cam(d) - m.world2cam(5.0 * d)).norm(), 0.0, 1e-9);
}

// pixel -> ray -> pixel. The inverse polynomial is a fit of the forward one over the field of
// view the camera sees; we test every 2nd pixel of the whole image that lies inside the image
// circle, taken as the radius from the centre at which the ray is 100 deg off the optical axis
// (the lenses here cover ~180-200 deg), and report the worst error over the full image too.
TEST(OcamModel, RoundTripAllCalibrations) {
  REQUIRE_SHARED(calibDir());
  int files = 0;
  for (const char* name : {"calib_results_bf_uv_fe.txt", "calib_results_bf_uv_25001879.txt",
                           "calib_results_bf_uv_25003649.txt", "calib_results_bs_uv_40494086.txt"}) {
    const OcamModel m = OcamModel::fromFile((calibDir() / name).string());
    ++files;
    double worst_in = 0.0, worst_all = 0.0;
    int tested = 0;
    for (int r = 0; r < m.height(); r += 2)
      for (int c = 0; c < m.width(); c += 2) {
        const Eigen::Vector3d v = m.cam2world(r, c);
        const double err = (m.world2cam(v) - Eigen::Vector2d(r, c)).norm();
        worst_all = std::max(worst_all, err);
        const double off_axis_deg = std::acos(-v.z()) * 180.0 / M_PI;
        if (off_axis_deg > 100.0) continue;
        worst_in = std::max(worst_in, err);
        ++tested;
      }
    EXPECT_GT(tested, m.height() * m.width() / 4 / 2) << name;
    EXPECT_LT(worst_in, 0.01) << name;
    std::printf("[round trip] %s: worst %.2e px inside 100 deg (%d px), %.2e px over the image\n",
                name, worst_in, tested, worst_all);
  }
  EXPECT_EQ(files, 4);
}

TEST(OcamModel, AllFourFilesParse) {
  REQUIRE_SHARED(calibDir());
  int n = 0;
  for (const auto& e : fs::directory_iterator(calibDir())) {
    if (e.path().extension() != ".txt") continue;
    EXPECT_NO_THROW(OcamModel::fromFile(e.path().string())) << e.path();
    ++n;
  }
  EXPECT_EQ(n, 4);
  const OcamModel basler = OcamModel::fromFile((calibDir() / "calib_results_bs_uv_40494086.txt").string());
  EXPECT_EQ(basler.height(), 600);
  EXPECT_EQ(basler.width(), 960);
  EXPECT_EQ(basler.inversePoly().size(), 13u);
}

TEST(OcamModel, ToleratesCrlfAndTrailingSpaces) {
  const std::string base = readText(kDefault);
  std::string crlf;
  for (char ch : base) {
    if (ch == '\n') crlf += "  \r\n";
    else crlf += ch;
  }
  const OcamModel a = OcamModel::parseString(base), b = OcamModel::parseString(crlf);
  EXPECT_EQ((a.cam2world(10, 20) - b.cam2world(10, 20)).norm(), 0.0);
}

namespace {

// The default file with its 0-based line `idx` replaced (or erased if `repl` is null).
std::string edited(int idx, const char* repl) {
  std::stringstream in(readText(kDefault));
  std::string out, line;
  for (int i = 0; std::getline(in, line); ++i) {
    if (i == idx) {
      if (!repl) continue;
      line = repl;
    }
    out += line + "\n";
  }
  return out;
}

void expectRejected(const std::string& text, int line, const std::string& reason_part) {
  try {
    OcamModel::parseString(text, "bad.txt");
    ADD_FAILURE() << "accepted a malformed file; expected line " << line << ": " << reason_part;
  } catch (const OcamParseError& e) {
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_NE(std::string(e.what()).find(reason_part), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).rfind("bad.txt:" + std::to_string(line) + ": ", 0), 0u) << e.what();
  }
}

}  // namespace

// File lines (1-based): 3 forward poly, 7 inverse poly, 11 centre, 15 affine, 19 size.
TEST(OcamModel, RejectsMalformedFiles) {
  expectRejected(edited(18, nullptr), 20, "missing line: image size");  // size line deleted
  // Affine line deleted: the size line is read as the affine terms.
  expectRejected(edited(14, nullptr), 18, "affine parameters (c d e): expected 3 values, found 2");
  expectRejected("", 1, "missing line: forward polynomial");
  expectRejected(edited(10, "229.581672 36x4.430465"), 11, "'36x4.430465' is not a finite number");
  expectRejected(edited(2, "5 -2.595395e+02 0 1.626945e-03 -2.328091e-06"), 3,
                 "expected 5 coefficients, found 4");
  expectRejected(edited(6, "11 388.557547 220.910537"), 7, "expected 11 coefficients, found 2");
  expectRejected(edited(10, "229.581672"), 11, "expected 2 values, found 1");
  expectRejected(edited(14, "1.000314 -0.000012"), 15, "expected 3 values, found 2");
  expectRejected(edited(18, "480 752 1"), 19, "expected 2 values, found 3");
  expectRejected(edited(18, "480.5 752"), 19, "positive integers");
  expectRejected(edited(2, "2.5 -259 0"), 3, "not an integer");
  expectRejected(edited(2, "2 259 0"), 3, "a0 must be negative");
  expectRejected(edited(14, "1 1 1"), 15, "c - d*e is zero");
  expectRejected(edited(10, "nan 364.4"), 11, "'nan' is not a finite number");
  expectRejected(readText(kDefault) + "\n1 2 3\n", 22, "unexpected data");
}

TEST(OcamModel, MissingFileIsAnError) {
  EXPECT_THROW(OcamModel::fromFile("/nonexistent/calib.txt"), std::runtime_error);
}

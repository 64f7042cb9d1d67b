// Must-show: the reflection estimator on pixel tracks generated from known geometry
// through the real calibration, accuracy against the truth as a function of range; glint-reflect
// on the same kind of track; the marker-spacing baseline against the reflection at long range.
//
// The table: ./build-refl/bin/test_reflection --gtest_filter='ReflectionAccuracy.*'
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "calib_path.hpp"
#include "estimator/csv_io.hpp"
#include "estimator/marker_baseline.hpp"
#include "estimator/reflection.hpp"
#include "synth.hpp"

namespace ge = glint::estimator;
namespace gt = glint::test;
namespace gv = glint::vision;
using Eigen::Vector3d;

namespace {

const gv::OcamModel& model() {
  static const auto m = gv::OcamModel::fromFile(gt::defaultCalib());
  return m;
}

constexpr double kDeg = ge::kDegToRad;
constexpr double kFps = 60.0;
constexpr double kTrackS = 3.0;    // per track
constexpr double kWarmupS = 0.5;   // excluded from the error

struct Errors {
  Vector3d mae = Vector3d::Zero();   // mean |error| per axis
  Vector3d bias = Vector3d::Zero();  // mean signed error per axis
  int frames = 0;
  void add(const Vector3d& e) {
    mae += e.cwiseAbs();
    bias += e;
    ++frames;
  }
  void finish() {
    if (frames) {
      mae /= frames;
      bias /= frames;
    }
  }
};

// An indoor hall (PVC-like floor) and rough water, as in Table I's two columns.
struct Setting {
  const char* name;
  gt::SynthSetup synth;
  ge::ReflectionParams params;
  double z_t_m;  // transmitter height in G (above the camera)
};

Setting indoorSetting() {
  // Observer 1.0 m above a PVC-like floor (1 deg slopes), transmitter 1.2 m above it: at 2 m the
  // reflection is then still inside the image (a lower observer or a nearer transmitter push it
  // below the bottom edge, ~50 deg down for this lens).
  Setting s{"indoor", {}, ge::ReflectionParams::indoor(), 0.2};
  s.synth.z_o_m = 1.0;
  return s;
}

Setting waterSetting() {
  Setting s{"water", {}, ge::ReflectionParams::outdoor(), 1.0};
  s.synth.z_o_m = 3.0;
  s.synth.slope_sigma_rad = 3.0 * kDeg;
  s.synth.centroid_jitter_rad = 0.3 * kDeg;  // waves move the reflection's centroid
  return s;
}

const double kAzimuths[] = {-25 * kDeg, 0.0, 25 * kDeg};

std::vector<gt::SynthFrame> track(const Setting& s, double range_m, double az0, std::uint64_t seed) {
  std::mt19937_64 noise(seed);
  std::vector<gt::SynthFrame> frames;
  for (int k = 0; k < static_cast<int>(kTrackS * kFps); ++k) {
    const double t = k / kFps;
    frames.push_back(gt::synthFrame(model(), s.synth, t, gt::hoverTruth(range_m, az0, s.z_t_m, t), noise));
  }
  return frames;
}

Errors libraryErrors(const Setting& s, double range_m, ge::AlphaRMode mode = ge::AlphaRMode::kMeasured,
                     ge::ObservationSpace obs = ge::ObservationSpace::kInverseDepth) {
  Errors err;
  std::uint64_t seed = 100;
  for (double az : kAzimuths) {
    const auto frames = track(s, range_m, az, ++seed);
    ge::ReflectionParams p = s.params;
    p.alpha_r_mode = mode;
    ge::ParticleFilterParams pf;
    pf.observation = obs;
    ge::ReflectionEstimator est(p, pf, seed);
    for (const auto& f : frames) {
      const auto r = est.update(f.t_s, gt::toMeasurement(model(), f));
      if (f.t_s >= kWarmupS && r.estimate.valid) err.add(r.estimate.position_m - f.truth_m);
    }
  }
  err.finish();
  return err;
}

std::string runBinary(const std::string& args, const std::string& input, std::string* err_text) {
  const auto dir = std::filesystem::temp_directory_path();
  const auto tag = std::to_string(::getpid());
  const auto in_path = dir / ("glint_reflect_in_" + tag + ".csv");
  const auto err_path = dir / ("glint_reflect_err_" + tag + ".txt");
  std::ofstream(in_path) << input;
  const std::string cmd = std::string(GLINT_REFLECT_EXE) + " " + args + " < " + in_path.string() +
                          " 2> " + err_path.string();
  FILE* pipe = ::popen(cmd.c_str(), "r");
  std::string out;
  char buf[4096];
  std::size_t n;
  while (pipe && (n = std::fread(buf, 1, sizeof buf, pipe)) > 0) out.append(buf, n);
  if (pipe) ::pclose(pipe);
  std::stringstream es;
  es << std::ifstream(err_path).rdbuf();
  if (err_text) *err_text = es.str();
  std::filesystem::remove(in_path);
  std::filesystem::remove(err_path);
  return out;
}

const char* kHeader = "t,z_o,roll,pitch,d_row,d_col,r_row,r_col,v_row,v_col,h_row,h_col\n";

}  // namespace

// Library, both settings. Bounds: indoors, paper 000's indoor MAE (Table II: best x 0.94, y 0.60,
// z 0.10-0.20 m over 2-10 m; x 1.47 m at 10 m, its worst): tracks from exact geometry with 0.3 px
// noise must do at least as well. Over water there is no paper figure per range; the bounds grow
// with range like the cones' range band (Delta = 2 z_o / R against the half-widths, see
// reflection.cpp) and stay under Table III's outdoor MAE (x 2.42-5.01, y 1.18-3.29, z 0.70-1.04 m).
TEST(ReflectionAccuracy, VersusRangeLibrary) {
  struct Row {
    Setting s;
    double range_m;
    Vector3d bound;
  };
  const std::vector<Row> rows = {
      {indoorSetting(), 2, {0.94, 0.60, 0.20}},    {indoorSetting(), 5, {0.94, 0.60, 0.20}},
      {indoorSetting(), 10, {1.47, 0.60, 0.20}},
      {waterSetting(), 10, {1.0, 0.4, 0.4}},       {waterSetting(), 20, {2.0, 0.8, 0.8}},
      {waterSetting(), 30, {3.5, 1.2, 1.2}},
  };
  std::printf("\nsetting  range_m  frames  MAE_x   MAE_y   MAE_z   bias_x  bias_y  bias_z | MAE_x: alpha_r^max floor, Cartesian mean (paper)\n");
  for (const auto& row : rows) {
    const Errors e = libraryErrors(row.s, row.range_m);
    const Errors f = libraryErrors(row.s, row.range_m, ge::AlphaRMode::kFloor);
    const Errors c = libraryErrors(row.s, row.range_m, ge::AlphaRMode::kMeasured,
                                   ge::ObservationSpace::kCartesian);
    std::printf("%-7s  %7.0f  %6d  %6.3f  %6.3f  %6.3f  %+6.3f  %+6.3f  %+6.3f | %6.3f  %6.3f\n",
                row.s.name, row.range_m, e.frames, e.mae.x(), e.mae.y(), e.mae.z(), e.bias.x(),
                e.bias.y(), e.bias.z(), f.mae.x(), c.mae.x());
    ASSERT_GT(e.frames, 300) << row.s.name << " " << row.range_m;
    for (int a = 0; a < 3; ++a)
      EXPECT_LE(e.mae[a], row.bound[a]) << row.s.name << " " << row.range_m << " m, axis " << a;
  }
}

// glint-reflect end to end on the CSV contract: the same tracks as pixels through the binary
// (its parameters: Table I's outdoor preset), indoors 2-10 m and over rough water 10-30 m (with
// the observer 3 m up, nearer than ~7 m the reflection falls below the image's bottom edge).
TEST(ReflectionAccuracy, VersusRangeThroughGlintReflect) {
  struct Row {
    Setting s;
    double range_m;
    Vector3d bound;
  };
  const std::vector<Row> rows = {
      {indoorSetting(), 2, {0.94, 0.60, 0.20}}, {indoorSetting(), 5, {0.94, 0.60, 0.20}},
      {indoorSetting(), 10, {1.47, 0.60, 0.20}},
      {waterSetting(), 10, {1.0, 0.4, 0.4}},     {waterSetting(), 20, {2.0, 0.8, 0.8}},
      {waterSetting(), 30, {3.5, 1.2, 1.2}},
  };
  std::printf("\nglint-reflect: setting  range_m  frames  MAE_x   MAE_y   MAE_z\n");
  for (const auto& row : rows) {
    Errors e;
    for (double az : kAzimuths) {
      const auto frames = track(row.s, row.range_m, az, 7);
      std::string in = kHeader;
      for (const auto& f : frames) in += gt::toCsvRow(f);
      std::string err;
      const std::string out = runBinary(gt::defaultCalib() + " --seed 3", in, &err);
      EXPECT_TRUE(err.empty()) << err;
      std::istringstream os(out);
      std::string line;
      std::getline(os, line);
      ASSERT_EQ(line, "t,x,y,z");
      std::size_t i = 0;
      while (std::getline(os, line)) {
        ASSERT_LT(i, frames.size());
        const auto fl = ge::splitCsvLine(line);
        ASSERT_EQ(fl.size(), 4u) << line;
        const auto& f = frames[i++];
        if (f.t_s < kWarmupS) continue;
        ASSERT_FALSE(fl[1].empty()) << line;
        const Vector3d p(*ge::parseNumber(fl[1]), *ge::parseNumber(fl[2]), *ge::parseNumber(fl[3]));
        e.add(p - f.truth_m);
      }
      EXPECT_EQ(i, frames.size());
    }
    e.finish();
    std::printf("glint-reflect: %-7s  %7.0f  %6d  %6.3f  %6.3f  %6.3f\n", row.s.name, row.range_m,
                e.frames, e.mae.x(), e.mae.y(), e.mae.z());
    for (int a = 0; a < 3; ++a)
      EXPECT_LE(e.mae[a], row.bound[a]) << row.s.name << " " << row.range_m << " m, axis " << a;
  }
}

// Marker baseline (two LEDs 0.35 m apart on the arms, broadside, centroids with the same 0.3 px
// noise; blobs closer than 2 px merge into one and give a bearing only) against the reflection
// estimator over water at long range: per frame, as the paper compares them (Table III).
TEST(ReflectionAccuracy, MarkerBaselineVersusReflectionAtLongRange) {
  const Setting s = waterSetting();
  std::printf("\nrange_m  refl_MAE_x  refl_MAE_y  base_MAE_x  base_MAE_y  base_with_position\n");
  for (double range : {10.0, 20.0, 30.0}) {
    const Errors refl = libraryErrors(s, range);
    Errors base;
    int tried = 0;
    std::mt19937_64 noise(77);
    std::normal_distribution<double> g(0.0, s.synth.pixel_sigma_px);
    for (double az : kAzimuths) {
      for (int k = static_cast<int>(kWarmupS * kFps); k < static_cast<int>(kTrackS * kFps); ++k) {
        const double t = k / kFps;
        const Vector3d c = gt::hoverTruth(range, az, s.z_t_m, t);
        const Vector3d side = Vector3d::UnitZ().cross(c).normalized() * 0.175;
        Eigen::Vector2d px[2];
        for (int j = 0; j < 2; ++j)
          px[j] = gv::gravityToPixel(model(), c + (j ? -side : side), 0, 0) +
                  Eigen::Vector2d(g(noise), g(noise));
        ++tried;
        std::vector<Vector3d> b;
        if ((px[0] - px[1]).norm() < 2.0) {
          b.push_back(gv::pixelToGravity(model(), 0.5 * (px[0].x() + px[1].x()),
                                         0.5 * (px[0].y() + px[1].y()), 0, 0));
        } else {
          for (const auto& q : px) b.push_back(gv::pixelToGravity(model(), q.x(), q.y(), 0, 0));
        }
        const auto e = ge::estimateFromMarkers(b);
        if (e.has_position) base.add(e.position_m - c);
      }
    }
    base.finish();
    std::printf("%7.0f  %10.3f  %10.3f  %10.3f  %10.3f  %5.1f %%\n", range, refl.mae.x(), refl.mae.y(),
                base.mae.x(), base.mae.y(), 100.0 * base.frames / tried);
    if (range >= 20.0) {
      // At long range 1 px of marker spacing is a large part of the range; the reflection's
      // cones are far apart in the image. The reflection must win along x (the optical axis).
      EXPECT_LT(refl.mae.x(), base.mae.x()) << range;
    }
  }
}

// Bad rows: named on stderr, the run continues; no-reflection rows and the header contract.
TEST(GlintReflect, BadRowsNamedRunContinues) {
  const Setting s = indoorSetting();
  const auto frames = track(s, 5.0, 0.0, 1);
  std::string in = kHeader;
  in += gt::toCsvRow(frames[0]);
  in += "0.02,1.25,0,0,240,300,,,,,,\n";  // no reflection: a frame, predict + direct bearing
  in += "0.03,1.25,0,0,nan,300,,,,,,\n";  // line 4: NaN
  in += "0.04,1.25,0,0,abc,300,,,,,,\n";  // line 5: not a number
  in += "0.05,1.25,0,0,240,300,260,300,,,,\n";  // line 6: extents half given... (r only is OK)
  in += "0.06,1.25,0,0,240,300,260,300,270,,275,305\n";  // line 7: incomplete
  in += "0.01,1.25,0,0,240,300,,,,,,\n";  // line 8: time went backwards
  in += gt::toCsvRow(frames[10]);
  std::string err;
  const std::string out = runBinary(gt::defaultCalib(), in, &err);
  std::istringstream os(out);
  std::vector<std::string> lines;
  for (std::string l; std::getline(os, l);) lines.push_back(l);
  ASSERT_EQ(lines.size(), 5u) << out << err;  // header + frames 0, 0.02, 0.05, last
  EXPECT_EQ(lines[0], "t,x,y,z");
  EXPECT_EQ(ge::splitCsvLine(lines[2]).size(), 4u);
  EXPECT_NE(err.find("line 4"), std::string::npos) << err;
  EXPECT_NE(err.find("line 5"), std::string::npos) << err;
  EXPECT_NE(err.find("line 7"), std::string::npos) << err;
  EXPECT_NE(err.find("line 8"), std::string::npos) << err;
  EXPECT_EQ(err.find("line 6"), std::string::npos) << err;
  EXPECT_NE(err.find("time went backwards"), std::string::npos) << err;
  // Before any reflection the estimate is empty.
  const std::string only_direct = std::string(kHeader) + "0,1.25,0,0,240,300,,,,,,\n";
  const std::string out2 = runBinary(gt::defaultCalib(), only_direct, nullptr);
  EXPECT_EQ(out2, "t,x,y,z\n0.000000,,,\n");
  // Deterministic under --seed; --samples accepted.
  const std::string a = runBinary(gt::defaultCalib() + " --seed 5 --samples 500", in, nullptr);
  const std::string b = runBinary(gt::defaultCalib() + " --seed 5 --samples 500", in, nullptr);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, runBinary(gt::defaultCalib() + " --seed 6 --samples 500", in, nullptr));
  // A missing calibration: exit with a message, no output rows.
  std::string err3;
  EXPECT_EQ(runBinary("/nonexistent/calib.txt", in, &err3), "");
  EXPECT_FALSE(err3.empty());
}

// The other real calibrations, when the shared data set is there: the same indoor track at 5 m.
TEST(ReflectionAccuracy, OtherRealCalibrations) {
  const auto dir = gt::sharedDir() / "data" / "ocamcalib";
  GLINT_SKIP_WITHOUT_SHARED(dir);
  int n = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".txt") continue;
    const auto cam = gv::OcamModel::fromFile(entry.path().string());
    gt::SynthSetup s;
    std::mt19937_64 noise(4);
    ge::ReflectionEstimator est(ge::ReflectionParams::indoor(), {}, 4);
    Errors e;
    for (int k = 0; k < 120; ++k) {
      const double t = k / kFps;
      const Vector3d truth = gt::hoverTruth(5.0, 0.2, 0.25, t);
      const auto f = gt::synthFrame(cam, s, t, truth, noise);
      const auto r = est.update(t, gt::toMeasurement(cam, f));
      if (t >= kWarmupS && r.estimate.valid) e.add(r.estimate.position_m - truth);
    }
    e.finish();
    ++n;
    EXPECT_GT(e.frames, 80) << entry.path();
    EXPECT_LT(e.mae.x(), 0.94) << entry.path();
    EXPECT_LT(e.mae.y(), 0.60) << entry.path();
    EXPECT_LT(e.mae.z(), 0.20) << entry.path();
  }
  EXPECT_GE(n, 1);
}

// One frame with a far-future time once froze glint-reflect for the rest of the input (every
// later frame "time went backwards"): refused alone, the output is the clean run's minus nothing.
TEST(ReflectionAccuracy, GlintReflectSurvivesOneFarFutureTime) {
  const auto frames = track(indoorSetting(), 5, kAzimuths[0], 7);
  std::string clean_in = kHeader, poisoned_in = kHeader;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    clean_in += gt::toCsvRow(frames[k]);
    poisoned_in += gt::toCsvRow(frames[k]);
    if (k == frames.size() / 3) {
      auto wild = frames[k];
      wild.t_s = 1e9;
      poisoned_in += gt::toCsvRow(wild);
    }
  }
  std::string clean_err, poisoned_err;
  const std::string clean = runBinary(gt::defaultCalib() + " --seed 3", clean_in, &clean_err);
  const std::string poisoned = runBinary(gt::defaultCalib() + " --seed 3", poisoned_in, &poisoned_err);
  EXPECT_EQ(poisoned, clean);  // the wild frame printed nothing, every later frame as without it
  EXPECT_NE(poisoned_err.find("jumped ahead"), std::string::npos) << poisoned_err;
  EXPECT_EQ(poisoned_err.find("backwards"), std::string::npos) << poisoned_err;
}

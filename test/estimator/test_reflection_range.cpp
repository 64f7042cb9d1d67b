// The reflection estimator at range, through glint-reflect (pixels in, positions out), against the
// simplest alternative on the same frames: the two-ray triangulation of the direct ray and the
// mirrored reflection ray, low-pass filtered.
//
// The geometry each test states:
//  - the camera: the BlueFOX UV fisheye's OCamCalib calibration of test/data/ocamcalib, level
//    (roll = pitch = 0), at the origin of G (x forward, y left, z up);
//  - the surface z = -z_o; the transmitter flies a slow path (range, sideways sway, height);
//  - the surface slope under the specular point wanders: two slope components (along and across
//    the line of sight), each a sum of three sinusoids (periods 1.7-6.1 s) with random phases and
//    the stated RMS; a facet tilted by s turns the reflected ray by 2 s, which moves the
//    reflection's centroid in elevation by 2 s H_t / (H_t + z_o) (synth.hpp) and in azimuth by
//    2 s sin(depression);
//  - the reflection's spread: facets up to 2 sigma of the ripple slope light the spot (synth.hpp),
//    the farthest lit pixels rounded to whole pixels;
//  - pixel noise 0.3 px (1 sigma) on the direct and the reflection centroids; 60 Hz frames.
// The figures: mean over the frames after a 2 s warm-up of |x error| / true range (water,
// 30-36 m) and the x MAE (indoor, 6-10 m). x is G's x: the optical axis, the depth axis of
// paper 000's Table III.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <unistd.h>

#include "calib_path.hpp"
#include "estimator/csv_io.hpp"
#include "estimator/reflection_depth.hpp"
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

constexpr double kFps = 60.0;
constexpr double kWarmupS = 2.0;
constexpr double kPixelSigmaPx = 0.3;

struct Geometry {
  const char* name;
  double z_o_m;             // camera height above the surface
  double r0_m, r1_m;        // range at the start and at the end of the path
  double height_t_m;        // transmitter height above the surface
  double sway_m;            // sideways sway amplitude
  double duration_s;
  double wander_rms_rad;    // RMS of each wandering slope component
  double ripple_sigma_rad;  // slope std of the ripples that spread the spot
};

// Calm water: the transmitter 2.5 m above the water, 30 -> 36 m out, swaying 1 m sideways.
Geometry water() { return {"water", 1.5, 30.0, 36.0, 2.5, 1.0, 20.0, 0.004, 0.004}; }
// Indoors over a PVC-like floor: 6 -> 10 m, 1 m above the floor, the floor's unevenness as a
// wandering slope.
Geometry indoor() { return {"indoor", 1.25, 6.0, 10.0, 1.0, 0.5, 16.0, 0.003, 0.005}; }

// The transmitter in G at t: range from r0 to r1 and back (a triangle), sideways sway, small bob.
Vector3d truthAt(const Geometry& g, double t_s) {
  const double half = 0.5 * g.duration_s;
  const double u = t_s < half ? t_s / half : (g.duration_s - t_s) / half;
  const double range = g.r0_m + (g.r1_m - g.r0_m) * u;
  const double y = g.sway_m * std::sin(2.0 * M_PI * t_s / 9.0);
  const double z = g.height_t_m - g.z_o_m + 0.1 * std::sin(2.0 * M_PI * t_s / 5.0);
  return Vector3d(std::sqrt(std::max(range * range - y * y, 1.0)), y, z);
}

// A slope component: three sinusoids, RMS rms_rad.
struct Wander {
  double phase[3];
  double at(double t_s, double rms_rad) const {
    static const double kPeriods[3] = {1.7, 3.3, 6.1};
    double s = 0;
    for (int k = 0; k < 3; ++k) s += std::sin(2.0 * M_PI * t_s / kPeriods[k] + phase[k]);
    return rms_rad * s * std::sqrt(2.0 / 3.0);  // each sinusoid has RMS 1/sqrt(2)
  }
};

std::vector<gt::SynthFrame> makeTrack(const Geometry& g, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 2.0 * M_PI);
  std::normal_distribution<double> n01(0.0, 1.0);
  const Wander along{{u(rng), u(rng), u(rng)}}, across{{u(rng), u(rng), u(rng)}};
  std::vector<gt::SynthFrame> frames;
  for (int k = 0; k < static_cast<int>(g.duration_s * kFps); ++k) {
    gt::SynthFrame f;
    f.t_s = k / kFps;
    f.truth_m = truthAt(g, f.t_s);
    f.z_o_m = g.z_o_m;
    f.d_px = gv::gravityToPixel(model(), f.truth_m, 0, 0) + kPixelSigmaPx * Eigen::Vector2d(n01(rng), n01(rng));
    const Vector3d mirrored(f.truth_m.x(), f.truth_m.y(), -2.0 * g.z_o_m - f.truth_m.z());
    double az = std::atan2(mirrored.y(), mirrored.x());
    double el = std::atan2(mirrored.z(), std::hypot(mirrored.x(), mirrored.y()));
    const double h_t = g.height_t_m;
    el += 2.0 * along.at(f.t_s, g.wander_rms_rad) * h_t / (h_t + g.z_o_m);
    az += 2.0 * across.at(f.t_s, g.wander_rms_rad) * std::sin(-el) / std::cos(el);
    f.r_px = gv::gravityToPixel(model(), gt::fromAzEl(az, el), 0, 0) +
             kPixelSigmaPx * Eigen::Vector2d(n01(rng), n01(rng));
    const double band = 2.0 * 2.0 * g.ripple_sigma_rad * h_t / (h_t + g.z_o_m);
    const Eigen::Vector2d v = gv::gravityToPixel(model(), gt::fromAzEl(az, el - band), 0, 0);
    const Eigen::Vector2d h = gv::gravityToPixel(model(), gt::fromAzEl(az + band * std::sin(-el) / std::cos(el), el), 0, 0);
    f.v_px = Eigen::Vector2d(std::round(v.x()), std::round(v.y()));
    f.h_px = Eigen::Vector2d(std::round(h.x()), std::round(h.y()));
    f.has_reflection = gt::insideImage(model(), f.r_px) && gt::insideImage(model(), f.v_px) &&
                       gt::insideImage(model(), f.h_px);
    frames.push_back(f);
  }
  return frames;
}

// glint-reflect on the frames: one position (or nullopt: not yet) per frame.
std::vector<std::optional<Vector3d>> throughGlintReflect(const std::vector<gt::SynthFrame>& frames) {
  const auto dir = std::filesystem::temp_directory_path();
  const auto tag = std::to_string(::getpid());
  const auto in_path = dir / ("glint_reflect_range_" + tag + ".csv");
  {
    std::ofstream in(in_path);
    in << "t,z_o,roll,pitch,d_row,d_col,r_row,r_col,v_row,v_col,h_row,h_col\n";
    for (const auto& f : frames) in << gt::toCsvRow(f);
  }
  const std::string cmd = std::string(GLINT_REFLECT_EXE) + " " + gt::defaultCalib() + " --seed 3 < " + in_path.string();
  FILE* pipe = ::popen(cmd.c_str(), "r");
  std::string out;
  char buf[4096];
  std::size_t n;
  while (pipe && (n = std::fread(buf, 1, sizeof buf, pipe)) > 0) out.append(buf, n);
  const int rc = pipe ? ::pclose(pipe) : -1;
  std::filesystem::remove(in_path);
  EXPECT_EQ(rc, 0) << "glint-reflect refused rows";
  std::vector<std::optional<Vector3d>> est;
  std::istringstream os(out);
  std::string line;
  std::getline(os, line);
  EXPECT_EQ(line, "t,x,y,z");
  while (std::getline(os, line)) {
    const auto fl = ge::splitCsvLine(line);
    if (fl.size() != 4 || fl[1].empty()) {
      est.emplace_back();
      continue;
    }
    est.emplace_back(Vector3d(*ge::parseNumber(fl[1]), *ge::parseNumber(fl[2]), *ge::parseNumber(fl[3])));
  }
  return est;
}

// The baseline: the midpoint of the shortest segment between the direct ray (from the camera
// along b_d) and the mirrored reflection ray (from the camera's mirror image a = (0, 0, -2 z_o)
// along b_r mirrored in the surface), then a first-order low-pass with time constant tau_s.
std::vector<std::optional<Vector3d>> triangulateLowPass(const std::vector<gt::SynthFrame>& frames, double tau_s) {
  std::vector<std::optional<Vector3d>> out;
  std::optional<Vector3d> state;
  double t_last = 0;
  for (const auto& f : frames) {
    const ge::ReflectionMeasurement m = gt::toMeasurement(model(), f);
    if (m.has_reflection) {
      const Vector3d d = m.direct.normalized();
      const Vector3d r = m.reflection.normalized();
      const Vector3d e(r.x(), r.y(), -r.z());  // the mirrored ray's direction
      const Vector3d a(0, 0, -2.0 * f.z_o_m);
      // Closest points c + s d and a + q e: minimise |s d - a - q e|^2.
      const double dd = d.dot(d), de = d.dot(e), ee = e.dot(e), da = d.dot(a), ea = e.dot(a);
      const double den = dd * ee - de * de;
      if (den > 1e-12) {
        const double s = (da * ee - de * ea) / den, q = (de * da - dd * ea) / den;
        if (s > 0 && q > 0) {
          const Vector3d p = 0.5 * (s * d + a + q * e);
          if (!state) {
            state = p;
          } else {
            const double dt = f.t_s - t_last;
            *state += (dt / (tau_s + dt)) * (p - *state);
          }
          t_last = f.t_s;
        }
      }
    }
    out.push_back(state);
  }
  return out;
}

struct Score {
  double x_rel = 0;  // mean |x error| / range
  double x_mae_m = 0;
  Vector3d mae_m = Vector3d::Zero();
  int frames = 0;
};

Score score(const std::vector<gt::SynthFrame>& frames, const std::vector<std::optional<Vector3d>>& est) {
  Score s;
  EXPECT_EQ(est.size(), frames.size());
  for (std::size_t k = 0; k < std::min(est.size(), frames.size()); ++k) {
    if (frames[k].t_s < kWarmupS) continue;
    EXPECT_TRUE(est[k].has_value()) << "no estimate at t = " << frames[k].t_s;
    if (!est[k]) continue;
    const Vector3d e = *est[k] - frames[k].truth_m;
    s.x_rel += std::abs(e.x()) / frames[k].truth_m.norm();
    s.mae_m += e.cwiseAbs();
    ++s.frames;
  }
  if (s.frames > 0) {
    s.x_rel /= s.frames;
    s.mae_m /= s.frames;
  }
  s.x_mae_m = s.mae_m.x();
  return s;
}

struct Comparison {
  Score reflect, best_baseline;
  double best_tau_s = 0;
};

// glint-reflect and the baseline (its best time constant of 0.25-2 s, per track) on seeds' tracks.
Comparison compare(const Geometry& g, std::uint64_t seed) {
  const auto frames = makeTrack(g, seed);
  Comparison c;
  c.reflect = score(frames, throughGlintReflect(frames));
  bool first = true;
  for (double tau : {0.25, 0.5, 1.0, 2.0}) {
    const Score b = score(frames, triangulateLowPass(frames, tau));
    if (first || b.x_mae_m < c.best_baseline.x_mae_m) {
      c.best_baseline = b;
      c.best_tau_s = tau;
      first = false;
    }
  }
  std::printf("%-6s seed %2llu: glint-reflect x %5.2f %% of range, MAE %.3f/%.3f/%.3f m | triangulation+low-pass "
              "(tau %.2f s) x %5.2f %%, MAE %.3f/%.3f/%.3f m  (%d frames)\n",
              g.name, static_cast<unsigned long long>(seed), 100 * c.reflect.x_rel, c.reflect.mae_m.x(),
              c.reflect.mae_m.y(), c.reflect.mae_m.z(), c.best_tau_s, 100 * c.best_baseline.x_rel,
              c.best_baseline.mae_m.x(), c.best_baseline.mae_m.y(), c.best_baseline.mae_m.z(), c.reflect.frames);
  return c;
}

}  // namespace

// Calm water, 30-36 m: x error <= 8 % of the range, and no worse than the baseline at its best
// time constant along x (parity) while better laterally (y). The baseline wins nothing along x
// from the triangulation itself (4.9 % of the range frame by frame, the cones' intersection 4.2 %)
// but from its 1 s low-pass, paid for with 0.36 m of lateral lag; the filter's depth smoothing
// (estimator/reflection_depth.hpp) gets there without the lag: 2.2-2.7 % against 2.3-2.8 %.
TEST(ReflectionAtRange, WaterBeyond30mThroughGlintReflect) {
  const Geometry g = water();
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const Comparison c = compare(g, seed);
    ASSERT_GT(c.reflect.frames, 900);
    EXPECT_LE(c.reflect.x_rel, 0.08) << "seed " << seed;
    EXPECT_LE(c.reflect.mae_m.y(), c.best_baseline.mae_m.y()) << "seed " << seed;
    EXPECT_LE(c.reflect.x_mae_m, c.best_baseline.x_mae_m) << "seed " << seed;
  }
}

// Indoors, 6-10 m: x MAE <= 0.3 m, and no worse than the baseline at its best.
TEST(ReflectionAtRange, Indoor6To10mThroughGlintReflect) {
  const Geometry g = indoor();
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const Comparison c = compare(g, seed);
    ASSERT_GT(c.reflect.frames, 700);
    EXPECT_LE(c.reflect.x_mae_m, 0.3) << "seed " << seed;
    EXPECT_LE(c.reflect.x_mae_m, c.best_baseline.x_mae_m) << "seed " << seed;
  }
}

// The depth filter alone (estimator/reflection_depth.hpp), camera 1.5 m over the surface, 60 Hz:
// 8 m out (depth noise R^2 / (2 z_o) * 0.007 rad = 0.15 m, below the 0.6 m the cloud averages) the
// range passes through bit for bit; 33 m out (2.5 m) white noise of 1.5 m on a target closing at
// 0.6 m/s is cut at least three times; the mean error stays within 0.5 m (the noise variance is
// taken at the measured range, so short measurements weigh more: about -0.4 m here, 1.2 % of
// the range; a variance at the predicted range or a filter on 1/R was unbiased on this white
// noise but lost 0.04-0.15 m of x MAE on the range test's slope-driven tracks); bad input is
// passed back, and the filter starts over on it.
TEST(ReflectionDepth, PassesThroughNearSmoothsFarRefusesBadInput) {
  ge::DepthSmoother near;
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n01(0.0, 1.0);
  for (int k = 0; k < 600; ++k) {
    const double r = 8.0 + 0.1 * n01(rng);
    ASSERT_EQ(near.update(k / kFps, r, 0.0, 1.5), r) << "frame " << k;
  }
  ge::DepthSmoother far;
  double raw = 0, out = 0, bias = 0;
  int n = 0;
  for (int k = 0; k < 1200; ++k) {
    const double t = k / kFps, truth = 36.0 - 0.6 * t;
    const double z = truth + 1.5 * n01(rng);
    const double f = far.update(t, z, -0.6, 1.5);
    if (t < 5.0) continue;
    raw += std::abs(z - truth);
    out += std::abs(f - truth);
    bias += f - truth;
    ++n;
  }
  EXPECT_LT(out / n, raw / n / 3.0);
  EXPECT_LT(std::abs(bias / n), 0.5);
  EXPECT_TRUE(far.initialized());
  EXPECT_TRUE(std::isnan(far.update(21.0, NAN, 0.0, 1.5)));
  EXPECT_FALSE(far.initialized());
  EXPECT_EQ(far.update(21.1, 30.0, 0.0, -1.0), 30.0);  // no camera height: passed through
  EXPECT_EQ(far.update(21.2, 30.0, 0.0, 1.5), 30.0);   // starts over from the measurement
}

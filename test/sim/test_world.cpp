// The world: determinism, the ranging schedule, noise statistics against truth, the own-frame
// rotation of odometry and commands, the velocity loop, stale commands and takeoff.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <string>
#include <vector>

#include "sim/world.hpp"

namespace glint::sim {
namespace {

const std::string kScenarioDir = std::string(GLINT_SOURCE_DIR) + "/config/scenarios/";
constexpr double kDt = 0.002;

Eigen::Vector3d rotZ(double yaw, const Eigen::Vector3d& v) {
  return {std::cos(yaw) * v.x() - std::sin(yaw) * v.y(), std::sin(yaw) * v.x() + std::cos(yaw) * v.y(),
          v.z()};
}
double wrap(double a) { return std::atan2(std::sin(a), std::cos(a)); }

Scenario converge() { return loadScenario(kScenarioDir + "formation-converge.yaml"); }

Scenario quiet() {  // the experiment-1 layout with every noise, drift and gust off
  Scenario s = converge();
  s.noise = NoiseParams::none();
  return s;
}

double meanOf(const std::vector<double>& v) { return std::accumulate(v.begin(), v.end(), 0.0) / v.size(); }
double stdOf(const std::vector<double>& v) {
  const double m = meanOf(v);
  double acc = 0.0;
  for (double x : v) acc += (x - m) * (x - m);
  return std::sqrt(acc / (v.size() - 1));
}

TEST(SimWorld, DeterministicUnderSeed) {
  auto run = [](uint64_t seed) {
    Scenario s = converge();
    s.seed = seed;
    World w(s);
    std::vector<StepEvents> all;
    for (int k = 0; k < 2500; ++k) {  // 5 s
      if (k % 50 == 0) {
        for (int i = 1; i < 5; ++i) w.setVelocityCommand(i, Eigen::Vector3d(0.1 * i, -0.05, 0.02), w.utime());
      }
      all.push_back(w.step(kDt));
    }
    return all;
  };
  const auto a = run(42), b = run(42), c = run(43);
  ASSERT_EQ(a.size(), b.size());
  std::size_t ranges = 0, odom = 0, truth = 0;
  bool differs = false;
  for (std::size_t k = 0; k < a.size(); ++k) {
    ASSERT_EQ(a[k].ranges.size(), b[k].ranges.size());
    ASSERT_EQ(a[k].odometry.size(), b[k].odometry.size());
    ASSERT_EQ(a[k].truth.size(), b[k].truth.size());
    for (std::size_t j = 0; j < a[k].ranges.size(); ++j) {
      const auto &x = a[k].ranges[j], &y = b[k].ranges[j];
      ASSERT_EQ(x.utime, y.utime);
      ASSERT_EQ(x.id_a, y.id_a);
      ASSERT_EQ(x.id_b, y.id_b);
      ASSERT_EQ(x.range_m, y.range_m);  // bit-identical
      if (j < c[k].ranges.size() && x.range_m != c[k].ranges[j].range_m) differs = true;
    }
    for (std::size_t j = 0; j < a[k].odometry.size(); ++j) {
      const auto &x = a[k].odometry[j], &y = b[k].odometry[j];
      ASSERT_EQ(x.utime, y.utime);
      ASSERT_EQ(x.id, y.id);
      ASSERT_EQ(x.vel_mps, y.vel_mps);
      ASSERT_EQ(x.height_m, y.height_m);
      ASSERT_EQ(x.roll_rad, y.roll_rad);
      ASSERT_EQ(x.pitch_rad, y.pitch_rad);
      ASSERT_EQ(x.yaw_rad, y.yaw_rad);
      ASSERT_EQ(x.yaw_rate_radps, y.yaw_rate_radps);
    }
    for (std::size_t j = 0; j < a[k].truth.size(); ++j) {
      for (int i = 0; i < 5; ++i) {
        ASSERT_EQ(a[k].truth[j].agents[i].position_m, b[k].truth[j].agents[i].position_m);
        ASSERT_EQ(a[k].truth[j].agents[i].frame_yaw_offset_rad, b[k].truth[j].agents[i].frame_yaw_offset_rad);
      }
    }
    ranges += a[k].ranges.size();
    odom += a[k].odometry.size();
    truth += a[k].truth.size();
  }
  EXPECT_TRUE(differs) << "another seed gave the same ranges";
  EXPECT_EQ(ranges, 1250u);   // 250 Hz
  EXPECT_EQ(odom, 5u * 250u - 4u);  // 50 Hz each, staggered: 4 fall just after 5 s
  EXPECT_EQ(truth, 250u);     // 50 Hz
}

TEST(SimRanging, RateAndRoundRobin) {
  for (int n : {5, 20}) {
    Scenario s = n == 5 ? converge() : resizeScenario(converge(), n);
    if (n == 20) s.ranging.policy = "round-robin";  // auto would plan 190 pairs by priority
    World w(s);
    const auto& pairs = w.rangingPairs();
    ASSERT_EQ(pairs.size(), static_cast<std::size_t>(n * (n - 1) / 2));
    // The paper's order: 0 with 1..N-1, then 1 with 2..N-1, and so on.
    std::size_t k = 0;
    for (int i = 0; i < n; ++i) {
      for (int j = i + 1; j < n; ++j, ++k) {
        EXPECT_EQ(pairs[k].first, i);
        EXPECT_EQ(pairs[k].second, j);
      }
    }
    std::vector<RangeEvent> ranges;
    for (int step = 0; step < 5000; ++step) {  // 10 s
      const StepEvents e = w.step(kDt);
      ranges.insert(ranges.end(), e.ranges.begin(), e.ranges.end());
    }
    EXPECT_EQ(ranges.size(), 2500u) << n << " agents";  // 250 Hz in total
    for (std::size_t m = 0; m < ranges.size(); ++m) {
      EXPECT_EQ(ranges[m].id_a, pairs[m % pairs.size()].first);
      EXPECT_EQ(ranges[m].id_b, pairs[m % pairs.size()].second);
      if (m > 0) {
        EXPECT_EQ(ranges[m].utime - ranges[m - 1].utime, 4000);
      }
    }
  }
}

TEST(SimRanging, NoiseStatisticsAgainstTruth) {
  Scenario s = converge();
  World w(s);
  std::vector<double> inlier_err, outlier_err;
  for (int step = 0; step < 30000; ++step) {  // 60 s, 15000 ranges; events fall on step ends
    const StepEvents e = w.step(kDt);
    for (const auto& r : e.ranges) {
      ASSERT_EQ(r.utime, w.utime());
      const double truth_m = (w.truth(r.id_a).position_m - w.truth(r.id_b).position_m).norm();
      const double err = r.range_m - truth_m;
      (err > 0.45 ? outlier_err : inlier_err).push_back(err);
    }
  }
  const double total = static_cast<double>(inlier_err.size() + outlier_err.size());
  ASSERT_EQ(total, 15000.0);
  const double outlier_fraction = outlier_err.size() / total;
  EXPECT_NEAR(outlier_fraction, s.noise.range_outlier_prob, 0.006);
  EXPECT_NEAR(meanOf(inlier_err), s.noise.range_bias_m, 0.012);
  EXPECT_NEAR(stdOf(inlier_err), s.noise.range_sigma_m, 0.008);
  // Outliers are positive, +0.5..+3 m on top of the usual error.
  EXPECT_NEAR(meanOf(outlier_err), 0.5 * (0.5 + 3.0) + s.noise.range_bias_m, 0.2);
  for (double e : outlier_err) EXPECT_LT(e, 3.0 + 0.5);
  RecordProperty("range_std_m", std::to_string(stdOf(inlier_err)));
  RecordProperty("outlier_fraction", std::to_string(outlier_fraction));
}

TEST(SimOdometry, OwnFrameRotationIsConsistent) {
  // Noise off but the heading drift on: the command and the odometry live in the drifting own
  // frame, the truth in the world; all must agree through frame_yaw_offset_rad.
  Scenario s = quiet();
  s.noise.heading_drift_max_rad = 3.0 * M_PI / 180.0;
  s.duration_s = 20.0;
  World w(s);
  const Eigen::Vector3d cmd_own(0.2, -0.1, 0.05);
  std::vector<double> offset0(5), yaw0(5);
  for (int i = 0; i < 5; ++i) offset0[i] = w.truth(i).frame_yaw_offset_rad;
  int checked = 0;
  for (int step = 0; step < 10000; ++step) {  // 20 s
    if (step % 25 == 0) {
      for (int i = 0; i < 5; ++i) w.setVelocityCommand(i, cmd_own, w.utime());
    }
    const StepEvents e = w.step(kDt);
    if (w.timeSinceStart_s() < 4.0) continue;  // let the lag settle (10 tau)
    for (const auto& o : e.odometry) {
      const AgentTruth t = w.truth(o.id);
      EXPECT_LT((o.vel_mps - cmd_own).norm(), 1e-3);
      EXPECT_LT((rotZ(-t.frame_yaw_offset_rad, t.vel_mps) - o.vel_mps).norm(), 1e-9);
      EXPECT_LT((t.vel_mps - rotZ(t.frame_yaw_offset_rad, cmd_own)).norm(), 1e-3);
      EXPECT_NEAR(wrap(o.yaw_rad - (t.yaw_rad - t.frame_yaw_offset_rad)), 0.0, 1e-9);
      EXPECT_NEAR(o.height_m, t.position_m.z(), 1e-12);
      ++checked;
    }
  }
  EXPECT_GE(checked, 5 * 50 * 16);  // 16 s of samples from all five
  // The drift: bounded by 3 degrees over the run, present, and what the gyro reports.
  double largest = 0.0;
  for (int i = 0; i < 5; ++i) {
    const double drift = wrap(w.truth(i).frame_yaw_offset_rad - offset0[i]);
    EXPECT_LE(std::abs(drift), 3.0 * M_PI / 180.0 + 1e-9);
    largest = std::max(largest, std::abs(drift));
  }
  EXPECT_GT(largest, 0.2 * M_PI / 180.0);
}

TEST(SimOdometry, NoiseBiasAndHeightStatistics) {
  Scenario s = resizeScenario(converge(), 20);
  s.duration_s = 60.0;
  World w(s);
  std::vector<std::vector<Eigen::Vector3d>> err(20);  // odometry minus truth, own frame
  std::vector<double> height_err, yaw_rate_minus_bias;
  for (int step = 0; step < 30000; ++step) {  // 60 s of hover: the aircraft only wobble in gusts
    const StepEvents e = w.step(kDt);
    for (const auto& o : e.odometry) {
      const AgentTruth t = w.truth(o.id);
      err[o.id].push_back(o.vel_mps - rotZ(-t.frame_yaw_offset_rad, t.vel_mps));
      height_err.push_back(o.height_m - t.position_m.z());
    }
  }
  // White part: consecutive differences remove the slow bias, std / sqrt(2) = sigma.
  std::vector<double> diffs;
  double integrated_norm_sum = 0.0;
  for (const auto& e : err) {
    ASSERT_GE(e.size(), 2999u);  // 50 Hz, staggered within the period
    Eigen::Vector3d integral = Eigen::Vector3d::Zero();
    for (std::size_t k = 0; k < e.size(); ++k) {
      integral += e[k] * 0.02;
      if (k > 0) {
        for (int a = 0; a < 3; ++a) diffs.push_back((e[k][a] - e[k - 1][a]) / std::sqrt(2.0));
      }
    }
    integrated_norm_sum += integral.head<2>().norm();
  }
  EXPECT_NEAR(stdOf(diffs), s.noise.odom_vel_sigma_mps, 0.002);
  // The slow bias: integrated over a minute it amounts to ~0.5 m (paper Sec. IV-C).
  const double integrated_mean_m = integrated_norm_sum / 20.0;
  EXPECT_GT(integrated_mean_m, 0.2);
  EXPECT_LT(integrated_mean_m, 1.0);
  EXPECT_NEAR(stdOf(height_err), s.noise.height_sigma_m, 0.001);
  EXPECT_NEAR(meanOf(height_err), 0.0, 0.001);
  RecordProperty("integrated_odometry_error_60s_m", std::to_string(integrated_mean_m));
}

TEST(SimDynamics, FirstOrderLagResponse) {
  World w(quiet());
  const double tau = w.scenario().dynamics.tau_s;
  const Eigen::Vector3d cmd(0.2, 0.0, 0.1);
  const double offset = w.truth(1).frame_yaw_offset_rad;
  const int steps_tau = static_cast<int>(std::lround(tau / kDt));
  for (int step = 1; step <= 5 * steps_tau; ++step) {
    w.setVelocityCommand(1, cmd, w.utime());
    w.step(kDt);
    const Eigen::Vector3d v_own = rotZ(-offset, w.truth(1).vel_mps);
    const double expected = 1.0 - std::exp(-step * kDt / tau);
    EXPECT_NEAR(v_own.x(), 0.2 * expected, 0.002) << "t = " << step * kDt;
    EXPECT_NEAR(v_own.y(), 0.0, 1e-9);
    EXPECT_NEAR(v_own.z(), 0.1 * expected, 0.001);
  }
  // The others had no command and stayed put.
  EXPECT_LT(w.truth(2).vel_mps.norm(), 1e-12);
}

TEST(SimDynamics, SpeedAndAccelerationLimits) {
  World w(quiet());
  const DynamicsParams d = w.scenario().dynamics;
  Eigen::Vector3d v_prev = w.truth(1).vel_mps;
  double max_speed = 0.0, max_accel = 0.0, max_vz = 0.0;
  for (int step = 0; step < 2000; ++step) {
    w.setVelocityCommand(1, Eigen::Vector3d(5.0, 5.0, 3.0), w.utime());
    w.step(kDt);
    const Eigen::Vector3d v = w.truth(1).vel_mps;
    max_speed = std::max(max_speed, v.head<2>().norm());
    max_vz = std::max(max_vz, std::abs(v.z()));
    max_accel = std::max(max_accel, (v - v_prev).norm() / kDt);
    v_prev = v;
  }
  EXPECT_LE(max_speed, d.max_speed_xy_mps + 1e-9);
  EXPECT_GT(max_speed, 0.99 * d.max_speed_xy_mps);
  EXPECT_LE(max_vz, d.max_speed_z_mps + 1e-9);
  EXPECT_LE(max_accel, d.max_accel_mps2 + 1e-6);
}

TEST(SimDynamics, StaleCommandMeansHover) {
  World w(quiet());
  ASSERT_TRUE(w.setVelocityCommand(1, Eigen::Vector3d(0.3, 0.0, 0.0), w.utime()));
  for (int step = 0; step < 240; ++step) w.step(kDt);  // 0.48 s: still fresh
  EXPECT_TRUE(w.commandActive(1));
  EXPECT_GT(w.truth(1).vel_mps.norm(), 0.18);
  for (int step = 0; step < 20; ++step) w.step(kDt);  // 0.52 s: stale
  EXPECT_FALSE(w.commandActive(1));
  for (int step = 0; step < 2000; ++step) w.step(kDt);  // 4 s = 10 tau later
  EXPECT_LT(w.truth(1).vel_mps.norm(), 1e-3);

  // A command that is already too old when it arrives does nothing.
  const Eigen::Vector3d p = w.truth(2).position_m;
  ASSERT_TRUE(w.setVelocityCommand(2, Eigen::Vector3d(0.3, 0.0, 0.0), w.utime() - 600000));
  for (int step = 0; step < 500; ++step) w.step(kDt);
  EXPECT_LT((w.truth(2).position_m - p).norm(), 1e-12);
  // Refreshed commands keep it moving.
  for (int step = 0; step < 1500; ++step) {
    if (step % 50 == 0) w.setVelocityCommand(2, Eigen::Vector3d(0.3, 0.0, 0.0), w.utime());
    w.step(kDt);
  }
  EXPECT_NEAR(w.truth(2).vel_mps.norm(), 0.3, 1e-3);
}

TEST(SimDynamics, RejectsBadCommandsAndSteps) {
  World w(quiet());
  EXPECT_FALSE(w.setVelocityCommand(1, Eigen::Vector3d(NAN, 0.0, 0.0), w.utime()));
  EXPECT_FALSE(w.setVelocityCommand(1, Eigen::Vector3d(0.0, INFINITY, 0.0), w.utime()));
  EXPECT_FALSE(w.setVelocityCommand(9, Eigen::Vector3d::Zero(), w.utime()));
  for (int step = 0; step < 100; ++step) w.step(kDt);
  EXPECT_LT(w.truth(1).vel_mps.norm(), 1e-12);
  EXPECT_THROW(w.step(0.0), std::invalid_argument);
  EXPECT_THROW(w.step(NAN), std::invalid_argument);
}

TEST(SimDynamics, TiltMatchesAcceleration) {
  World w(quiet());
  // Accelerate along the aircraft's heading, expressed in its own frame via its odometry yaw.
  StepEvents first = w.step(kDt);
  for (int k = 0; k < 20 && first.odometry.empty(); ++k) first = w.step(kDt);
  double yaw_own = 0.0;
  for (const auto& o : first.odometry) if (o.id == 1) yaw_own = o.yaw_rad;
  for (int k = 0; k < 20; ++k) {
    for (const auto& o : w.step(kDt).odometry) if (o.id == 1) yaw_own = o.yaw_rad;
  }
  const Eigen::Vector3d fwd(std::cos(yaw_own), std::sin(yaw_own), 0.0);
  const Eigen::Vector3d left(-std::sin(yaw_own), std::cos(yaw_own), 0.0);
  auto tiltAfterCommand = [&](const Eigen::Vector3d& cmd) {
    OdometryEvent last;
    for (int k = 0; k < 25; ++k) {  // 50 ms: the accelerating phase
      w.setVelocityCommand(1, cmd, w.utime());
      for (const auto& o : w.step(kDt).odometry) if (o.id == 1) last = o;
    }
    return last;
  };
  const OdometryEvent f = tiltAfterCommand(0.3 * fwd);
  EXPECT_GT(f.pitch_rad, 0.05);  // nose down to accelerate forward (~0.75 / 9.81 rad)
  EXPECT_NEAR(f.roll_rad, 0.0, 1e-6);
  for (int k = 0; k < 2000; ++k) {  // settle at that speed: level again
    w.setVelocityCommand(1, 0.3 * fwd, w.utime());
    w.step(kDt);
  }
  const OdometryEvent steady = tiltAfterCommand(0.3 * fwd);
  EXPECT_NEAR(steady.pitch_rad, 0.0, 1e-4);
  const OdometryEvent l = tiltAfterCommand(0.3 * fwd + 0.3 * left);
  EXPECT_LT(l.roll_rad, -0.05);  // roll left (negative, right wing up) to accelerate left
}

TEST(SimDynamics, TakeoffClimbsToHeightAndIgnoresCommands) {
  Scenario s = loadScenario(kScenarioDir + "formation-hold.yaml");
  s.noise = NoiseParams::none();
  World w(s);
  const Eigen::Vector3d p0 = w.truth(3).position_m;
  for (int step = 0; step < static_cast<int>(s.takeoff_duration_s / kDt) - 1; ++step) {
    w.setVelocityCommand(3, Eigen::Vector3d(0.3, 0.0, 0.0), w.utime());
    w.step(kDt);
  }
  EXPECT_FALSE(w.commandActive(3));
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(w.truth(i).position_m.z(), s.takeoff_height_m, 0.02);
  EXPECT_LT((w.truth(3).position_m - p0).head<2>().norm(), 1e-9);
  // After the takeoff the commands apply.
  for (int step = 0; step < 500; ++step) {
    w.setVelocityCommand(3, Eigen::Vector3d(0.3, 0.0, 0.0), w.utime());
    w.step(kDt);
  }
  EXPECT_GT(w.truth(3).vel_mps.norm(), 0.25);
}

}  // namespace
}  // namespace glint::sim

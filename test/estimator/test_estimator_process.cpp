// estimator/estimator_process.cpp's plain functions: the joint mode resolved per estimator kind
// (auto: on for aml, off for the ekf), the camera parameters per preset and observer (seed =
// id + 1), estimatorArgs -> glint-estimator's options -> the same settings and the same arguments
// (defaults left out), and the options' refusals (exit 2).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "estimator/estimator_process.hpp"
#include "runtime/cli_checks.hpp"

using namespace glint::estimator;

namespace {
int parseInto(std::vector<std::string> args, EstimatorSettings* s) {
  CLI::App app{"glint-estimator"};
  addEstimatorOptions(app, *s);
  std::vector<char*> argv;
  std::string prog = "glint-estimator";
  argv.push_back(prog.data());
  for (auto& a : args) argv.push_back(a.data());
  testing::internal::CaptureStderr();
  testing::internal::CaptureStdout();
  const int rc = glint::runtime::cli::parse(app, static_cast<int>(argv.size()), argv.data());
  testing::internal::GetCapturedStdout();
  testing::internal::GetCapturedStderr();
  return rc;
}
}  // namespace

TEST(EstimatorProcessPlain, JointModePerKind) {
  EstimatorSettings s;
  EXPECT_TRUE(s.resolvedSwarmParams().joint.enabled);  // auto, aml
  s.swarm.kind = EstimatorKind::kEkf;
  EXPECT_FALSE(s.resolvedSwarmParams().joint.enabled);  // auto, ekf
  s.joint_mode = "on";
  EXPECT_TRUE(s.resolvedSwarmParams().joint.enabled);
  s.joint_mode = "off";
  s.swarm.kind = EstimatorKind::kAml;
  EXPECT_FALSE(s.resolvedSwarmParams().joint.enabled);
  s.swarm.joint.enabled = false;  // the settings' own flag is overridden by the mode
  s.joint_mode = "on";
  EXPECT_TRUE(s.resolvedSwarmParams().joint.enabled);
  EXPECT_EQ(s.resolvedSwarmParams().stale_after_s, s.swarm.stale_after_s);
}

TEST(EstimatorProcessPlain, CameraParamsPerPresetAndObserver) {
  EstimatorSettings s;
  s.marker_spacing_m = 0.5;
  s.mount_pitch_rad = 0.3;
  auto c = s.cameraParams(4);
  EXPECT_EQ(c.seed, 5u);
  EXPECT_EQ(c.baseline.marker_spacing_m, 0.5);
  EXPECT_EQ(c.mount_pitch_rad, 0.3);
  EXPECT_EQ(c.reflection.x_max_m, ReflectionParams::indoor().x_max_m);
  s.reflection_preset = "outdoor";
  c = s.cameraParams(0);
  EXPECT_EQ(c.seed, 1u);
  EXPECT_EQ(c.reflection.x_max_m, ReflectionParams::outdoor().x_max_m);
  EXPECT_NE(ReflectionParams::outdoor().x_max_m, ReflectionParams::indoor().x_max_m);
}

TEST(EstimatorProcessPlain, DefaultArguments) {
  const EstimatorSettings s;
  const auto a = estimatorArgs(s);
  ASSERT_EQ(a.size(), 8u);  // kind, tau, joint, stale-after; nothing else at the defaults
  EXPECT_EQ(a[0], "--estimator");
  EXPECT_EQ(a[1], "aml");
  EXPECT_EQ(a[2], "--tau");
  EXPECT_EQ(std::stod(a[3]), s.swarm.pairwise.tau_s);
  EXPECT_EQ(a[4], "--joint");
  EXPECT_EQ(a[5], "auto");
  EXPECT_EQ(a[6], "--stale-after");
}

TEST(EstimatorProcessPlain, ArgumentsRoundTrip) {
  EstimatorSettings s;
  s.swarm.kind = EstimatorKind::kEkf;
  s.swarm.pairwise.tau_s = 1.0 / 3.0;
  s.joint_mode = "on";
  s.swarm.stale_after_s = 2.75;
  s.swarm.lever_arms = false;
  s.rejoin.silent_after_s = 4.5;
  s.rejoin.own_silent_after_s = 0.0;
  s.rejoin.reacquire_min_s = 0.1;
  s.calibration_path = "/cfg/cam.txt";
  s.reflection_preset = "outdoor";
  s.marker_spacing_m = 0.125;
  s.mount_pitch_rad = -0.2;
  EstimatorSettings back;
  ASSERT_EQ(parseInto(estimatorArgs(s), &back), -1);
  EXPECT_EQ(back.swarm.kind, EstimatorKind::kEkf);
  EXPECT_EQ(back.swarm.pairwise.tau_s, 1.0 / 3.0);  // exact
  EXPECT_EQ(back.joint_mode, "on");
  EXPECT_EQ(back.swarm.stale_after_s, 2.75);
  EXPECT_FALSE(back.swarm.lever_arms);
  EXPECT_EQ(back.rejoin.silent_after_s, 4.5);
  EXPECT_EQ(back.rejoin.own_silent_after_s, 0.0);
  EXPECT_EQ(back.rejoin.reacquire_min_s, 0.1);
  EXPECT_EQ(back.calibration_path, "/cfg/cam.txt");
  EXPECT_EQ(back.reflection_preset, "outdoor");
  EXPECT_EQ(back.marker_spacing_m, 0.125);
  EXPECT_EQ(back.mount_pitch_rad, -0.2);
  EXPECT_EQ(estimatorArgs(back), estimatorArgs(s));
  // Without a calibration the camera settings are not passed (the camera path is off).
  s.calibration_path.clear();
  const auto a = estimatorArgs(s);
  for (const auto& x : a) EXPECT_NE(x, "--reflection");
}

TEST(EstimatorProcessPlain, OptionsRefused) {
  for (std::vector<std::string> args :
       {std::vector<std::string>{"--estimator", "kalman"}, {"--tau", "0"}, {"--tau", "nan"}, {"--joint", "maybe"},
        {"--stale-after", "-1"}, {"--reflection", "underwater"}, {"--marker-spacing", "11"},
        {"--camera-pitch", "1.6"}, {"--checkpoint-period", "0.1"}, {"--checkpoint-max-age", "61"},
        {"--rejoin-after", "601"}, {"--reacquire-after", "inf"}}) {
    EstimatorSettings s;
    EXPECT_EQ(parseInto(args, &s), 2) << args[0] << " " << args[1];
  }
  EstimatorSettings s;
  EXPECT_EQ(parseInto({"--checkpoint-dir", "/tmp/x", "--checkpoint-period", "2", "--checkpoint-max-age", "10"}, &s), -1);
  EXPECT_EQ(s.checkpoint_dir, "/tmp/x");
  EXPECT_EQ(s.checkpoint_period_s, 2.0);
  EXPECT_EQ(s.checkpoint_max_age_s, 10.0);
}

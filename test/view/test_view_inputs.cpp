// Messages into the view's model (view/view_inputs.hpp): a pose summary's compact fields back to
// an estimate with its covariance, and the model's choice between a full REL_POSE_<i> and the
// digest (the full one wins while it is heard).
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "geometry/compact_covariance.hpp"
#include "runtime/log_file.hpp"
#include "view/replay.hpp"
#include "view/shared_view.hpp"
#include "view/swarm_view.hpp"
#include "view/view_inputs.hpp"

using namespace glint::view;

namespace {
glint::pose_summary_t summaryOf(int observer, int64_t utime, int target, double x_m) {
  glint::pose_summary_t s{};
  s.utime = utime;
  s.sender_id = observer;
  s.num_neighbours = 1;
  s.num_poses = 1;
  s.target_id = {static_cast<int16_t>(target)};
  s.flags = {glint::pose_summary_t::FLAG_VALID};
  s.sources = {glint::relative_pose_t::SOURCE_BIT_UWB};
  s.position_cm = {{static_cast<int16_t>(std::lround(100 * x_m)), -150, 25}};
  s.yaw_mrad = {-383};
  s.sigma_code = {{glint::geometry::sigmaCode(0.2), glint::geometry::sigmaCode(0.3), glint::geometry::sigmaCode(0.01),
                   glint::geometry::sigmaCode(0.05)}};
  s.xy_correlation_pct = {50};
  return s;
}
}  // namespace

TEST(ViewInputs, ASummaryGivesBackThePoseAndItsEllipse) {
  EstimatesInput in;
  ASSERT_STREQ(toInput(summaryOf(2, 1'000'000, 1, 3.217), "POSE_SUMMARY_2", &in), "");
  ASSERT_EQ(in.poses.size(), 1u);
  const EstimateInput& e = in.poses[0];
  EXPECT_TRUE(e.valid);
  EXPECT_NEAR(e.position_m[0], 3.22, 1e-9);
  EXPECT_NEAR(e.position_m[1], -1.5, 1e-9);
  EXPECT_NEAR(e.yaw_rad, -0.383, 1e-9);
  EXPECT_NEAR(std::sqrt(e.covariance[0]) / 0.2, 1.0, 0.022);
  EXPECT_NEAR(std::sqrt(e.covariance[5]) / 0.3, 1.0, 0.022);
  EXPECT_NEAR(e.covariance[1] / std::sqrt(e.covariance[0] * e.covariance[5]), 0.5, 1e-9);
  EXPECT_EQ(e.covariance[1], e.covariance[4]);
  EXPECT_EQ(e.covariance[2], 0.0);
  // Someone speaking for another observer is refused.
  EXPECT_STRNE(toInput(summaryOf(2, 1'000'000, 1, 3.0), "POSE_SUMMARY_3", &in), "");
}

TEST(ViewInputs, TheFullEstimatesWinWhileTheyAreHeard) {
  SwarmView view;
  EstimatesInput full;
  full.utime = 1'000'000;
  full.observer_id = 2;
  EstimateInput e;
  e.target_id = 1;
  e.valid = true;
  e.position_m = {1.0, 0, 0};
  full.poses = {e};
  view.onEstimates(full);
  EstimatesInput digest;
  ASSERT_STREQ(toInput(summaryOf(2, 1'500'000, 1, 5.0), "POSE_SUMMARY_2", &digest), "");
  view.onSummary(digest);  // 0.5 s after the full one: ignored
  auto s = view.snapshot();
  ASSERT_EQ(s.observers.size(), 1u);
  EXPECT_EQ(s.observers[0].utime, 1'000'000);
  ASSERT_STREQ(toInput(summaryOf(2, 3'600'000, 1, 5.0), "POSE_SUMMARY_2", &digest), "");
  view.onSummary(digest);  // 2.6 s without the full ones: the digest is drawn
  s = view.snapshot();
  ASSERT_EQ(s.observers.size(), 1u);
  EXPECT_EQ(s.observers[0].utime, 3'600'000);
}

// A ground station's log holds the summaries, not the full estimates: its replay draws them.
TEST(ViewReplay, AGroundStationsLogShowsTheSummaries) {
  const std::string path = ::testing::TempDir() + "/glint_view_summary_" + std::to_string(::getpid()) + ".lcmlog";
  {
    glint::runtime::LogWriter w(path);
    for (int k = 0; k < 6; ++k) {
      const auto s = summaryOf(2, 1'000'000 + 500'000 * k, 1, 3.0 + 0.1 * k);
      std::vector<uint8_t> buf(s.getEncodedSize());
      s.encode(buf.data(), 0, static_cast<int>(buf.size()));
      w.write(1'700'000'000'000'000 + 500'000 * k, "POSE_SUMMARY_2", buf.data(), static_cast<uint32_t>(buf.size()));
    }
  }
  SharedView shared;
  Replayer replay(path, shared);
  EXPECT_EQ(replay.stats().events, 6);
  EXPECT_EQ(replay.stats().other_channels, 0);
  replay.seek(replay.durationS());
  shared.update([](SwarmView& view) {
    const auto s = view.snapshot();
    ASSERT_EQ(s.observers.size(), 1u);
    EXPECT_EQ(s.observers[0].utime, 3'500'000);
    ASSERT_EQ(s.observers[0].estimates.size(), 1u);
    EXPECT_NEAR(s.observers[0].estimates[0].p_L[0], 3.5, 1e-9);
  });
  std::remove(path.c_str());
}

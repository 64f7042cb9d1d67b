// The recovery figures of a kill (swarm/recovery.hpp) on hand-made error series with known
// answers: the literal "within 10 % of the others'" and the own-level reading (within 10 % of
// the ratio it had before the kill), per kind of process.
#include <gtest/gtest.h>

#include <cmath>

#include "swarm/recovery.hpp"

using namespace glint::eval;

namespace {

// 0.1 s samples over [0, end_s) of every (observer, target) pair of ids 0..4: the error is
// base_m, times factor(observer, target, t) — the hand-made disturbance.
template <class Factor>
std::vector<EstimateError> series(double end_s, Factor factor) {
  std::vector<EstimateError> out;
  for (int k = 0; k * 0.1 < end_s; ++k)
    for (int o = 0; o < 5; ++o)
      for (int t = 0; t < 5; ++t) {
        if (o == t) continue;
        EstimateError e;
        e.t_s = k * 0.1 + 0.05;
        e.observer = o;
        e.target = t;
        e.err_norm_m = 0.3 * factor(o, t, e.t_s);
        out.push_back(e);
      }
  return out;
}

const ErrorRecovery* find(const Recovery& r, const std::string& what) {
  for (const auto& e : r.errors)
    if (e.what == what) return &e;
  return nullptr;
}

}  // namespace

// Aircraft 3's estimates about it were 1.3x the rest's before the kill at 20 s; the kill makes
// them 3x for 1.5 s, then 1.3x again. Literal: never back (1.3 > 1.1); own level: back once the
// 1 s window has left the disturbance (1.5 s + 1 s). Its own observer is unaffected: back at once.
TEST(Recovery, AnAgentIsJudgedAgainstItsOwnLevelAndBothFiguresMustBeBack) {
  const auto errors = series(40.0, [](int /*observer*/, int t, double t_s) {
    if (t != 3) return 1.0;
    return (t_s > 20.0 && t_s < 21.5) ? 3.0 : 1.3;
  });
  const auto rec = recoveries({{"glint-agent-3", 20.0}}, {{"glint-agent-3", {20.2}}}, {{"AGENT_STATE_3", {20.4, 20.5}}},
                              errors, FormationSeries{});
  ASSERT_EQ(rec.size(), 1u);
  const Recovery& r = rec[0];
  EXPECT_EQ(r.kind, "agent");
  EXPECT_NEAR(*r.restarted_after_s, 0.2, 1e-9);
  EXPECT_NEAR(*r.output_back_after_s, 0.4, 1e-9);
  const auto* about = find(r, "about it");
  const auto* own = find(r, "its observer");
  ASSERT_TRUE(about && own);
  EXPECT_NEAR(*about->ratio_before, 1.3, 1e-6);
  EXPECT_FALSE(about->back_after_s);  // 1.3 is never within 10 % of the others'
  ASSERT_TRUE(about->back_vs_before_after_s);
  EXPECT_NEAR(*about->back_vs_before_after_s, 2.5, 0.11);
  EXPECT_NEAR(*about->ratio_5s_after_back, 1.3, 0.02);
  EXPECT_NEAR(*own->ratio_before, 1.0, 1e-6);
  EXPECT_NEAR(*own->back_after_s, 0.1, 0.11);
  EXPECT_FALSE(r.error_back_after_s);  // the later of the two: "about it" never
  EXPECT_NEAR(*r.error_back_vs_before_after_s, 2.5, 0.11);
}

// An estimator that was better than the others (0.8x) is held to its own level: back only when
// it is within 10 % of 0.8x, later than the literal figure (which 1.0x already passes).
TEST(Recovery, AnEstimatorBetterThanTheOthersIsHeldToItsOwnLevel) {
  const auto errors = series(40.0, [](int o, int, double t_s) {
    if (o != 2) return 1.0;
    if (t_s < 20.0) return 0.8;
    return t_s < 21.0 ? 4.0 : t_s < 23.0 ? 1.0 : 0.8;
  });
  const auto rec = recoveries({{"glint-estimator-2", 20.0}}, {}, {}, errors, FormationSeries{});
  ASSERT_EQ(rec.size(), 1u);
  const Recovery& r = rec[0];
  ASSERT_EQ(r.errors.size(), 1u);
  EXPECT_NEAR(*r.ratio_before, 0.8, 1e-6);
  EXPECT_NEAR(*r.error_back_after_s, 2.0, 0.11);           // 1 s window past the 4x second
  EXPECT_NEAR(*r.error_back_vs_before_after_s, 3.9, 0.21);  // 1.0 > 0.88: only once at 0.8 again
  EXPECT_FALSE(r.restarted_after_s);
}

// A controller: its follower's formation error, against the other followers'.
TEST(Recovery, AControllerIsJudgedOnItsFollowersFormationError) {
  FormationSeries f;
  for (int k = 0; k < 400; ++k) {
    const double t_s = k * 0.1 + 0.05;
    f.t_s.push_back(t_s);
    std::map<int, double> e;
    for (int id = 1; id < 5; ++id) e[id] = 0.2;
    e[1] = (t_s > 20.0 && t_s < 22.0) ? 0.6 : 0.25;  // 1.25x before and after
    f.err_m.push_back(e);
  }
  const auto rec = recoveries({{"glint-controller-1", 20.0}}, {}, {}, {}, f);
  ASSERT_EQ(rec.size(), 1u);
  EXPECT_EQ(rec[0].errors.at(0).what, "its formation error");
  EXPECT_NEAR(*rec[0].ratio_before, 1.25, 1e-6);
  EXPECT_FALSE(rec[0].error_back_after_s);
  EXPECT_NEAR(*rec[0].error_back_vs_before_after_s, 3.0, 0.11);
}

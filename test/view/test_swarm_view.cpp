// The view's model against known truth and estimates: the 2σ ellipse of a covariance, the
// L_obs -> W transform, the relative and formation errors, and the bounds it keeps.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>

#include "view/snapshot_json.hpp"
#include "view/swarm_view.hpp"

using namespace glint::view;

namespace {
constexpr double kPi = 3.14159265358979323846;

AgentTruth agent(int id, Vec3 p, double frame_yaw) {
  AgentTruth a;
  a.id = id;
  a.position_m = p;
  a.frame_yaw_rad = frame_yaw;
  return a;
}

EstimateInput estimate(int target, Vec3 p_L, double yaw, double var_x, double var_y, double cov_xy = 0) {
  EstimateInput e;
  e.target_id = target;
  e.valid = true;
  e.source = 4;
  e.sources = 1 | 4;
  e.position_m = p_L;
  e.yaw_rad = yaw;
  e.covariance[0] = var_x;
  e.covariance[5] = var_y;
  e.covariance[1] = e.covariance[4] = cov_xy;
  e.covariance[10] = 0.01;
  e.covariance[15] = 0.001;
  return e;
}
}  // namespace

TEST(Ellipse, AxisAlignedAndRotated) {
  const Ellipse a = ellipse2Sigma(4.0, 0.0, 1.0);  // σx = 2, σy = 1
  ASSERT_TRUE(a.ok);
  EXPECT_NEAR(a.semi_major_m, 4.0, 1e-12);
  EXPECT_NEAR(a.semi_minor_m, 2.0, 1e-12);
  EXPECT_NEAR(a.angle_rad, 0.0, 1e-12);

  // The same ellipse turned by 30°: Σ = R diag(4, 1) R^T.
  const double t = kPi / 6;
  const auto S = rotateCovarianceXY(t, 4.0, 0.0, 1.0);
  const Ellipse b = ellipse2Sigma(S[0], S[1], S[2]);
  ASSERT_TRUE(b.ok);
  EXPECT_NEAR(b.semi_major_m, 4.0, 1e-9);
  EXPECT_NEAR(b.semi_minor_m, 2.0, 1e-9);
  EXPECT_NEAR(b.angle_rad, t, 1e-9);

  // Major axis along y: angle ±90°, reported as +90°.
  const Ellipse c = ellipse2Sigma(1.0, 0.0, 9.0);
  EXPECT_NEAR(c.semi_major_m, 6.0, 1e-12);
  EXPECT_NEAR(c.angle_rad, kPi / 2, 1e-12);

  // A circle: any angle, 0 reported.
  const Ellipse d = ellipse2Sigma(0.25, 0.0, 0.25);
  EXPECT_NEAR(d.semi_major_m, 1.0, 1e-12);
  EXPECT_NEAR(d.semi_minor_m, 1.0, 1e-12);
}

TEST(Ellipse, RefusesWhatIsNoCovariance) {
  EXPECT_FALSE(ellipse2Sigma(NAN, 0, 1).ok);
  EXPECT_FALSE(ellipse2Sigma(1, INFINITY, 1).ok);
  EXPECT_FALSE(ellipse2Sigma(1, 2, 1).ok);       // eigenvalues 3 and -1
  EXPECT_FALSE(ellipse2Sigma(-1, 0, -1).ok);
  EXPECT_FALSE(ellipse2Sigma(1e12, 0, 1).ok);    // 2σ of 2000 km: beyond what is drawn
  const Ellipse flat = ellipse2Sigma(1, 0, -1e-15);  // rounding below 0: a line
  ASSERT_TRUE(flat.ok);
  EXPECT_EQ(flat.semi_minor_m, 0.0);
}

TEST(Frames, ObserverToWorldAndBack) {
  // Observer at (1, 2, 1) with L_obs turned 90° in W: L's x is W's y.
  const AgentTruth o = agent(0, {1, 2, 1}, kPi / 2);
  const Vec3 w = observerToWorld(o, {1, 0, 0.5});
  EXPECT_NEAR(w[0], 1.0, 1e-12);
  EXPECT_NEAR(w[1], 3.0, 1e-12);
  EXPECT_NEAR(w[2], 1.5, 1e-12);
  const Vec3 back = worldToObserver(o, w);
  EXPECT_NEAR(back[0], 1.0, 1e-12);
  EXPECT_NEAR(back[1], 0.0, 1e-12);
  EXPECT_NEAR(back[2], 0.5, 1e-12);
  EXPECT_NEAR(wrapPi(3 * kPi), kPi, 1e-12);
  EXPECT_NEAR(wrapPi(-kPi / 2 - 2 * kPi), -kPi / 2, 1e-12);
}

TEST(Formation, YawFitRecoversATurnedSquare) {
  const double psi = 0.4;
  std::vector<std::pair<Vec3, Vec3>> pairs;
  for (const Vec3 o : {Vec3{1, 1, 0}, Vec3{-1, 1, 0}, Vec3{-1, -1, 0}, Vec3{1, -1, 0}})
    pairs.push_back({o, Vec3{std::cos(psi) * o[0] - std::sin(psi) * o[1], std::sin(psi) * o[0] + std::cos(psi) * o[1], 0}});
  EXPECT_NEAR(fitFormationYaw(pairs), psi, 1e-12);
}

TEST(SwarmView, EstimatesInWorldWithErrors) {
  SwarmView v;
  TruthInput t;
  t.utime = 1'000'000;
  t.agents = {agent(0, {0, 0, 1}, kPi / 2), agent(1, {0, 2, 1}, 0.3)};
  v.onTruth(t);
  // Observer 0 (L_0 turned 90°): aircraft 1 is 2 m along L_0's x; estimated 0.1 m off in y.
  EstimatesInput e;
  e.utime = 1'000'000;
  e.observer_id = 0;
  e.poses = {estimate(1, {2.0, 0.1, 0.0}, 0.3 - kPi / 2 + 0.05, 0.04, 0.01)};
  v.onEstimates(e);
  const Snapshot s = v.snapshot();
  ASSERT_EQ(s.observers.size(), 1u);
  ASSERT_EQ(s.observers[0].estimates.size(), 1u);
  const EstimateView& ev = s.observers[0].estimates[0];
  ASSERT_TRUE(ev.p_W);
  EXPECT_NEAR((*ev.p_W)[0], -0.1, 1e-12);
  EXPECT_NEAR((*ev.p_W)[1], 2.0, 1e-12);
  ASSERT_TRUE(ev.error_m);
  EXPECT_NEAR(*ev.error_m, 0.1, 1e-12);
  ASSERT_TRUE(ev.yaw_error_rad);
  EXPECT_NEAR(*ev.yaw_error_rad, 0.05, 1e-12);
  // The 2σ ellipse: 0.4 m along L_0's x = W's y, 0.2 m across.
  ASSERT_TRUE(ev.ellipse_W && ev.ellipse_W->ok);
  EXPECT_NEAR(ev.ellipse_W->semi_major_m, 0.4, 1e-12);
  EXPECT_NEAR(ev.ellipse_W->semi_minor_m, 0.2, 1e-12);
  EXPECT_NEAR(std::abs(ev.ellipse_W->angle_rad), kPi / 2, 1e-9);
  EXPECT_NEAR(ev.ellipse_L.angle_rad, 0.0, 1e-12);
  EXPECT_NEAR(ev.sigma_z_m, 0.1, 1e-12);
  ASSERT_TRUE(s.observers[0].mean_error_m);
  EXPECT_NEAR(*s.observers[0].mean_error_m, 0.1, 1e-12);
}

TEST(SwarmView, WithoutTruthEstimatesStayInTheObserversFrame) {
  SwarmView v;
  EstimatesInput e;
  e.utime = 5'000'000;
  e.observer_id = 2;
  e.poses = {estimate(0, {1, 1, 0}, 0, 0.01, 0.01)};
  EstimateInput invalid;
  invalid.target_id = 3;
  e.poses.push_back(invalid);
  v.onEstimates(e);
  const Snapshot s = v.snapshot();
  EXPECT_FALSE(s.has_truth);
  ASSERT_EQ(s.observers.size(), 1u);
  EXPECT_FALSE(s.observers[0].estimates[0].p_W);
  EXPECT_FALSE(s.observers[0].estimates[0].error_m);
  EXPECT_FALSE(s.observers[0].estimates[1].valid);
  EXPECT_EQ(s.now_utime, 5'000'000);
}

TEST(SwarmView, FormationTargetsAndError) {
  SwarmView v;
  FormationInput f;
  f.utime = 1'000'000;
  f.leader_id = 0;
  f.offsets_m = {{0, {0, 0, 0}}, {1, {1, 0, 0}}, {2, {0, 1, 0}}};
  v.onFormation(f);
  TruthInput t;
  t.utime = 1'000'000;
  // Exactly in formation turned by 90°, then aircraft 2 0.3 m high.
  t.agents = {agent(0, {5, 5, 1}, 0), agent(1, {5, 6, 1}, 0), agent(2, {4, 5, 1.3}, 0)};
  v.onTruth(t);
  const Snapshot s = v.snapshot();
  ASSERT_EQ(s.aircraft.size(), 3u);
  ASSERT_TRUE(s.aircraft[1].target_m);
  EXPECT_NEAR((*s.aircraft[1].target_m)[0], 5.0, 1e-9);
  EXPECT_NEAR((*s.aircraft[1].target_m)[1], 6.0, 1e-9);
  ASSERT_TRUE(s.formation_error_m);
  EXPECT_NEAR(*s.formation_error_m, std::sqrt(0.09 / 2), 1e-9);
  EXPECT_EQ(s.leader_id, 0);
}

TEST(SwarmView, TrailsSeriesAndSilenceRunOnMessageTime) {
  SwarmView v;
  for (int k = 0; k <= 300; ++k) {  // 30 s at 10 Hz
    TruthInput t;
    t.utime = 1'000'000 + k * 100'000;
    t.agents = {agent(0, {0.01 * k, 0, 1}, 0), agent(1, {0, 1, 1}, 0)};
    v.onTruth(t);
    if (k <= 100) {  // observer 0 falls silent after 10 s
      EstimatesInput e;
      e.utime = t.utime;
      e.observer_id = 0;
      e.poses = {estimate(1, {-0.01 * k, 1.05, 0}, 0, 0.01, 0.01)};
      v.onEstimates(e);
    }
  }
  const Snapshot s = v.snapshot();
  ASSERT_EQ(s.aircraft.size(), 2u);
  EXPECT_EQ(s.aircraft[0].trail_m.size(), 41u);  // 10 s at 0.25 s
  EXPECT_NEAR(s.aircraft[0].trail_m.back()[0], 3.0, 1e-9);
  ASSERT_EQ(s.observers.size(), 1u);
  EXPECT_TRUE(s.observers[0].silent);
  EXPECT_NEAR(s.observers[0].age_s, 20.0, 1e-9);
  ASSERT_EQ(s.aircraft[0].lost.size(), 1u);
  EXPECT_EQ(s.aircraft[0].lost[0], "estimates silent");
  // The series: 0.5 s steps over 30 s, the error while it spoke.
  EXPECT_EQ(s.series.size(), 61u);
  ASSERT_EQ(s.series[1].rel_error_m.count(0), 1u);  // [0]: the truth came before the first estimates
  EXPECT_NEAR(s.series[1].rel_error_m.at(0), 0.05, 1e-9);
  EXPECT_EQ(s.series.back().rel_error_m.count(0), 0u);
  // Rates on message time: 10 Hz truth.
  bool seen = false;
  for (const auto& r : s.rates)
    if (r.channel == "TRUTH") {
      seen = true;
      EXPECT_NEAR(r.rate_hz, 10.0, 0.51);
      EXPECT_EQ(r.nominal_hz, 50.0);
    }
  EXPECT_TRUE(seen);
}

TEST(SwarmView, HeartbeatsLostAndSilent) {
  SwarmView v;
  StatusInput a;
  a.channel = "STATUS_MAVLINK_3";
  a.process = "glint-mavlink";
  a.sender_id = 3;
  a.state = 2;
  a.wall_utime = 10'000'000;
  a.detail = "link udp | autopilot lost";
  v.onStatus(a);
  StatusInput b = a;
  b.channel = "STATUS_ESTIMATOR_1";
  b.sender_id = 1;
  b.detail = "";
  b.wall_utime = 15'000'000;
  v.onStatus(b);
  TruthInput t;
  t.utime = 1;
  t.agents = {agent(3, {0, 0, 1}, 0)};
  v.onTruth(t);
  const Snapshot s = v.snapshot();
  ASSERT_EQ(s.health.size(), 2u);
  EXPECT_EQ(s.health[0].channel, "STATUS_ESTIMATOR_1");
  EXPECT_FALSE(s.health[0].silent);
  EXPECT_EQ(s.health[1].lost, "autopilot lost");
  EXPECT_EQ(s.health[1].state, "degraded");
  EXPECT_TRUE(s.health[1].silent);  // 5 s behind the newest heartbeat
  ASSERT_EQ(s.aircraft.size(), 1u);
  ASSERT_EQ(s.aircraft[0].lost.size(), 1u);
  EXPECT_EQ(s.aircraft[0].lost[0], "autopilot lost");
}

TEST(SwarmView, HostileTimesAndCountsAreBounded) {
  SwarmView v;
  TruthInput t;
  t.utime = 30'000'000;
  t.agents = {agent(0, {0, 0, 1}, 0)};
  v.onTruth(t);
  // One far-future message does not become the model's time.
  TruthInput future = t;
  future.utime = 4'000'000'000'000'000;
  v.onTruth(future);
  EXPECT_EQ(v.snapshot().now_utime, 30'000'000);
  TruthInput bad = t;
  bad.utime = -5;
  v.onTruth(bad);
  bad = t;
  bad.agents[0].position_m[0] = NAN;
  v.onTruth(bad);
  EXPECT_EQ(v.ignored(), 3);
  // Thousands of observers: kMaxAircraft kept.
  for (int id = 0; id < 1000; ++id) {
    EstimatesInput e;
    e.utime = 30'000'000;
    e.observer_id = id;
    v.onEstimates(e);
  }
  EXPECT_EQ(v.snapshot().observers.size(), static_cast<std::size_t>(kMaxAircraft));
  // A run that restarts near time 0 (30 s back): after a few consistent messages the model starts afresh.
  for (int k = 0; k < 10; ++k) {
    TruthInput r = t;
    r.utime = 100'000 + k * 20'000'000LL / 1000;
    r.agents = {agent(7, {1, 1, 1}, 0)};
    v.onTruth(r);
  }
  const Snapshot s = v.snapshot();
  EXPECT_EQ(s.time_rebases, 1);
  ASSERT_EQ(s.aircraft.size(), 1u);
  EXPECT_EQ(s.aircraft[0].id, 7);
}

TEST(SnapshotJson, IsValidJsonWithNullsForWhatIsMissing) {
  SwarmView v;
  EstimatesInput e;
  e.utime = 2'000'000;
  e.observer_id = 1;
  e.poses = {estimate(0, {1, 0, 0}, 0, NAN, 0.01)};
  v.onEstimates(e);
  StatusInput st;
  st.channel = "STATUS_X_ALL";
  st.process = std::string("bad\xff\xfe utf8");
  v.onStatus(st);
  const std::string text = snapshotJson(v.snapshot(), R"({"mode":"live"})");
  const auto j = nlohmann::json::parse(text);
  EXPECT_EQ(j["mode"], "live");
  EXPECT_EQ(j["now_utime"], 2'000'000);
  EXPECT_TRUE(j["observers"][0]["estimates"][0]["ellipse_L"].is_null());
  EXPECT_TRUE(j["observers"][0]["estimates"][0]["p_W"].is_null());
  EXPECT_EQ(j["health"].size(), 1u);
  EXPECT_EQ(text.find('\n'), std::string::npos);  // one SSE data line
}

// What the page does with a stream: the whole snapshot, then updates merged in (trails and
// series appended and cut to their lengths, heartbeat rows replaced by channel). After any
// sequence of updates the merged picture equals the whole snapshot taken at the same moment.
TEST(SwarmView, UpdatesMergedIntoTheFirstSnapshotEqualTheWholeOne) {
  SwarmView v;
  std::map<int, std::vector<Vec3>> trails;
  std::vector<SeriesPoint> series;
  std::map<std::string, HealthRow> health;
  int64_t revision = -1, epoch = -1;
  std::size_t update_trail_points = 0, update_rows = 0, updates = 0;
  const auto pull = [&] {
    const Snapshot s = v.snapshot(epoch == v.epoch() ? revision : -1);
    if (s.full) {
      trails.clear();
      series.clear();
      health.clear();
    }
    for (const auto& a : s.aircraft) {
      auto& t = trails[a.id];
      t.insert(t.end(), a.trail_m.begin(), a.trail_m.end());
      if (t.size() > s.trail_points) t.erase(t.begin(), t.end() - static_cast<std::ptrdiff_t>(s.trail_points));
      if (!s.full) update_trail_points += a.trail_m.size();
    }
    series.insert(series.end(), s.series.begin(), s.series.end());
    if (series.size() > s.series_points) series.erase(series.begin(), series.end() - static_cast<std::ptrdiff_t>(s.series_points));
    for (const auto& h : s.health) health[h.channel] = h;
    if (!s.full) update_rows += s.health.size(), ++updates;
    revision = s.revision;
    epoch = s.epoch;
  };
  const auto expectMergedIsWhole = [&](const char* when) {
    const Snapshot whole = v.snapshot();
    ASSERT_EQ(trails.size(), whole.aircraft.size()) << when;
    for (const auto& a : whole.aircraft) {
      ASSERT_EQ(trails[a.id].size(), a.trail_m.size()) << when << " aircraft " << a.id;
      for (std::size_t k = 0; k < a.trail_m.size(); ++k) EXPECT_EQ(trails[a.id][k], a.trail_m[k]) << when;
    }
    ASSERT_EQ(series.size(), whole.series.size()) << when;
    for (std::size_t k = 0; k < series.size(); ++k) {
      EXPECT_EQ(series[k].t_s, whole.series[k].t_s) << when;
      EXPECT_EQ(series[k].rel_error_m, whole.series[k].rel_error_m) << when;
    }
    ASSERT_EQ(health.size(), whole.health.size()) << when;
    for (const auto& h : whole.health) {
      EXPECT_EQ(health[h.channel].wall_utime, h.wall_utime) << when << " " << h.channel;
      EXPECT_EQ(health[h.channel].received, h.received) << when << " " << h.channel;
    }
  };
  for (int k = 0; k <= 600; ++k) {  // 60 s at 10 Hz; aircraft 2 joins after 20 s
    TruthInput t;
    t.utime = 1'000'000 + k * 100'000;
    t.agents = {agent(0, {0.01 * k, 0, 1}, 0), agent(1, {0, 1, 1}, 0)};
    if (k > 200) t.agents.push_back(agent(2, {5, 0.02 * k, 1}, 0));
    v.onTruth(t);
    EstimatesInput e;
    e.utime = t.utime;
    e.observer_id = k < 300 ? 0 : 1;
    e.poses = {estimate(2 - e.observer_id, {0.5, 1.05, 0}, 0, 0.01, 0.01)};
    v.onEstimates(e);
    if (k % 10 == 3) {  // heartbeats once a second, from two processes taking turns
      StatusInput st;
      st.channel = (k / 10) % 2 ? "STATUS_AGENT_1" : "STATUS_ESTIMATOR_1";
      st.wall_utime = 5'000'000 + k * 100'000;
      st.received = k;
      v.onStatus(st);
    }
    if (k % 1 == 0 && k % 7 != 0) pull();  // pushes at uneven steps, some inputs between
  }
  expectMergedIsWhole("after 60 s of updates");
  // Updates carry the news only: about one trail point per aircraft per 0.25 s, not the trails.
  EXPECT_GT(updates, 400u);
  EXPECT_LT(update_trail_points, 3u * 240u + 50u);
  EXPECT_LT(update_rows, 70u);  // a row per heartbeat (60), not the table every push
  // A run that restarts near time 0 restarts the model: the next pull is whole (another epoch),
  // and the merge still equals it.
  const int64_t epoch_before = v.epoch();
  for (int k = 0; k < 10; ++k) {
    TruthInput r;
    r.utime = 100'000 + k * 20'000;
    r.agents = {agent(7, {1, 1, 1}, 0)};
    v.onTruth(r);
  }
  EXPECT_GT(v.epoch(), epoch_before);
  pull();
  expectMergedIsWhole("after a time rebase");
  EXPECT_EQ(trails.count(0), 0u);
}

// Trilateration (paper 001, Sec. III-A): AML solved exactly, DoS baseline, exact ML.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <sstream>

#include "estimator/range_qcqp.hpp"
#include "estimator/trilateration.hpp"

namespace ge = glint::estimator;
using V3 = Eigen::Vector3d;
using Anchors = std::vector<V3>;

namespace {

std::vector<double> ranges(const Anchors& a, const V3& p) {
  std::vector<double> d;
  for (const auto& x : a) d.push_back((p - x).norm());
  return d;
}

Anchors tetra() { return {V3(0, 0, 0), V3(4, 0, 0), V3(0, 4, 0), V3(0, 0, 3)}; }
Anchors box() {
  Anchors a;
  for (int k = 0; k < 8; ++k) a.emplace_back(4.0 * (k & 1), 4.0 * ((k >> 1) & 1), 3.0 * ((k >> 2) & 1));
  return a;
}
// Ours, wider: a 12 × 10 × 4 m hall with six wall anchors at two heights and two on the ceiling.
Anchors hall() {
  return {V3(0, 0, 0.5), V3(12, 0, 3.5), V3(12, 10, 0.5), V3(0, 10, 3.5),
          V3(6, 0, 2.0), V3(6, 10, 1.0), V3(3, 5, 4.0), V3(9, 5, 4.0)};
}

std::string num(double v) {
  std::ostringstream os;
  os.precision(4);
  os << v;
  return os.str();
}

double rmse(const Anchors& a, const V3& p, double sigma, ge::TrilaterationMethod m, int trials,
            unsigned seed, int* flagged = nullptr) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, sigma);
  ge::TrilaterationOptions opt;
  opt.method = m;
  opt.range_sigma_m = sigma;
  double s2 = 0.0;
  int used = 0;
  for (int t = 0; t < trials; ++t) {
    auto d = ranges(a, p);
    for (auto& x : d) x += n(rng);
    const auto r = ge::trilaterate(a, d, opt);
    if (r.status != ge::TrilaterationStatus::kOk && flagged) ++*flagged;
    if (r.status != ge::TrilaterationStatus::kOk && r.status != ge::TrilaterationStatus::kAmbiguous) continue;
    s2 += (r.p_m - p).squaredNorm();
    ++used;
  }
  return std::sqrt(s2 / std::max(used, 1));
}

}  // namespace

TEST(Trilateration, NoiselessExactForEveryMethod) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-6.0, 6.0);
  std::vector<std::pair<Anchors, V3>> cases = {{tetra(), V3(1.5, 1.2, 1.0)}, {box(), V3(1.5, 1.2, 1.0)},
                                               {hall(), V3(3.0, 7.0, 1.2)}, {tetra(), V3(9, -7, 5)}};
  for (int n : {4, 8, 16}) {
    Anchors a;
    for (int k = 0; k < n; ++k) a.emplace_back(u(rng), u(rng), 0.5 * u(rng));
    cases.push_back({a, V3(u(rng), u(rng), u(rng))});
  }
  for (const auto& [a, p] : cases) {
    for (auto m : {ge::TrilaterationMethod::kAml, ge::TrilaterationMethod::kDos, ge::TrilaterationMethod::kMl}) {
      ge::TrilaterationOptions opt;
      opt.method = m;
      const auto r = ge::trilaterate(a, ranges(a, p), opt);
      EXPECT_EQ(r.status, ge::TrilaterationStatus::kOk) << ge::toString(m) << " " << r.reason;
      EXPECT_LT((r.p_m - p).norm(), 1e-6) << ge::toString(m) << " anchors " << a.size();
    }
    const auto aml = ge::trilaterateAml(a, ranges(a, p));
    ASSERT_TRUE(aml);
    EXPECT_LT((*aml - p).norm(), 1e-9);  // the AML approximation is exact without noise
  }
}

TEST(Trilateration, CrbOfMathNotesGeometries) {
  EXPECT_NEAR(ge::crbTraceSqrt(tetra(), V3(1.5, 1.2, 1.0), 0.10), 0.158, 0.0005);
  EXPECT_NEAR(ge::crbTraceSqrt(box(), V3(1.5, 1.2, 1.0), 0.10), 0.1095, 0.0005);
}

TEST(Trilateration, RmseWithinTenPercentOfCrb) {
  struct G { const char* name; Anchors a; V3 p; };
  const std::vector<G> geoms = {{"tetra", tetra(), V3(1.5, 1.2, 1.0)},
                                {"box", box(), V3(1.5, 1.2, 1.0)},
                                {"hall", hall(), V3(3.0, 7.0, 1.2)},
                                {"hall-centre", hall(), V3(6.5, 4.0, 2.0)}};
  for (const auto& g : geoms) {
    const double crb = ge::crbTraceSqrt(g.a, g.p, 0.10);
    for (auto m : {ge::TrilaterationMethod::kMl, ge::TrilaterationMethod::kAml}) {
      const double e = rmse(g.a, g.p, 0.10, m, 4000, 17);
      std::cout << g.name << " " << ge::toString(m) << ": RMSE " << e << " m, sqrt tr CRB " << crb
                << " m, ratio " << e / crb << "\n";
      RecordProperty(std::string(g.name) + "_" + ge::toString(m) + "_rmse_over_crb", num(e / crb));
      EXPECT_LT(std::abs(e / crb - 1.0), 0.10) << g.name << " " << ge::toString(m);
    }
  }
}

TEST(Trilateration, MirrorAmbiguityFlagged) {
  // Coplanar anchors (z = 0), target above: the mirror below fits exactly as well.
  const Anchors a = {V3(0, 0, 0), V3(5, 0, 0), V3(0, 5, 0), V3(5, 5, 0), V3(2, 3, 0)};
  const V3 p(1.5, 2.0, 1.2);
  for (auto m : {ge::TrilaterationMethod::kAml, ge::TrilaterationMethod::kDos, ge::TrilaterationMethod::kMl}) {
    ge::TrilaterationOptions opt;
    opt.method = m;
    const auto r = ge::trilaterate(a, ranges(a, p), opt);
    EXPECT_EQ(r.status, ge::TrilaterationStatus::kAmbiguous) << ge::toString(m);
    EXPECT_LT((r.p_m.head<2>() - p.head<2>()).norm(), 1e-6);
    EXPECT_NEAR(std::abs(r.p_m.z()), 1.2, 1e-6);
    EXPECT_NEAR(r.mirror_p_m.z(), -r.p_m.z(), 1e-6);
    EXPECT_TRUE(r.p_m.allFinite() && r.mirror_p_m.allFinite());
  }
  // Three anchors are always coplanar.
  const Anchors three = {V3(0, 0, 0), V3(4, 0, 0), V3(0, 4, 0)};
  EXPECT_EQ(ge::trilaterate(three, ranges(three, p)).status, ge::TrilaterationStatus::kAmbiguous);
  // Nearly coplanar (2 cm of relief over 5 m) with noise: still flagged, most of the time.
  const Anchors near = {V3(0, 0, 0), V3(5, 0, 0.02), V3(0, 5, -0.01), V3(5, 5, 0.01), V3(2, 3, 0)};
  int flagged = 0;
  rmse(near, p, 0.10, ge::TrilaterationMethod::kAml, 500, 3, &flagged);
  EXPECT_GT(flagged, 450);
  // Target in the anchors' plane: the mirror is itself, no ambiguity.
  EXPECT_EQ(ge::trilaterate(a, ranges(a, V3(1.5, 2.0, 0.0))).status, ge::TrilaterationStatus::kOk);
  // A tetrahedron around the target: no ambiguity.
  EXPECT_EQ(ge::trilaterate(tetra(), ranges(tetra(), V3(1.5, 1.2, 1.0))).status, ge::TrilaterationStatus::kOk);
}

TEST(Trilateration, DegenerateAndInvalidFlaggedNeverNaN) {
  const V3 p(1, 2, 3);
  const Anchors line = {V3(0, 0, 0), V3(1, 1, 1), V3(2, 2, 2), V3(5, 5, 5)};
  auto r = ge::trilaterate(line, ranges(line, p));
  EXPECT_EQ(r.status, ge::TrilaterationStatus::kDegenerate);
  EXPECT_TRUE(r.p_m.allFinite());
  const Anchors two = {V3(0, 0, 0), V3(1, 0, 0)};
  EXPECT_EQ(ge::trilaterate(two, ranges(two, p)).status, ge::TrilaterationStatus::kDegenerate);
  EXPECT_EQ(ge::trilaterate({}, {}).status, ge::TrilaterationStatus::kDegenerate);
  const Anchors same = {V3(1, 1, 1), V3(1, 1, 1), V3(1, 1, 1), V3(1, 1, 1)};
  EXPECT_EQ(ge::trilaterate(same, ranges(same, p)).status, ge::TrilaterationStatus::kDegenerate);
  auto d = ranges(tetra(), p);
  d[1] = -0.5;
  EXPECT_EQ(ge::trilaterate(tetra(), d).status, ge::TrilaterationStatus::kInvalid);
  d[1] = std::nan("");
  EXPECT_EQ(ge::trilaterate(tetra(), d).status, ge::TrilaterationStatus::kInvalid);
  d[1] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(ge::trilaterate(tetra(), d).status, ge::TrilaterationStatus::kInvalid);
  Anchors a = tetra();
  a[2].y() = std::nan("");
  r = ge::trilaterate(a, ranges(tetra(), p));
  EXPECT_EQ(r.status, ge::TrilaterationStatus::kInvalid);
  EXPECT_TRUE(r.p_m.allFinite());
  // Wildly inconsistent ranges still give a finite answer.
  r = ge::trilaterate(tetra(), {0.1, 50.0, 0.2, 30.0});
  EXPECT_TRUE(r.p_m.allFinite());
  // A zero range (target on an anchor) is valid.
  r = ge::trilaterate(box(), ranges(box(), box()[3]));
  EXPECT_EQ(r.status, ge::TrilaterationStatus::kOk);
  EXPECT_LT((r.p_m - box()[3]).norm(), 1e-6);
}

TEST(Trilateration, AmlBeatsDosOnShortBaseline) {
  // Four anchors within a 1 m × 1 m × 0.6 m corner, target ~4 m away: the squared ranges of DoS amplify
  // the noise (its error grows with range/baseline), AML stays at the bound.
  const Anchors a = {V3(0, 0, 0), V3(1, 0, 0), V3(0, 1, 0), V3(0, 0, 0.6)};
  const V3 p(3.0, 2.5, 1.0);
  const double sigma = 0.02;
  const double e_aml = rmse(a, p, sigma, ge::TrilaterationMethod::kAml, 3000, 23);
  const double e_dos = rmse(a, p, sigma, ge::TrilaterationMethod::kDos, 3000, 23);
  const double e_ml = rmse(a, p, sigma, ge::TrilaterationMethod::kMl, 3000, 23);
  const double crb = ge::crbTraceSqrt(a, p, sigma);
  std::cout << "short baseline: RMSE AML " << e_aml << " DoS " << e_dos << " ML " << e_ml << " CRB " << crb << "\n";
  RecordProperty("short_baseline_aml_rmse_m", num(e_aml));
  RecordProperty("short_baseline_dos_rmse_m", num(e_dos));
  RecordProperty("short_baseline_ml_rmse_m", num(e_ml));
  EXPECT_LT(e_aml, 0.7 * e_dos);
  EXPECT_LT(std::abs(e_aml / crb - 1.0), 0.10);
  EXPECT_LT(std::abs(e_aml / e_ml - 1.0), 0.05);
}

TEST(RangeQcqp, HardCaseReturnsBothMirrors) {
  // p-block with an exactly null z direction (planar): the minimiser is a mirror pair.
  Eigen::Matrix4d Q = Eigen::Matrix4d::Zero();
  Q(0, 0) = 2.0; Q(1, 1) = 1.0; Q(3, 3) = 3.0; Q(0, 3) = Q(3, 0) = 0.3;
  const V3 pt(1.0, -0.5, 0.7);
  const double d = pt.norm();
  // c so that s = (pt, 0) is the unconstrained minimiser: c = Q s.
  Eigen::Vector4d s;
  s << pt, 0.0;
  const Eigen::Vector4d c = Q * s;
  const double e = s.dot(Q * s);
  const auto sol = ge::solveRangeQcqp(Q, c, e, d);
  ASSERT_TRUE(sol.ok);
  EXPECT_TRUE(sol.hard_case);
  EXPECT_NEAR(sol.cost, 0.0, 1e-9);
  EXPECT_LT((sol.p_m.head<2>() - pt.head<2>()).norm(), 1e-9);
  EXPECT_NEAR(std::abs(sol.p_m.z()), 0.7, 1e-9);
  EXPECT_NEAR(sol.mirror_p_m.z(), -sol.p_m.z(), 1e-9);
}

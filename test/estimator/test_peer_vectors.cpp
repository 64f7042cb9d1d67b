// The recursion of Eqs. 27–31 against the authors' objective on a synthetic flight
// (the peer-vectors data set: Q, c, e at four headings after every step).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

#include "estimator/csv_io.hpp"
#include "estimator/pose_estimator.hpp"
#include "shared_dir.hpp"

namespace ge = glint::estimator;

namespace {

struct QceRow {
  int step;
  double psi_deg;
  Eigen::Matrix4d Q;
  Eigen::Vector4d c;
  double e;
};

std::vector<QceRow> readQce(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);
  std::vector<QceRow> rows;
  while (std::getline(in, line)) {
    const auto f = ge::splitCsvLine(line);
    if (f.size() != 23) continue;
    QceRow r;
    r.step = std::stoi(f[0]);
    r.psi_deg = std::stod(f[1]);
    for (int k = 0; k < 16; ++k) r.Q(k / 4, k % 4) = std::stod(f[2 + k]);
    for (int k = 0; k < 4; ++k) r.c(k) = std::stod(f[18 + k]);
    r.e = std::stod(f[22]);
    rows.push_back(r);
  }
  return rows;
}

}  // namespace

TEST(PeerVectors, RecursionMatchesAuthorsObjective) {
  const auto dir = glint::test::sharedDir() / "data" / "peer-vectors";
  if (!std::filesystem::exists(dir / "qce.csv") || !std::filesystem::exists(dir / "flight.csv"))
    GTEST_SKIP() << "peer vectors not found under " << dir << " (set GLINT_SHARED_DIR)";
  std::ifstream fin(dir / "flight.csv");
  const auto steps = ge::readPoseCsv(fin);
  const auto rows = readQce(dir / "qce.csv");
  ASSERT_GT(steps.size(), 100u);
  ASSERT_GT(rows.size(), 400u);
  std::map<int, std::vector<QceRow>> by_step;
  for (const auto& r : rows) by_step[r.step].push_back(r);

  ge::PairwiseParams params;
  params.tau_s = 15.0;
  params.outlier_gate_sigma = 0.0;  // the reference has no gate
  ge::AmlPoseEstimator est(params);
  double worst = 0.0;
  int compared = 0;
  for (size_t k = 0; k < steps.size(); ++k) {
    std::string why;
    ASSERT_TRUE(est.update(steps[k], &why)) << why;
    const auto it = by_step.find(static_cast<int>(k));
    if (it == by_step.end()) continue;
    for (const auto& r : it->second) {
      const ge::HeadingObjective o = est.objectiveAt(r.psi_deg * M_PI / 180.0);
      const double qs = r.Q.cwiseAbs().maxCoeff(), cs = std::max(r.c.cwiseAbs().maxCoeff(), 1e-300);
      const double rel = std::max({(o.Q - r.Q).cwiseAbs().maxCoeff() / qs,
                                   (o.c - r.c).cwiseAbs().maxCoeff() / cs,
                                   std::abs(o.e - r.e) / std::max(std::abs(r.e), 1e-300)});
      worst = std::max(worst, rel);
      ++compared;
    }
  }
  EXPECT_EQ(compared, static_cast<int>(rows.size()));
  EXPECT_LT(worst, 1e-9) << "max relative difference of Q, c, e over all steps and headings";
  {
    std::ostringstream os;
    os << worst;
    RecordProperty("worst_relative_difference", os.str());
    std::cout << "worst relative difference to the reference Q, c, e: " << worst << "\n";
  }

  // The reference's minimiser at ψ = 89° at t = 20 s, and the full solve.
  const ge::RangeQcqpSolution at89 = est.solveAt(89.0 * M_PI / 180.0);
  ASSERT_TRUE(at89.ok);
  EXPECT_NEAR(at89.p_m.x(), -3.395536, 2e-6);
  EXPECT_NEAR(at89.p_m.y(), -0.511854, 2e-6);
  EXPECT_NEAR(at89.p_m.z(), 0.340259, 2e-6);
  EXPECT_NEAR(at89.cost, 1.163805, 2e-6);
  const ge::PoseEstimate full = est.estimate();
  ASSERT_TRUE(full.valid);
  EXPECT_LE(full.cost, 1.163805 + 1e-6);  // refinement may only go lower
  EXPECT_NEAR(full.yaw_rad * 180.0 / M_PI, 89.0, 1.0);
  // Truth at t = 20 s: p = (−3.408991, −0.477299, 0.280758), heading 89°.
  EXPECT_LT((full.p_m - Eigen::Vector3d(-3.408991, -0.477299, 0.280758)).norm(), 0.15);
}

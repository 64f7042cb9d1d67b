// swarm/eval_dataset.cpp: summary.json's dataset section (null for a simulated run; mocap-derived
// or dataset odometry; unobserved heights make the run planar), the per-pair section (planar: no
// vertical MAE; non-finite figures as null), and the robust-range counts parsed from the
// estimators' heartbeat details (a replay's own count wins over the recorded live one; a detail
// that does not parse is skipped) with their totals.
#include <gtest/gtest.h>

#include <limits>

#include "swarm/eval_dataset.hpp"

using namespace glint::eval;

namespace {
glint::status_t status(const std::string& detail) {
  glint::status_t s{};
  s.detail = detail;
  return s;
}
}  // namespace

TEST(EvalDataset, SimulatedRunHasNoDatasetAndIsNotPlanar) {
  EXPECT_TRUE(datasetJson(std::nullopt).is_null());
  EXPECT_FALSE(planarRun(std::nullopt));
}

TEST(EvalDataset, ImportedRun) {
  glint::dataset_info_t info{};
  info.format = "tiers";
  info.source = "/data/tiers/run1";
  info.odometry_kind = glint::dataset_info_t::ODOMETRY_DATASET;
  info.odometry = "wheel odometry";
  info.odometry_noise_mps = 0.0;
  info.height_kind = glint::dataset_info_t::HEIGHT_UNOBSERVED;
  info.height = "ground robots";
  info.note = "  12  rows\n";
  EXPECT_TRUE(planarRun(info));
  auto j = datasetJson(info);
  EXPECT_EQ(j["format"], "tiers");
  EXPECT_EQ(j["source"], "/data/tiers/run1");
  EXPECT_EQ(j["odometry"], "dataset odometry");
  EXPECT_EQ(j["mocap_derived_odometry"], false);
  EXPECT_EQ(j["odometry_detail"], "wheel odometry");
  EXPECT_EQ(j["heights"], "unobserved");
  EXPECT_EQ(j["height_detail"], "ground robots");
  EXPECT_EQ(j["vertical_error"].get<std::string>().rfind("not observable", 0), 0u);
  EXPECT_EQ(j["import_counts"], "  12  rows\n");
  info.odometry_kind = glint::dataset_info_t::ODOMETRY_MOCAP_DERIVED;
  info.odometry_noise_mps = 0.05;
  info.height_kind = glint::dataset_info_t::HEIGHT_MEASURED;
  EXPECT_FALSE(planarRun(info));
  j = datasetJson(info);
  EXPECT_EQ(j["odometry"], "mocap-derived odometry");
  EXPECT_EQ(j["mocap_derived_odometry"], true);
  EXPECT_EQ(j["odometry_noise_mps"], 0.05);
  EXPECT_EQ(j["heights"], "measured");
  EXPECT_EQ(j["vertical_error"], "reported");
}

TEST(EvalDataset, PerPairSection) {
  PairFigures p;
  p.observer = 1;
  p.target = 4;
  p.estimates = 10;
  p.t_first_s = 0.5;
  p.t_last_s = 9.5;
  p.median_m = 0.2;
  p.mean_m = std::numeric_limits<double>::quiet_NaN();
  p.median_second_half_m = 0.15;
  p.heading_median_deg = 3.0;
  p.heading_mean_deg = 4.0;
  p.mae_m = Eigen::Vector3d(0.1, 0.2, 0.3);
  auto j = perPairJson({p}, "uwb", 5.0, false);
  EXPECT_EQ(j["source"], "uwb");
  EXPECT_EQ(j["second_half_from_s"], 5.0);
  EXPECT_EQ(j["error"], "3-D |err| (Eq. 33)");
  ASSERT_EQ(j["pairs"].size(), 1u);
  const auto& q = j["pairs"][0];
  EXPECT_EQ(q["observer"], 1);
  EXPECT_EQ(q["target"], 4);
  EXPECT_EQ(q["estimates"], 10);
  EXPECT_EQ(q["relative_error_median_m"], 0.2);
  EXPECT_TRUE(q["relative_error_mean_m"].is_null());
  EXPECT_EQ(q["relative_error_median_second_half_m"], 0.15);
  EXPECT_TRUE(q["relative_error_mean_second_half_m"].is_null());  // unset
  EXPECT_EQ(q["mae_m"], nlohmann::json({0.1, 0.2, 0.3}));
  j = perPairJson({p}, "fused", 5.0, true);
  EXPECT_EQ(j["error"], "horizontal |err_xy| (heights unobserved)");
  EXPECT_EQ(j["pairs"][0]["mae_m"], nlohmann::json({0.1, 0.2, nullptr}));
  EXPECT_TRUE(perPairJson({}, "uwb", 0, false)["pairs"].empty());
}

TEST(EvalDataset, RobustCountsFromHeartbeats) {
  std::map<std::string, glint::status_t> last;
  last["STATUS_ESTIMATOR_0"] = status("ok; ranges down-weighted 5/100 (joint), gated 2/50 (pairwise)");
  last["STATUS_ESTIMATOR_1"] = status("ranges down-weighted 7/200 (joint), gated 1/60");
  last["STATUS_REPLAY_ESTIMATOR_1"] = status("ranges down-weighted 9/210 (joint), gated 3/61");  // wins
  last["STATUS_ESTIMATOR_2"] = status("ranges down-weighted x/200 (joint), gated 1/60");     // does not parse
  last["STATUS_AGENT_0"] = status("ranges down-weighted 1000/1000 (joint), gated 1000/1000");  // not an estimator
  const auto j = robustJson(last);
  EXPECT_EQ(j["joint_downweighted"], 5 + 9);
  EXPECT_EQ(j["joint_ranges"], 100 + 210);
  EXPECT_EQ(j["pairwise_gated"], 2 + 3);
  EXPECT_EQ(j["pairwise_ranges"], 50 + 61);
  ASSERT_EQ(j["per_estimator"].size(), 2u);
  EXPECT_EQ(j["per_estimator"]["0"]["channel"], "STATUS_ESTIMATOR_0");
  EXPECT_EQ(j["per_estimator"]["1"]["channel"], "STATUS_REPLAY_ESTIMATOR_1");
  EXPECT_EQ(j["per_estimator"]["1"]["joint_downweighted"], 9);
  EXPECT_FALSE(j["per_estimator"].contains("2"));
  const auto none = robustJson({});
  EXPECT_EQ(none["joint_ranges"], 0);
  EXPECT_TRUE(none["per_estimator"].empty());
}

// glint-eval's sections for imported datasets and robust estimation (summary.json):
//   "dataset": what the log was imported from (the DATASET message of glint-import): format,
//              source, "mocap-derived odometry" or the dataset's own, whether heights were measured;
//   "per_pair": the primary source's figures per (observer, target) (eval_pairs.hpp), horizontal
//              only when the heights were not measured (ground robots);
//   "robust_ranges": per estimator and in total, the ranges down-weighted by the joint
//              refinement and gated by the pairwise estimators (their STATUS_ESTIMATOR_<i> detail).
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include <glint/dataset_info_t.hpp>
#include <glint/status_t.hpp>
#include <nlohmann/json.hpp>

#include "swarm/eval_pairs.hpp"

namespace glint::eval {

// Heights not measured: vertical errors rest on nothing.
bool planarRun(const std::optional<glint::dataset_info_t>& info);
nlohmann::json datasetJson(const std::optional<glint::dataset_info_t>& info);
nlohmann::json perPairJson(const std::vector<PairFigures>& pairs, const std::string& source, double half_s, bool planar);
nlohmann::json robustJson(const std::map<std::string, glint::status_t>& last_status);

}  // namespace glint::eval

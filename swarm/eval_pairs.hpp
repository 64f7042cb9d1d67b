// Per-pair figures of a run, for recorded datasets as for simulated runs: for each (observer,
// target) of one source, the relative error (Eq. 33) over the whole run and its second half
// (median and mean), the heading error and the per-axis mean absolute error in L_observer.
// Planar runs (ground robots, heights not measured) report the horizontal error only: the
// vertical one rests on no measurement. No LCM.
#pragma once

#include <optional>
#include <vector>

#include <Eigen/Core>

#include "swarm/eval.hpp"

namespace glint::eval {

struct PairFigures {
  int observer = -1, target = -1;
  int estimates = 0;
  double t_first_s = 0.0, t_last_s = 0.0;
  double median_m = 0.0, mean_m = 0.0;             // |error|, horizontal only when planar
  std::optional<double> median_second_half_m, mean_second_half_m;  // t >= half_s
  double heading_median_deg = 0.0, heading_mean_deg = 0.0;
  Eigen::Vector3d mae_m = Eigen::Vector3d::Zero(); // per axis, L_observer (z meaningless when planar)
};

// half_s: where the second half starts (t_s of the errors: since the run's t0).
std::vector<PairFigures> pairFigures(const std::vector<EstimateError>& errors, Source source, double half_s, bool planar);

double medianOf(std::vector<double> v);  // nan for an empty vector

}  // namespace glint::eval

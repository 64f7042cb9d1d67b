#include "swarm/eval_pairs.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>

namespace glint::eval {

double medianOf(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  const size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(m), v.end());
  const double hi = v[m];
  if (v.size() % 2 == 1) return hi;
  return 0.5 * (hi + *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(m)));
}

namespace {
double meanOf(const std::vector<double>& v) {
  return v.empty() ? std::numeric_limits<double>::quiet_NaN() : std::accumulate(v.begin(), v.end(), 0.0) / v.size();
}
}  // namespace

std::vector<PairFigures> pairFigures(const std::vector<EstimateError>& errors, Source source, double half_s, bool planar) {
  struct Acc {
    std::vector<double> err, err_late, heading;
    Eigen::Vector3d abs_sum = Eigen::Vector3d::Zero();
    double t_first = std::numeric_limits<double>::infinity(), t_last = -std::numeric_limits<double>::infinity();
  };
  std::map<std::pair<int, int>, Acc> acc;
  for (const auto& e : errors) {
    if (e.source != source) continue;
    Acc& a = acc[{e.observer, e.target}];
    const double err = planar ? e.err_world_m.head<2>().norm() : e.err_norm_m;
    a.err.push_back(err);
    if (e.t_s >= half_s) a.err_late.push_back(err);
    a.heading.push_back(e.heading_err_deg);
    a.abs_sum += e.err_local_m.cwiseAbs();
    a.t_first = std::min(a.t_first, e.t_s);
    a.t_last = std::max(a.t_last, e.t_s);
  }
  std::vector<PairFigures> out;
  for (const auto& [pair, a] : acc) {
    PairFigures f;
    f.observer = pair.first;
    f.target = pair.second;
    f.estimates = static_cast<int>(a.err.size());
    f.t_first_s = a.t_first;
    f.t_last_s = a.t_last;
    f.median_m = medianOf(a.err);
    f.mean_m = meanOf(a.err);
    if (!a.err_late.empty()) {
      f.median_second_half_m = medianOf(a.err_late);
      f.mean_second_half_m = meanOf(a.err_late);
    }
    f.heading_median_deg = medianOf(a.heading);
    f.heading_mean_deg = meanOf(a.heading);
    f.mae_m = a.abs_sum / static_cast<double>(a.err.size());
    out.push_back(f);
  }
  return out;
}

}  // namespace glint::eval

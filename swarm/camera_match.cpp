#include "swarm/camera_match.hpp"

#include <Eigen/Geometry>

#include <cmath>
#include <tuple>

#include "geometry/line_of_sight.hpp"

namespace glint::eval {

void AxisConsistency::add(const EstimateError& e) {
  if (!e.has_cov || !e.cov_m2.allFinite() || !e.err_local_m.allFinite()) return;
  const Eigen::Matrix3d F = geometry::lineOfSightBasis(e.true_local_m);
  const Eigen::Vector3d e_los = F.transpose() * e.err_local_m;
  const Eigen::Matrix3d P_los = F.transpose() * e.cov_m2 * F;
  for (int a = 0; a < 3; ++a)
    if (!(e.cov_m2(a, a) > 0.0) || !(P_los(a, a) > 0.0)) return;
  for (int a = 0; a < 3; ++a) {
    local_(a) += e.err_local_m(a) * e.err_local_m(a) / e.cov_m2(a, a);
    los_(a) += e_los(a) * e_los(a) / P_los(a, a);
  }
  ++n_;
}

MatchedComparison compareMatched(const std::vector<EstimateError>& errors) {
  using Key = std::tuple<int64_t, int, int>;  // message, observer, target
  std::map<Key, std::map<Source, const EstimateError*>> by_key;
  for (const auto& e : errors) {
    if (e.source != Source::kUwb && e.source != Source::kReflection && e.source != Source::kFused) continue;
    by_key[{e.msg_utime, e.observer, e.target}][e.source] = &e;
  }
  MatchedComparison out;
  std::map<Source, NeesAccumulator> nees;
  for (const auto& [key, group] : by_key) {
    if (group.size() != 3) continue;
    ++out.samples;
    for (const auto& [source, e] : group) {
      MatchedSource& m = out.sources[source];
      m.mae_m += e->err_local_m.cwiseAbs();
      m.axes.add(*e);
      if (e->has_cov) nees[source].add(e->err_local_m, e->cov_m2);
    }
  }
  for (auto& [source, m] : out.sources) {
    m.mae_m /= out.samples;
    m.mae_norm_m = m.mae_m.norm();
    m.nees = nees[source].stats();
  }
  return out;
}

}  // namespace glint::eval

#include "controller/formation_controller.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "geometry/rotation.hpp"

namespace glint::controller {

namespace {

using geometry::rotZ;

Eigen::Vector3d mean(const std::vector<Eigen::Vector3d>& v) {
  Eigen::Vector3d m = Eigen::Vector3d::Zero();
  for (const auto& x : v) m += x;
  return v.empty() ? m : Eigen::Vector3d(m / static_cast<double>(v.size()));
}

}  // namespace

const char* toString(CommandMode mode) {
  switch (mode) {
    case CommandMode::kFollow: return "follow";
    case CommandMode::kLeaderHold: return "leader-hold";
    case CommandMode::kHover: return "hover";
  }
  return "unknown";
}

YawFit fitFormationYaw(const std::vector<Eigen::Vector3d>& points_own_m,
                       const std::vector<Eigen::Vector3d>& targets_formation_m) {
  if (points_own_m.size() != targets_formation_m.size()) {
    throw std::invalid_argument("fitFormationYaw: point sets differ in size");
  }
  const Eigen::Vector3d pm = mean(points_own_m), fm = mean(targets_formation_m);
  // Cross-covariance terms of the centred horizontal point sets: the optimal yaw is the angle of
  // sum f' * conj... written out: atan2(sum f'x p'y - f'y p'x, sum f'x p'x + f'y p'y).
  double s_cross = 0.0, s_dot = 0.0, scale = 0.0;
  for (std::size_t k = 0; k < points_own_m.size(); ++k) {
    const Eigen::Vector3d p = points_own_m[k] - pm, f = targets_formation_m[k] - fm;
    s_cross += f.x() * p.y() - f.y() * p.x();
    s_dot += f.x() * p.x() + f.y() * p.y();
    scale += f.head<2>().squaredNorm() + p.head<2>().squaredNorm();
  }
  YawFit fit;
  fit.degenerate = std::hypot(s_cross, s_dot) <= 1e-12 * std::max(scale, 1e-300);
  fit.yaw_rad = fit.degenerate ? 0.0 : std::atan2(s_cross, s_dot);
  fit.cost_m2 = alignmentCost(points_own_m, targets_formation_m, fit.yaw_rad);
  return fit;
}

double alignmentCost(const std::vector<Eigen::Vector3d>& points_own_m,
                     const std::vector<Eigen::Vector3d>& targets_formation_m, double yaw_rad) {
  const Eigen::Vector3d pm = mean(points_own_m), fm = mean(targets_formation_m);
  double cost = 0.0;
  for (std::size_t k = 0; k < points_own_m.size() && k < targets_formation_m.size(); ++k) {
    const Eigen::Vector3d r = (points_own_m[k] - pm) - rotZ(yaw_rad, targets_formation_m[k] - fm);
    cost += r.head<2>().squaredNorm();
  }
  return cost;
}

Eigen::Vector3d targetDisplacement(const std::vector<Eigen::Vector3d>& rel_positions_m,
                                   const std::vector<Eigen::Vector3d>& target_deltas_m,
                                   double yaw_rad, const std::vector<double>& weights) {
  if (rel_positions_m.empty() || rel_positions_m.size() != target_deltas_m.size() ||
      (!weights.empty() && weights.size() != rel_positions_m.size())) {
    throw std::invalid_argument("targetDisplacement: need matching, non-empty inputs");
  }
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double total = 0.0;
  for (std::size_t j = 0; j < rel_positions_m.size(); ++j) {
    const double w = weights.empty() ? 1.0 : weights[j];
    sum += w * (rel_positions_m[j] - rotZ(yaw_rad, target_deltas_m[j]));
    total += w;
  }
  return sum / total;
}

Eigen::Vector3d saturateNorm(const Eigen::Vector3d& v, double limit_mps) {
  if (!v.allFinite() || !(limit_mps >= 0.0)) return Eigen::Vector3d::Zero();
  const double n = v.stableNorm();  // no overflow for huge components
  if (n <= limit_mps) return v;
  return v * (limit_mps / n);
}

FormationController::FormationController(int self_id, ControllerParams params)
    : self_id_(self_id), params_(params) {
  if (!(params_.v_sat_mps >= 0.0) || !std::isfinite(params_.v_sat_mps) ||
      !std::isfinite(params_.k_xy_1ps) || !std::isfinite(params_.k_z_1ps) ||
      !(params_.estimate_timeout_s > 0.0) ||
      (params_.leader_weight && (!(*params_.leader_weight > 0.0) || !std::isfinite(*params_.leader_weight)))) {
    throw std::invalid_argument("FormationController: invalid parameters");
  }
}

void FormationController::setShape(const FormationShape& shape) {
  shape_ = shape;
  has_shape_ = true;
}

VelocityCommand FormationController::hover(std::string reason) const {
  VelocityCommand cmd;
  cmd.mode = CommandMode::kHover;
  cmd.reason = std::move(reason);
  return cmd;
}

Eigen::Vector3d FormationController::applyGains(const Eigen::Vector3d& dp) const {
  return saturateNorm(Eigen::Vector3d(params_.k_xy_1ps * dp.x(), params_.k_xy_1ps * dp.y(),
                                      params_.k_z_1ps * dp.z()),
                      params_.v_sat_mps);
}

VelocityCommand FormationController::compute(int64_t now_utime,
                                             const std::vector<NeighbourEstimate>& estimates,
                                             const std::optional<Eigen::Vector3d>& own_position_m) {
  if (!has_shape_) return hover("no formation shape");
  const auto self_it = shape_.offsets_m.find(self_id_);
  if (self_it == shape_.offsets_m.end()) {
    return hover("agent " + std::to_string(self_id_) + " is not in the formation shape");
  }
  for (const auto& [id, f] : shape_.offsets_m) {
    if (!f.allFinite() || f.stableNorm() > params_.max_estimate_range_m) {
      return hover("formation offset of agent " + std::to_string(id) + " is not finite or too large");
    }
  }

  if (isLeader()) {
    VelocityCommand cmd;
    cmd.mode = CommandMode::kLeaderHold;
    if (params_.leader_hold_position && own_position_m) {
      if (!own_position_m->allFinite()) return hover("leader: non-finite own position");
      if (!anchor_m_) anchor_m_ = *own_position_m;
      cmd.displacement_m = *anchor_m_ - *own_position_m;
      cmd.vel_mps = applyGains(cmd.displacement_m);
    }
    return cmd;  // zero command: hold place (the velocity loop holds height too)
  }

  // Gather usable neighbours: in the shape, flagged valid, fresh; the newest per id.
  const auto timeout_us = static_cast<int64_t>(std::llround(params_.estimate_timeout_s * 1e6));
  std::map<int, const NeighbourEstimate*> use;
  int stale = 0;
  for (const auto& e : estimates) {
    if (e.id == self_id_ || !e.valid || shape_.offsets_m.count(e.id) == 0) continue;
    if (now_utime - e.utime > timeout_us) {
      ++stale;
      continue;
    }
    if (!e.rel_position_m.allFinite() || e.rel_position_m.stableNorm() > params_.max_estimate_range_m) {
      // A corrupt estimate means the estimator is broken: do not fly on the others either.
      VelocityCommand cmd = hover("non-finite or absurd estimate of agent " + std::to_string(e.id));
      cmd.neighbours_stale = stale;
      return cmd;
    }
    auto& slot = use[e.id];
    if (slot == nullptr || e.utime > slot->utime) slot = &e;
  }
  if (use.empty()) {
    VelocityCommand cmd = hover(stale > 0 ? "all estimates stale (" + std::to_string(stale) + ")"
                                          : "no usable estimate");
    cmd.neighbours_stale = stale;
    return cmd;
  }

  // Yaw alignment over self (origin, target f_i) and the neighbours it sees.
  const Eigen::Vector3d& f_self = self_it->second;
  std::vector<Eigen::Vector3d> points{Eigen::Vector3d::Zero()}, targets{f_self};
  std::vector<Eigen::Vector3d> rel, deltas;
  std::vector<double> weights;
  const auto others = static_cast<double>(use.size() - use.count(shape_.leader_id));
  const double leader_weight = params_.leader_weight.value_or(std::max(1.0, others));
  for (const auto& [id, e] : use) {
    weights.push_back(id == shape_.leader_id ? leader_weight : 1.0);
    points.push_back(e->rel_position_m);
    targets.push_back(shape_.offsets_m.at(id));
    rel.push_back(e->rel_position_m);
    deltas.push_back(shape_.offsets_m.at(id) - f_self);
  }
  const YawFit fit = fitFormationYaw(points, targets);

  VelocityCommand cmd;
  cmd.mode = CommandMode::kFollow;
  cmd.formation_yaw_rad = fit.yaw_rad;
  cmd.neighbours_used = static_cast<int>(use.size());
  cmd.neighbours_stale = stale;
  cmd.displacement_m = targetDisplacement(rel, deltas, fit.yaw_rad, weights);
  cmd.vel_mps = applyGains(cmd.displacement_m);
  if (!cmd.vel_mps.allFinite() || !cmd.displacement_m.allFinite()) return hover("non-finite command");
  return cmd;
}

}  // namespace glint::controller

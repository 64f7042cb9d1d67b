// Leader-anchored formation controller (paper 001, Sec. III-D, Eq. 32). No middleware here.
//
// Frames: L_i is this agent's own gravity-aligned odometry frame (the only frame it knows);
// F is the formation frame in which the target shape is given. T*_{L_i F} is a yaw rotation.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace glint::controller {

struct FormationShape {
  int leader_id = 0;
  std::map<int, Eigen::Vector3d> offsets_m;  // per agent id, frame F, leader-relative (leader: 0)
};

struct NeighbourEstimate {
  int id = -1;
  Eigen::Vector3d rel_position_m = Eigen::Vector3d::Zero();  // neighbour minus self, frame L_i
  int64_t utime = 0;   // µs, message time the estimate refers to
  bool valid = true;   // the estimator's own flag (e.g. not yet converged -> false)
  double age_s = 0.0;  // message time from the neighbour's last measurement to utime, s
};

struct ControllerParams {
  double k_xy_1ps = 1.0;             // horizontal gain (paper)
  double k_z_1ps = 0.5;              // vertical gain (paper)
  double v_sat_mps = 0.3;            // limit on the NORM of the 3-D command (paper)
  double estimate_timeout_s = 1.0;   // older estimates are ignored; none left -> hover
  double max_estimate_range_m = 1000.0;  // farther (or non-finite) estimates are treated as corrupt
  bool leader_hold_position = false; // leader: P-control to an anchor if its own position is given
  // Weight of the leader's term in Eq. 32 relative to each other neighbour's (1 = the paper).
  // With the paper's equal weights the swarm as a whole follows the leader with the time constant
  // (n-1)/k_xy for n neighbours in use, so a leader drifting at v (its own odometry's bias) leaves
  // the formation v (n-1)/k_xy behind it: 0.2-0.3 m at 20 aircraft. Unset (the default): the
  // leader weighs as much as all the others in use together, which makes it 2/k_xy at any size.
  std::optional<double> leader_weight;
};

enum class CommandMode { kFollow, kLeaderHold, kHover };
const char* toString(CommandMode mode);

struct VelocityCommand {
  Eigen::Vector3d vel_mps = Eigen::Vector3d::Zero();  // frame L_i; always finite, |v| <= v_sat
  CommandMode mode = CommandMode::kHover;
  std::string reason;                 // why it hovers (empty when following or leading)
  double formation_yaw_rad = 0.0;     // yaw of T*_{L_i F} (0 when not computed)
  Eigen::Vector3d displacement_m = Eigen::Vector3d::Zero();  // Δp*_i of Eq. 32, frame L_i
  int neighbours_used = 0;
  int neighbours_stale = 0;
  bool hovering() const { return mode == CommandMode::kHover; }
};

struct YawFit {
  double yaw_rad = 0.0;    // Rz(yaw) maps F into L_i
  double cost_m2 = 0.0;    // sum of squared horizontal residuals after centring
  bool degenerate = false; // all points coincide: any yaw fits, yaw_rad = 0
};

// Closed-form 2-D Procrustes (Kabsch with a yaw-only rotation): the yaw minimising
//   sum_k || (p_k - mean p) - Rz(yaw) (f_k - mean f) ||^2   (horizontal parts)
// with p_k in L_i and f_k in F, paired by index. Both vectors must have the same size.
YawFit fitFormationYaw(const std::vector<Eigen::Vector3d>& points_own_m,
                       const std::vector<Eigen::Vector3d>& targets_formation_m);
// The cost above at a given yaw (for checks and brute-force comparisons).
double alignmentCost(const std::vector<Eigen::Vector3d>& points_own_m,
                     const std::vector<Eigen::Vector3d>& targets_formation_m, double yaw_rad);

// Eq. 32: argmin_dp 1/2 sum_j || d_ij - dp - Rz(yaw) (f_j - f_i) ||^2 = mean_j of the residuals.
// rel_positions_m[j] = d_ij (frame L_i), target_deltas_m[j] = f_j - f_i (frame F). Non-empty.
// weights (optional, one per neighbour, > 0) turn the mean into a weighted mean.
Eigen::Vector3d targetDisplacement(const std::vector<Eigen::Vector3d>& rel_positions_m,
                                   const std::vector<Eigen::Vector3d>& target_deltas_m,
                                   double yaw_rad, const std::vector<double>& weights = {});

// v scaled down to norm <= limit_mps (direction kept; overflow-safe). Non-finite in -> zero.
Eigen::Vector3d saturateNorm(const Eigen::Vector3d& v, double limit_mps);

class FormationController {
 public:
  explicit FormationController(int self_id, ControllerParams params = ControllerParams{});

  // The target shape; may change at any time during a run (takes effect on the next compute).
  void setShape(const FormationShape& shape);
  bool hasShape() const { return has_shape_; }
  const FormationShape& shape() const { return shape_; }
  bool isLeader() const { return has_shape_ && shape_.leader_id == self_id_; }
  int selfId() const { return self_id_; }
  const ControllerParams& params() const { return params_; }

  // One control step at message time now_utime. Followers: yaw alignment over self (at the
  // origin) plus every fresh neighbour in the shape, then Eq. 32 and the gains, saturated.
  // Leader: zero command, or with leader_hold_position and own_position_m (own position in L_i,
  // e.g. integrated odometry with the measured height) a P-command back to the first position
  // seen. Hover (zero) whenever the inputs do not allow a safe command, with a reason.
  VelocityCommand compute(int64_t now_utime, const std::vector<NeighbourEstimate>& estimates,
                          const std::optional<Eigen::Vector3d>& own_position_m = std::nullopt);

  // Leader hold anchor (frame L_i); cleared -> the next own position becomes the anchor.
  void setLeaderAnchor(const Eigen::Vector3d& anchor_m) { anchor_m_ = anchor_m; }
  void resetLeaderAnchor() { anchor_m_.reset(); }

 private:
  VelocityCommand hover(std::string reason) const;
  Eigen::Vector3d applyGains(const Eigen::Vector3d& displacement_m) const;

  int self_id_;
  ControllerParams params_;
  FormationShape shape_;
  bool has_shape_ = false;
  std::optional<Eigen::Vector3d> anchor_m_;
};

}  // namespace glint::controller

#include "controller/controller_node.hpp"

#include <set>

#include <cmath>
#include <utility>

#include "sanity/message_checks.hpp"

namespace glint::controller {

bool sameShape(const FormationShape& a, const FormationShape& b) {
  if (a.leader_id != b.leader_id || a.offsets_m.size() != b.offsets_m.size()) return false;
  for (const auto& [id, off] : a.offsets_m) {
    auto it = b.offsets_m.find(id);
    if (it == b.offsets_m.end() || (it->second - off).norm() > 1e-9) return false;
  }
  return true;
}

namespace {

// The time gate's sources: the node hears one sender per channel (its own aircraft).
constexpr int kOdometrySource = 0, kPosesSource = 1;

ControllerParams withLeaderHold(const ControllerNodeOptions& options) {
  ControllerParams p = options.params;
  p.leader_hold_position = options.leader && options.leader_hold;
  return p;
}

}  // namespace

ControllerNode::ControllerNode(int self_id, ControllerNodeOptions options)
    : options_(std::move(options)), controller_(self_id, withLeaderHold(options_)), time_gate_(options_.time_gate),
      contact_(self_id, options_.silent_after_s, options_.leader_silent_after_s) {
  last_command_.reason = "no command yet";
}

std::vector<std::string> ControllerNode::onFormation(const glint::formation_t& msg, FormationUpdate* update) {
  if (update != nullptr) *update = FormationUpdate{};
  if (const char* why = sanity::check(msg); *why) return {why};
  if (msg.num_agents != static_cast<int>(msg.agent_id.size()) || msg.offset_m.size() != msg.agent_id.size())
    return {"formation with inconsistent counts"};
  FormationShape shape;
  shape.leader_id = options_.leader ? controller_.selfId() : msg.leader_id;
  for (int k = 0; k < msg.num_agents; ++k) {
    const Eigen::Vector3d offset(msg.offset_m[k][0], msg.offset_m[k][1], msg.offset_m[k][2]);  // frame F
    if (!offset.allFinite()) return {"formation offset not finite"};
    shape.offsets_m[msg.agent_id[k]] = offset;
  }
  if (update != nullptr) update->leader_mismatch = options_.leader && msg.leader_id != controller_.selfId();
  if (controller_.hasShape() && sameShape(controller_.shape(), shape)) return {};
  controller_.setShape(shape);
  if (update != nullptr) update->changed = true;
  return {};
}

std::vector<std::string> ControllerNode::onOdometry(const glint::odometry_t& msg, std::vector<glint::velocity_cmd_t>* out) {
  const Eigen::Vector3d vel_mps(msg.vel_mps[0], msg.vel_mps[1], msg.vel_mps[2]);  // frame L_i
  if (!vel_mps.allFinite() || !std::isfinite(msg.height_m)) return {"odometry not finite"};
  if (const char* why = sanity::check(msg); *why) return {why};
  if (msg.sender_id != selfId()) return {"odometry of another aircraft"};
  const auto t = checkTime(kOdometrySource, msg.utime);
  if (!t.ok()) return {t.reason};
  if (t.rebased()) first_odom_utime_ = last_odom_utime_ = next_leader_utime_ = -1;  // a new clock
  if (msg.utime <= last_odom_utime_) return {"odometry out of order"};
  if (first_odom_utime_ < 0) first_odom_utime_ = msg.utime;
  if (last_odom_utime_ >= 0) own_position_m_.head<2>() += vel_mps.head<2>() * ((msg.utime - last_odom_utime_) * 1e-6);
  own_position_m_.z() = msg.height_m;
  last_odom_utime_ = msg.utime;
  if (!options_.leader) return {};
  if (msg.utime < next_leader_utime_) return {};  // the leader commands at 10 Hz of message time
  next_leader_utime_ = msg.utime + 100000;
  const bool anchoring = (msg.utime - first_odom_utime_) * 1e-6 < options_.anchor_after_s;
  if (anchoring) controller_.resetLeaderAnchor();  // e.g. during take-off: anchor once it is up
  const auto cmd = controller_.compute(
      msg.utime, {}, options_.leader_hold ? std::optional<Eigen::Vector3d>(own_position_m_) : std::nullopt);
  const auto m = emit(cmd, msg.utime);
  if (out != nullptr) out->push_back(m);
  return {};
}

std::vector<std::string> ControllerNode::onRelativePoses(const glint::relative_poses_t& msg,
                                                         std::vector<glint::velocity_cmd_t>* out) {
  if (options_.leader) return {};
  if (const char* why = sanity::check(msg); *why) return {why};
  if (msg.sender_id != selfId()) return {"relative poses of another observer"};
  if (const auto t = checkTime(kPosesSource, msg.utime); !t.ok()) return {t.reason};
  // One estimate per neighbour: the fused one where there is one, else UWB (reflection and
  // marker-baseline poses see only what is in the camera's view).
  std::set<int> fused_valid;
  for (const auto& p : msg.poses)
    if (p.source == glint::relative_pose_t::SOURCE_FUSED && p.valid && !p.stale) fused_valid.insert(p.target_id);
  std::vector<NeighbourEstimate> estimates;
  for (const auto& p : msg.poses) {
    if (p.stale) continue;
    const bool fused = p.source == glint::relative_pose_t::SOURCE_FUSED;
    const bool uwb = p.source == glint::relative_pose_t::SOURCE_UWB;
    if (!fused && !uwb) continue;
    if (uwb && fused_valid.count(p.target_id) > 0) continue;
    NeighbourEstimate e;
    e.id = p.target_id;
    e.rel_position_m = Eigen::Vector3d(p.position_m[0], p.position_m[1], p.position_m[2]);  // frame L_i
    e.utime = p.utime;
    e.valid = p.valid;
    e.age_s = p.age_s;
    estimates.push_back(e);
  }
  if (msg.num_poses != static_cast<int>(msg.poses.size())) return {"inconsistent pose count"};
  const int leader = controller_.hasShape() ? controller_.shape().leader_id : -1;
  contact_.update(msg.utime, leader, &estimates);  // the silent ones leave the computation
  VelocityCommand cmd = controller_.compute(msg.utime, estimates);
  cmd.neighbours_stale += static_cast<int>(contact_.silentIds().size());
  if (contact_.leaderLost()) cmd = contact_.hover(cmd);
  const auto m = emit(cmd, msg.utime);
  if (out != nullptr) out->push_back(m);
  return {};
}

sanity::TimeCheck ControllerNode::checkTime(int source, int64_t utime) {
  return time_gate_.check(source, utime,
                          wall_clock_us_ && options_.time_gate.max_wall_skew_us > 0
                              ? std::optional<int64_t>(wall_clock_us_())
                              : std::nullopt);
}

glint::velocity_cmd_t ControllerNode::emit(const VelocityCommand& cmd, int64_t utime) {
  glint::velocity_cmd_t msg{};
  msg.utime = utime;
  msg.sender_id = controller_.selfId();
  msg.target_id = controller_.selfId();
  msg.mode = cmd.hovering() ? glint::velocity_cmd_t::MODE_HOVER : glint::velocity_cmd_t::MODE_VELOCITY;
  for (int a = 0; a < 3; ++a) msg.vel_mps[a] = cmd.vel_mps[a];  // frame L_i
  msg.yaw_rate_radps = 0.0;
  last_command_ = cmd;
  ++commands_;
  return msg;
}

}  // namespace glint::controller

// The formation controller of one aircraft as a message-in, messages-out node: decoded glint
// messages go in, the velocity commands to publish come out. No transport: glint-controller wraps
// it around the bus, glint-replay --controllers around a log — so live and replayed runs agree.
//
// Followers command from every REL_POSE_<id> (10 Hz); the leader holds its place from its own
// odometry (ODOM_<id>, commanding at 10 Hz of message time). The shape comes from FORMATION.
#pragma once

#include <glint/formation_t.hpp>
#include <glint/odometry_t.hpp>
#include <glint/relative_poses_t.hpp>
#include <glint/velocity_cmd_t.hpp>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "controller/formation_controller.hpp"
#include "controller/lost_contact.hpp"
#include "sanity/time_gate.hpp"

namespace glint::controller {

struct ControllerNodeOptions {
  bool leader = false;
  double anchor_after_s = 0.0;  // leader: message time after its first odometry before it anchors
  bool leader_hold = true;      // leader: P-control back to its anchor from integrated odometry
  ControllerParams params;      // leader_hold_position is set from leader && leader_hold
  // Per-source message-time checks on ODOM_<id> and REL_POSE_<id> (sanity/time_gate.hpp).
  sanity::TimeGateParams time_gate;
  // Lost aircraft (controller/lost_contact.hpp), on message time: a neighbour whose last
  // measurement is older than silent_after_s leaves the computation until it is heard again; a
  // follower that has heard its leader and then not for leader_silent_after_s hovers.
  double silent_after_s = 1.0;
  double leader_silent_after_s = 0.7;
};

// What a FORMATION message did.
struct FormationUpdate {
  bool changed = false;          // a new shape was set (the first one, or a different one)
  bool leader_mismatch = false;  // this node is the leader, but the message names another one
};

class ControllerNode {
 public:
  ControllerNode(int self_id, ControllerNodeOptions options);

  // Each returns why the input was refused (empty when accepted); *out (may be null) gets the
  // commands to publish on CMD_VEL_<self id>.
  std::vector<std::string> onFormation(const glint::formation_t& msg, FormationUpdate* update = nullptr);
  std::vector<std::string> onRelativePoses(const glint::relative_poses_t& msg, std::vector<glint::velocity_cmd_t>* out);
  std::vector<std::string> onOdometry(const glint::odometry_t& msg, std::vector<glint::velocity_cmd_t>* out);

  int selfId() const { return controller_.selfId(); }
  bool isLeader() const { return options_.leader; }
  const FormationController& controller() const { return controller_; }
  // The last command computed (hover before the first one).
  const VelocityCommand& lastCommand() const { return last_command_; }
  bool hasCommanded() const { return commands_ > 0; }
  // The receiver's wall clock for the time gate's optional wall check (live buses only; unset:
  // no wall check).
  void setWallClock(std::function<int64_t()> wall_clock_us) { wall_clock_us_ = std::move(wall_clock_us); }
  const sanity::TimeGate<int>& timeGate() const { return time_gate_; }
  // Who is silent, and whether the leader is lost (followers).
  const LostContact& contact() const { return contact_; }

 private:
  glint::velocity_cmd_t emit(const VelocityCommand& cmd, int64_t utime);
  sanity::TimeCheck checkTime(int source, int64_t utime);

  ControllerNodeOptions options_;
  FormationController controller_;
  Eigen::Vector3d own_position_m_ = Eigen::Vector3d::Zero();  // integrated odometry, L_i; z = height
  int64_t first_odom_utime_ = -1, last_odom_utime_ = -1, next_leader_utime_ = -1;  // µs
  VelocityCommand last_command_;
  int64_t commands_ = 0;
  sanity::TimeGate<int> time_gate_;  // sources: kOdometrySource, kPosesSource
  LostContact contact_;
  std::function<int64_t()> wall_clock_us_;
};

// True when both shapes have the same leader and the same offsets (within 1e-9 m).
bool sameShape(const FormationShape& a, const FormationShape& b);

}  // namespace glint::controller

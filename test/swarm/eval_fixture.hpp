// A tiny hand-built run for the glint-eval sources' tests (eval_log, eval_output, eval_summary):
// LCM log writing, and two agents standing still with known truth, so every figure can be
// computed by hand. Agent 0 at (0, 0, 1) m and agent 1 at (3, 4, 1) m in W, both odometry frames
// aligned with W (frame yaw 0); observer 0's estimates of 1 are (3.3, 4.4, 0) m, 0.1 rad: an
// error of (0.3, 0.4, 0) m, 0.5 m, and 0.1 rad of heading.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include <glint/relative_poses_t.hpp>
#include <glint/truth_t.hpp>

#include "swarm/eval.hpp"

namespace glint::eval::testing {

constexpr int64_t kT0 = 1700000000000000;  // µs: t_s counts from here (the first TRUTH)

inline void writeEvent(lcm::LogFile& log, const std::string& channel, int64_t utime, const std::vector<uint8_t>& bytes) {
  lcm::LogEvent event;
  event.eventnum = 0;
  event.timestamp = utime;
  event.channel = channel;
  event.datalen = static_cast<int32_t>(bytes.size());
  event.data = const_cast<uint8_t*>(bytes.data());
  ASSERT_EQ(log.writeEvent(&event), 0);
}

template <typename Msg>
void writeMsg(lcm::LogFile& log, const std::string& channel, const Msg& msg, int64_t record_utime = -1) {
  std::vector<uint8_t> bytes(static_cast<std::size_t>(msg.getEncodedSize()));
  ASSERT_GE(msg.encode(bytes.data(), 0, static_cast<int>(bytes.size())), 0);
  writeEvent(log, channel, record_utime >= 0 ? record_utime : msg.utime, bytes);
}

inline Eigen::Vector3d truePosition(int id) { return id == 0 ? Eigen::Vector3d(0, 0, 1) : Eigen::Vector3d(3, 4, 1); }

inline glint::truth_t truthMsg(int64_t utime) {
  glint::truth_t t{};
  t.utime = utime;
  t.sender_id = -1;
  t.num_agents = 2;
  for (int id = 0; id < 2; ++id) {
    const Eigen::Vector3d p = truePosition(id);
    t.agent_id.push_back(id);
    t.position_m.push_back({p.x(), p.y(), p.z()});
    t.vel_mps.push_back({0.0, 0.0, 0.0});
    t.yaw_rad.push_back(0.0);
    t.frame_yaw_rad.push_back(0.0);
  }
  return t;
}

// Observer 0's pose of 1, `off` from the truth's (3, 4, 0), heading 0.1 rad, covariance
// 0.25 m² on each position axis.
inline glint::relative_pose_t poseOf1(int64_t utime, const Eigen::Vector3d& off = Eigen::Vector3d(0.3, 0.4, 0.0)) {
  glint::relative_pose_t p{};
  p.utime = utime;
  p.sender_id = 0;
  p.target_id = 1;
  p.source = glint::relative_pose_t::SOURCE_UWB;
  p.valid = true;
  p.position_m[0] = 3.0 + off.x();
  p.position_m[1] = 4.0 + off.y();
  p.position_m[2] = 0.0 + off.z();
  p.yaw_rad = 0.1;
  for (int k = 0; k < 16; ++k) p.covariance[k] = 0.0;
  p.covariance[0] = p.covariance[5] = p.covariance[10] = 0.25;
  p.covariance[15] = 0.01;
  p.sources = glint::relative_pose_t::SOURCE_BIT_UWB;
  return p;
}

// The same run as structs: TRUTH at 10 Hz for 2 s (21 samples), estimates at 10 Hz from 0.02 s.
inline std::vector<TruthSample> truthSamples() {
  std::vector<TruthSample> out;
  for (int k = 0; k <= 20; ++k) {
    TruthSample s;
    s.utime = kT0 + 100000LL * k;
    for (int id = 0; id < 2; ++id) {
      AgentTruth a;
      a.position_m = truePosition(id);
      s.agents[id] = a;
    }
    out.push_back(s);
  }
  return out;
}

inline std::vector<Estimate> estimatesOf1(int n = 20) {
  std::vector<Estimate> out;
  for (int k = 0; k < n; ++k) {
    Estimate e;
    e.utime = e.msg_utime = kT0 + 20000 + 100000LL * k;  // t_s = 0.02 + 0.1 k: inside the 0.1 s bins
    e.observer = 0;
    e.target = 1;
    e.source = Source::kUwb;
    e.position_m = Eigen::Vector3d(3.3, 4.4, 0.0);
    e.yaw_rad = 0.1;
    e.has_cov = true;
    e.cov_m2 = 0.25 * Eigen::Matrix3d::Identity();
    out.push_back(e);
  }
  return out;
}

}  // namespace glint::eval::testing

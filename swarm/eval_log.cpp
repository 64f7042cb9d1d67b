#include "swarm/eval_log.hpp"

#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <glint/agent_state_t.hpp>
#include <glint/dataset_info_t.hpp>
#include <glint/formation_t.hpp>
#include <glint/relative_poses_t.hpp>
#include <glint/status_t.hpp>
#include <glint/truth_t.hpp>
#include <glint/velocity_cmd_t.hpp>

#include "runtime/identity.hpp"
#include "runtime/log_bus.hpp"
#include "runtime/signing.hpp"
#include "swarm/formation_message.hpp"
#include "swarm/truth_message.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
namespace ev = glint::eval;

namespace glint::eval {


// "REL_POSE_3" -> 3; nullopt for anything else.
std::optional<int> relPoseObserver(const std::string& channel) {
  static const std::string prefix = "REL_POSE_";
  if (channel.size() <= prefix.size() || channel.compare(0, prefix.size(), prefix) != 0) return std::nullopt;
  const std::string digits = channel.substr(prefix.size());
  if (digits.size() > 9 || !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    return std::nullopt;
  }
  return std::stoi(digits);
}

bool finiteAll(const double* v, int n) {
  for (int k = 0; k < n; ++k) {
    if (!std::isfinite(v[k])) return false;
  }
  return true;
}

void handleTruth(const glint::truth_t& msg, LogContents& log) {
  log.truth.push_back(ev::toTruthSample(msg));
}

void handleFormation(const glint::formation_t& msg, LogContents& log) {
  ev::FormationShape shape = ev::toFormationShape(msg);
  // The sim repeats its shape every second: keep only changes.
  if (!log.shapes.empty()) {
    const auto& prev = log.shapes.back();
    if (prev.leader_id == shape.leader_id && prev.offsets_m.size() == shape.offsets_m.size() &&
        std::equal(prev.offsets_m.begin(), prev.offsets_m.end(), shape.offsets_m.begin(),
                   [](const auto& a, const auto& b) { return a.first == b.first && a.second == b.second; })) {
      return;
    }
  }
  log.shapes.push_back(std::move(shape));
}

// relative_pose_t.sources as text: "uwb+reflection+range", "none".
std::string sourceBitsName(int bits) {
  static const std::pair<int, const char*> kBits[] = {{glint::relative_pose_t::SOURCE_BIT_UWB, "uwb"},
                                                      {glint::relative_pose_t::SOURCE_BIT_REFLECTION, "reflection"},
                                                      {glint::relative_pose_t::SOURCE_BIT_RANGE, "range"},
                                                      {glint::relative_pose_t::SOURCE_BIT_MARKER_BASELINE, "marker_baseline"}};
  std::string name;
  for (const auto& [bit, text] : kBits)
    if ((bits & bit) != 0) name += (name.empty() ? "" : "+") + std::string(text);
  return name.empty() ? "none" : name;
}

void handleRelPoses(int observer, const glint::relative_poses_t& msg, LogContents& log) {
  log.observers.insert(observer);
  for (const auto& pose : msg.poses) {
    ++log.poses_total;
    if (!pose.valid) {
      ++log.poses_invalid;
      continue;
    }
    if (pose.stale) {
      ++log.poses_stale;
      continue;
    }
    if (!finiteAll(pose.position_m, 3) || !std::isfinite(pose.yaw_rad)) {
      ++log.poses_non_finite;
      continue;
    }
    if (pose.target_id == observer) {
      ++log.poses_self;
      continue;
    }
    if (pose.source == glint::relative_pose_t::SOURCE_FUSED) ++log.fused_sources[sourceBitsName(pose.sources)];
    ev::Estimate est;
    est.utime = pose.utime > 0 ? pose.utime : msg.utime;  // the time the estimate refers to
    est.msg_utime = msg.utime;
    est.observer = observer;
    est.target = pose.target_id;
    est.source = ev::sourceFromCode(pose.source);
    est.position_m = Eigen::Vector3d(pose.position_m[0], pose.position_m[1], pose.position_m[2]);
    est.yaw_rad = pose.yaw_rad;
    if (finiteAll(pose.covariance, 16)) {
      est.has_cov = true;
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) est.cov_m2(r, c) = pose.covariance[4 * r + c];  // row-major 4x4
    }
    log.estimates.push_back(est);
  }
}

// The log read through the bus's log backend, the same path every process's input takes:
// malformed messages are counted per channel by the bus, corrupt records by the log reader.
bool readLog(const std::string& path, LogContents& log, std::string& error, const std::string& swarm_key_path,
             const std::string& permissions_path, bool output_times) {
  std::unique_ptr<glint::runtime::LogBus> bus;
  try {
    bus = std::make_unique<glint::runtime::LogBus>(glint::runtime::LogBusOptions{path, "", ""});
    if (!swarm_key_path.empty())
      glint::runtime::installSigning(*bus, glint::runtime::SwarmKey::fromFile(swarm_key_path), "glint-eval", 1);
    if (!permissions_path.empty())
      glint::runtime::installSigning(
          *bus, nullptr,
          std::make_shared<const glint::runtime::Permissions>(glint::runtime::Permissions::fromFile(permissions_path)),
          "glint-eval", 1);
  } catch (const std::exception& e) {
    error = e.what();
    return false;
  }
  bus->subscribe<glint::truth_t>("TRUTH", [&](const glint::truth_t& m, const std::string&) { handleTruth(m, log); }, 1);
  bus->subscribe<glint::formation_t>(
      "FORMATION", [&](const glint::formation_t& m, const std::string&) { handleFormation(m, log); }, 1);
  bus->subscribe<glint::relative_poses_t>(
      "REL_POSE_[0-9]+",
      [&](const glint::relative_poses_t& m, const std::string& channel) {
        if (const auto observer = relPoseObserver(channel)) handleRelPoses(*observer, m, log);
        log.output_utimes[channel].push_back(m.utime);
      },
      1);
  bus->subscribe<glint::dataset_info_t>(
      "DATASET", [&](const glint::dataset_info_t& m, const std::string&) { if (!log.dataset) log.dataset = m; }, 1);
  // When each process's output was on the bus (recovery after a kill: swarm/recovery.hpp); only
  // for a supervised run, so that other logs are decoded exactly as before.
  if (output_times) bus->subscribe<glint::agent_state_t>(
      "AGENT_STATE_[0-9]+", [&](const glint::agent_state_t& m, const std::string& c) { log.output_utimes[c].push_back(m.utime); }, 1);
  bus->subscribe<glint::status_t>(
      "STATUS_.*", [&](const glint::status_t& m, const std::string& channel) {
        log.last_status[channel] = m;
        if (channel.rfind("STATUS_MAVLINK_", 0) == 0) log.bridges.add(channel, m);
        log.radios.addStatus(channel, m);
      }, 1);
  bus->subscribe<glint::uwb_range_t>(
      "UWB_RANGE", [&](const glint::uwb_range_t& m, const std::string&) { log.radios.addRange(m); }, 1);
  // One subscription per channel: the commanded speeds (phases), and their times for recovery.
  bus->subscribe<glint::velocity_cmd_t>("CMD_VEL_[0-9]+", [&](const glint::velocity_cmd_t& m, const std::string& c) {
    if (output_times) log.output_utimes[c].push_back(m.utime);
    const double v = std::sqrt(m.vel_mps[0] * m.vel_mps[0] + m.vel_mps[1] * m.vel_mps[1] + m.vel_mps[2] * m.vel_mps[2]);
    if (std::isfinite(v)) log.commands.push_back({m.utime * 1e-6, m.sender_id, v, m.mode == glint::velocity_cmd_t::MODE_HOVER});
  }, 1);
  bus->run();
  log.events = bus->stats().events_in;
  log.messages = bus->stats().events_per_channel;
  log.bytes = bus->stats().bytes_per_channel;
  log.first_record_us = bus->stats().first_timestamp_us;
  log.last_record_us = bus->stats().last_timestamp_us;
  log.decode_errors = bus->decodeErrorsPerChannel();
  log.corrupt_records = bus->stats().corrupt_records;
  log.truncated_tail_bytes = bus->stats().truncated_tail_bytes;
  return true;
}

}  // namespace glint::eval

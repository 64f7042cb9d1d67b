#include "swarm/live_recovery.hpp"

#include <spdlog/spdlog.h>

#include <cmath>
#include <cstdio>

#include "swarm/formation_message.hpp"
#include "swarm/truth_message.hpp"
#include "swarm/restarts_summary.hpp"

namespace glint::swarm {

namespace ev = glint::eval;

void LiveRecovery::onTruth(const glint::truth_t& msg) {
  if (msg.num_agents < 0 || static_cast<size_t>(msg.num_agents) > msg.agent_id.size()) return;
  if (t0_utime_ < 0) t0_utime_ = msg.utime;
  truth_.push_back(ev::toTruthSample(msg));
}

void LiveRecovery::onFormation(const glint::formation_t& msg) {
  ev::FormationShape shape = ev::toFormationShape(msg);
  if (!shapes_.empty() && shapes_.back().leader_id == shape.leader_id && shapes_.back().offsets_m == shape.offsets_m)
    return;  // the simulator repeats its shape every second: keep the changes
  shapes_.push_back(std::move(shape));
}

// As glint-eval reads them: valid, fresh, finite poses of another aircraft.
void LiveRecovery::onRelPoses(int observer, const glint::relative_poses_t& msg, const std::string& channel) {
  outputSeen(channel, msg.utime);
  for (const auto& pose : msg.poses) {
    if (!pose.valid || pose.stale || pose.target_id == observer) continue;
    const Eigen::Vector3d p(pose.position_m[0], pose.position_m[1], pose.position_m[2]);
    if (!p.allFinite() || !std::isfinite(pose.yaw_rad)) continue;
    ev::Estimate est;
    est.utime = pose.utime > 0 ? pose.utime : msg.utime;
    est.observer = observer;
    est.target = pose.target_id;
    est.source = ev::sourceFromCode(pose.source);
    est.position_m = p;
    est.yaw_rad = pose.yaw_rad;
    estimates_.push_back(est);
  }
}

void LiveRecovery::onOutput(const std::string& channel, int64_t utime) { outputSeen(channel, utime); }

void LiveRecovery::outputSeen(const std::string& channel, int64_t utime) {
  if (!waiting_.empty() && t0_utime_ >= 0) {
    const auto it = waiting_.find(channel);
    const double t_s = (utime - t0_utime_) * 1e-6;
    if (it != waiting_.end() && t_s > it->second) {
      spdlog::info("{} back {:.2f} s after its kill", channel, t_s - it->second);
      waiting_.erase(it);
    }
  }
  output_utimes_[channel].push_back(utime);
}

void LiveRecovery::noteKill(const std::string& process, double at_s) {
  const size_t dash = process.rfind('-');
  if (dash == std::string::npos || process.rfind("glint-", 0) != 0) return;
  const std::string kind = process.substr(6, dash - 6), id = process.substr(dash + 1);
  const char* channel = kind == "estimator" ? "REL_POSE_" : kind == "agent" ? "AGENT_STATE_" : kind == "controller" ? "CMD_VEL_" : nullptr;
  if (channel) waiting_[channel + id] = at_s;
}

namespace {

std::string seconds(const nlohmann::json& v) {
  if (!v.is_number()) return "never";
  char b[32];
  std::snprintf(b, sizeof(b), "%.2f s", v.get<double>());
  return b;
}

}  // namespace

std::vector<std::string> LiveRecovery::summaryLines(const std::string& restarts_json) const {
  std::vector<std::string> lines;
  if (truth_.empty()) return lines;
  const ev::TruthTrack truth(truth_);
  const ev::RunReport report = ev::evaluateRun(truth, estimates_, shapes_, truth.firstUtime());
  const auto summary = ev::restartsSummary(restarts_json, output_utimes_, truth.firstUtime(), report);
  if (!summary.contains("recovery")) return lines;
  for (const auto& r : summary["recovery"]) {
    std::string line = "recovery of " + r.value("process", std::string("?")) + ": restarted after " +
                       seconds(r["restarted_after_s"]) + ", output back after " + seconds(r["output_back_after_s"]);
    if (r["valid_estimate_back_after_s"].is_number()) line += ", valid after " + seconds(r["valid_estimate_back_after_s"]);
    for (const auto& e : r["errors"]) {
      char ratio[32] = "-";
      if (e["ratio_before"].is_number()) std::snprintf(ratio, sizeof(ratio), "%.2f", e["ratio_before"].get<double>());
      line += "; error (" + e.value("what", std::string("?")) + ") within 10 % of the others' after " +
              seconds(e["back_after_s"]) + ", of its own level (x" + ratio + " before) after " +
              seconds(e["back_vs_before_after_s"]);
    }
    lines.push_back(line);
  }
  return lines;
}

}  // namespace glint::swarm

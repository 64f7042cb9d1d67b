#include "swarm/bridge_summary.hpp"

#include <algorithm>
#include <cstdlib>
#include <sstream>

namespace glint::swarm {

std::map<std::string, std::string> detailPairs(const std::string& detail) {
  std::map<std::string, std::string> out;
  std::istringstream words(detail.substr(0, detail.find(" | ")));
  std::string word;
  while (words >> word) {
    const auto eq = word.find('=');
    if (eq != std::string::npos && eq > 0) out[word.substr(0, eq)] = word.substr(eq + 1);
  }
  return out;
}

void BridgeSummary::add(const std::string& channel, const glint::status_t& status) {
  Bridge& b = bridges_[channel];
  ++b.heartbeats;
  b.last = detailPairs(status.detail);
  const auto bar = status.detail.find(" | ");
  b.last_notice = bar == std::string::npos ? "" : status.detail.substr(bar + 3);
  const auto state = b.last.find("state");
  if (state == b.last.end()) return;
  ++b.states[state->second];
  const bool streaming = state->second != "waiting" && state->second != "lost";
  const auto hz = b.last.find("setpoint_hz");
  // The first heartbeats cover the start (no previous totals, the link not yet up); the stopping
  // one the end.
  if (streaming && hz != b.last.end() && status.uptime_s >= 2.5 && status.state != glint::status_t::STATE_STOPPING)
    b.setpoint_hz.push_back(std::strtod(hz->second.c_str(), nullptr));
}

nlohmann::json BridgeSummary::json() const {
  nlohmann::json out = nlohmann::json::object();
  nlohmann::json per = nlohmann::json::object();
  long long crc = 0, seq_lost = 0, bounds = 0, signature = 0;
  double min_all = -1;
  for (const auto& [channel, b] : bridges_) {
    nlohmann::json j;
    auto number = [&](const char* key) -> long long {
      const auto it = b.last.find(key);
      return it == b.last.end() ? 0 : std::atoll(it->second.c_str());
    };
    for (const char* key : {"frames_in", "setpoints", "odom", "crc_errors", "seq_lost", "unknown_ids",
                            "signature_failures", "out_of_bounds", "limited", "fenced", "lost", "released"})
      j[key] = number(key);
    for (const char* key : {"state", "mode", "armed", "last_ack"})
      j[key] = b.last.count(key) ? b.last.at(key) : "";
    j["notice"] = b.last_notice;
    j["heartbeats"] = b.heartbeats;
    j["states"] = b.states;
    std::vector<double> hz = b.setpoint_hz;
    std::sort(hz.begin(), hz.end());
    j["setpoint_hz_min"] = hz.empty() ? 0.0 : hz.front();
    j["setpoint_hz_median"] = hz.empty() ? 0.0 : hz[hz.size() / 2];
    j["setpoint_hz_samples"] = hz.size();
    if (!hz.empty()) min_all = min_all < 0 ? hz.front() : std::min(min_all, hz.front());
    crc += number("crc_errors");
    seq_lost += number("seq_lost");
    bounds += number("out_of_bounds");
    signature += number("signature_failures");
    per[channel] = j;
  }
  out["bridges"] = per;
  out["count"] = bridges_.size();
  out["crc_errors"] = crc;
  out["seq_lost"] = seq_lost;
  out["out_of_bounds"] = bounds;
  out["signature_failures"] = signature;
  out["setpoint_hz_min"] = min_all < 0 ? 0.0 : min_all;
  return out;
}

}  // namespace glint::swarm

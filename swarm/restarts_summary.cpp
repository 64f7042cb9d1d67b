#include "swarm/restarts_summary.hpp"

#include <cmath>
#include <fstream>

#include "swarm/recovery.hpp"

namespace glint::eval {

namespace {

using nlohmann::json;

json opt(const std::optional<double>& v) { return v && std::isfinite(*v) ? json(*v) : json(nullptr); }

json errorsJson(const std::vector<ErrorRecovery>& errors) {
  json list = json::array();
  for (const auto& e : errors)
    list.push_back({{"what", e.what},
                    {"back_after_s", opt(e.back_after_s)},
                    {"back_vs_before_after_s", opt(e.back_vs_before_after_s)},
                    {"ratio_before", opt(e.ratio_before)},
                    {"ratio_first_2s", opt(e.ratio_first_2s)},
                    {"ratio_5s_after_back", opt(e.ratio_5s_after_back)}});
  return list;
}

// The kills and restart times of restarts.json; entries that are not well-formed are skipped.
void readEvents(const json& j, std::vector<KillRecord>* kills, std::map<std::string, std::vector<double>>* restarts) {
  if (j.contains("kills") && j["kills"].is_array()) {
    for (const auto& k : j["kills"]) {
      if (!k.is_object() || !k.value("sent", false) || !k.contains("process") || !k["process"].is_string() ||
          !k.contains("sim_s") || !k["sim_s"].is_number())
        continue;
      const double t = k["sim_s"].get<double>();
      if (std::isfinite(t) && t >= 0) kills->push_back(KillRecord{k["process"].get<std::string>(), t});
    }
  }
  if (j.contains("events") && j["events"].is_array()) {
    for (const auto& e : j["events"]) {
      if (!e.is_object() || e.value("event", "") != "restarted" || !e.contains("process") || !e["process"].is_string() ||
          !e.contains("sim_s") || !e["sim_s"].is_number())
        continue;
      const double t = e["sim_s"].get<double>();
      if (std::isfinite(t)) (*restarts)[e["process"].get<std::string>()].push_back(t);
    }
  }
}

}  // namespace

json restartsSummary(const std::string& path, const std::map<std::string, std::vector<int64_t>>& output_utimes,
                     int64_t t0_utime, const RunReport& report) {
  json out = {{"total", 0}, {"per_process", json::object()}, {"hangs", 0}, {"hangs_per_process", json::object()}};
  if (path.empty()) return out;
  json j;
  try {
    std::ifstream in(path);
    if (!in) return out;  // a run without supervision records
    j = json::parse(in);
    if (!j.is_object()) throw std::runtime_error("not a JSON object");
    if (j.contains("total") && j["total"].is_number_integer()) out["total"] = j["total"];
    if (j.contains("restarts") && j["restarts"].is_object()) out["per_process"] = j["restarts"];
    // Restarts after a hang (the watchdog), apart from the crashes.
    if (j.contains("total_hangs") && j["total_hangs"].is_number_integer()) out["hangs"] = j["total_hangs"];
    if (j.contains("hangs") && j["hangs"].is_object()) out["hangs_per_process"] = j["hangs"];
    for (const char* key : {"policy", "events", "kills"})
      if (j.contains(key)) out[key] = j[key];
  } catch (const std::exception& e) {
    std::fprintf(stderr, "glint-eval: warning: %s: %s (restarts left at zero)\n", path.c_str(), e.what());
    out["error"] = std::string(e.what());
    return out;
  }
  std::vector<KillRecord> kills;
  std::map<std::string, std::vector<double>> restart_times;
  readEvents(j, &kills, &restart_times);
  if (kills.empty()) return out;
  std::map<std::string, std::vector<double>> output_times;
  for (const auto& [channel, utimes] : output_utimes)
    for (const int64_t u : utimes) output_times[channel].push_back((u - t0_utime) * 1e-6);
  std::vector<EstimateError> primary;
  for (const auto& e : report.errors)
    if (report.has_primary && e.source == report.primary) primary.push_back(e);
  const RecoveryParams params;
  json list = json::array();
  for (const Recovery& r : recoveries(kills, restart_times, output_times, primary, report.formation, params)) {
    list.push_back({{"process", r.process},
                    {"kind", r.kind},
                    {"killed_at_s", r.killed_at_s},
                    {"restarted_after_s", opt(r.restarted_after_s)},
                    {"output_back_after_s", opt(r.output_back_after_s)},
                    {"valid_estimate_back_after_s", opt(r.valid_back_after_s)},
                    {"error_back_after_s", opt(r.error_back_after_s)},
                    {"error_back_vs_before_after_s", opt(r.error_back_vs_before_after_s)},
                    {"error_ratio_before", opt(r.ratio_before)},
                    {"error_ratio_first_2s", opt(r.ratio_first_2s)},
                    {"errors", errorsJson(r.errors)}});
  }
  out["recovery"] = list;
  out["recovery_definition"] =
      "after each kill (simulated s): restarted = the launcher started it again; output back = its first "
      "REL_POSE_i / AGENT_STATE_i / CMD_VEL_i; ratio = trailing 1 s mean error of what it affects / the same of the "
      "rest (estimator: its estimates vs the other observers'; agent: the others' estimates about it, and its own "
      "observer's, each vs the estimates involving neither; controller: its formation error vs the other "
      "followers'); error back = first time from which the ratio stays <= 1.1 for 1 s (literal: within 10 % of "
      "the others'); vs before = the same against 1.1 x its mean ratio over the 5 s before the kill (its own "
      "level); an agent's times are the later of its two figures";
  return out;
}

}  // namespace glint::eval

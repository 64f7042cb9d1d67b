#include "swarm/eval_summary.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>
#include <nlohmann/json.hpp>

#include "geometry/line_of_sight.hpp"
#include "swarm/camera_match.hpp"
#include "swarm/consistency.hpp"
#include "swarm/eval.hpp"
#include "runtime/bus_placement.hpp"
#include "swarm/eval_dataset.hpp"
#include "swarm/eval_output.hpp"
#include "swarm/phase_report.hpp"
#include "swarm/restarts_summary.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
namespace ev = glint::eval;

namespace glint::eval {

namespace {

// What the bus carried, as recorded (the recorder's clock: bytes per second of the wire, not of
// message time): per channel, per kind of channel (the name without its aircraft id:
// REL_POSE_3 -> REL_POSE), in all and per aircraft. Trailers included, LCM's own headers not.
// The run's buses (buses.json beside the log, as glint-launch writes it): which bus each channel
// was on. Without one, or with a bad one, nothing (the run was on one bus).
std::optional<runtime::BusPlacement> readBusPlacement(const std::string& log_path) {
  std::ifstream in(fs::path(log_path).parent_path() / "buses.json");
  if (!in) return std::nullopt;
  const json j = json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object() || j.value("mode", "") != "split" || !j.contains("placement") || !j["placement"].is_string())
    return std::nullopt;
  try {
    return runtime::BusPlacement::parse(j["placement"].get<std::string>());
  } catch (const std::invalid_argument&) {
    return std::nullopt;
  }
}

// Per bus: bytes per second in all and per aircraft, and per kind of channel. Each aircraft's
// onboard bus carries its own channels (ODOM_3 on aircraft 3's); one without an id (UWB_RANGE
// from the radios' drivers) counts for the onboard buses in all.
json perBusJson(const LogContents& log, const runtime::BusPlacement& placement, std::size_t aircraft, double span_s) {
  std::map<std::string, int64_t> bus_bytes;
  std::map<std::string, std::map<std::string, int64_t>> kind_bytes;
  std::map<std::string, int64_t> onboard_bytes;  // per aircraft id
  for (const auto& [channel, bytes] : log.bytes) {
    const std::string bus = runtime::toString(placement.placeOf(channel));
    bus_bytes[bus] += bytes;
    kind_bytes[bus][runtime::channelBase(channel)] += bytes;
    if (bus == std::string("onboard") && runtime::channelId(channel) >= 0)
      onboard_bytes[std::to_string(runtime::channelId(channel))] += bytes;
  }
  json out = json::object();
  for (const auto& [bus, bytes] : bus_bytes) {
    json kinds = json::object();
    for (const auto& [kind, b] : kind_bytes[bus]) kinds[kind] = span_s > 0 ? json(b / span_s) : json(nullptr);
    out[bus] = {{"bytes_per_s", span_s > 0 ? json(bytes / span_s) : json(nullptr)},
                {"bytes_per_s_per_aircraft", span_s > 0 && aircraft > 0 ? json(bytes / span_s / aircraft) : json(nullptr)},
                {"per_kind_bytes_per_s", kinds}};
  }
  if (out.contains("onboard")) {
    json each = json::object();
    for (const auto& [id, b] : onboard_bytes) each[id] = span_s > 0 ? json(b / span_s) : json(nullptr);
    out["onboard"]["per_aircraft_bytes_per_s"] = each;
  }
  return out;
}

json trafficJson(const LogContents& log, std::size_t aircraft, const std::optional<runtime::BusPlacement>& placement) {
  const double span_s = log.last_record_us > log.first_record_us ? (log.last_record_us - log.first_record_us) * 1e-6 : 0;
  const auto rate = [&](int64_t bytes) { return span_s > 0 ? json(bytes / span_s) : json(nullptr); };
  json per_channel = json::object(), per_kind = json::object();
  std::map<std::string, std::pair<int64_t, int64_t>> kinds;  // bytes, messages
  int64_t total = 0;
  for (const auto& [channel, bytes] : log.bytes) {
    const auto n = log.messages.count(channel) ? log.messages.at(channel) : 0;
    per_channel[channel] = {{"bytes", bytes}, {"messages", n}, {"bytes_per_s", rate(bytes)}};
    std::string kind = channel;
    while (!kind.empty() && std::isdigit(static_cast<unsigned char>(kind.back()))) kind.pop_back();
    if (kind.size() < channel.size() && !kind.empty() && kind.back() == '_') kind.pop_back();
    kinds[kind].first += bytes, kinds[kind].second += n;
    total += bytes;
  }
  for (const auto& [kind, bn] : kinds)
    per_kind[kind] = {{"bytes", bn.first},
                      {"messages", bn.second},
                      {"bytes_per_s", rate(bn.first)},
                      {"bytes_per_message", bn.second > 0 ? json(static_cast<double>(bn.first) / bn.second) : json(nullptr)}};
  json out = {{"span_s", span_s},
          {"bytes", total},
          {"bytes_per_s", rate(total)},
          {"bytes_per_s_per_aircraft", aircraft > 0 && span_s > 0 ? json(total / span_s / aircraft) : json(nullptr)},
          {"per_kind", per_kind},
          {"per_channel", per_channel}};
  if (placement) out["per_bus"] = perBusJson(log, *placement, aircraft, span_s);
  return out;
}


// glint-record's final counts (recorder.json beside the log, as glint-launch writes it): the
// numbers and the reason it stopped, each checked; nothing when there is no such file.
std::optional<json> readRecorder(const std::string& log_path) {
  const fs::path path = fs::path(log_path).parent_path() / "recorder.json";
  std::ifstream in(path);
  if (!in) return std::nullopt;
  const json j = json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object()) return json{{"error", "recorder.json is not a JSON object"}};
  json out;
  for (const char* key : {"received", "recorded", "bytes", "dropped_queue_full", "dropped_stopped", "socket_drops",
                          "not_recorded"}) {
    const auto it = j.find(key);
    out[key] = it != j.end() && it->is_number_integer() && it->get<int64_t>() >= 0 ? *it : json(nullptr);
  }
  const auto why = j.find("stopped_why");
  out["stopped_why"] = why != j.end() && why->is_string() ? why->get<std::string>().substr(0, 500) : "";
  return out;
}

// Each estimator publishes once per broadcast of its own aircraft: its REL_POSE_<i> over its
// AGENT_STATE_<i> in the log is the share of its nominal rate it kept up with (1 when it missed
// none). Null for an aircraft whose states are not in the log.
json estimatorRatesJson(const std::map<std::string, int64_t>& messages) {
  json per = json::object();
  std::optional<double> lowest;
  double sum = 0;
  int n = 0;
  for (const auto& [channel, states] : messages) {
    if (runtime::channelBase(channel) != "AGENT_STATE" || states <= 0) continue;
    const std::string id = std::to_string(runtime::channelId(channel));
    const auto poses = messages.find("REL_POSE_" + id);
    const double share = static_cast<double>(poses == messages.end() ? 0 : poses->second) / static_cast<double>(states);
    per[id] = share;
    lowest = std::min(lowest.value_or(share), share);
    sum += share;
    ++n;
  }
  return {{"per_observer", per},
          {"min", lowest ? json(*lowest) : json(nullptr)},
          {"mean", n > 0 ? json(sum / n) : json(nullptr)},
          {"definition", "REL_POSE_<i> messages over AGENT_STATE_<i> messages in the log (1: one estimate per own broadcast)"}};
}

json readProcesses(const std::string& path) {
  json out = {{"started", 0}, {"crashed", 0}};
  if (path.empty()) return out;
  try {
    std::ifstream in(path);
    if (!in) throw std::runtime_error("cannot open");
    const json j = json::parse(in);
    // Both counts read before either is set: a file with "started" but a bad "crashed" left
    // started at the file's value while the warning said both stayed at zero.
    const int started = j.at("started").get<int>();
    const int crashed = j.at("crashed").get<int>();
    out["started"] = started;
    out["crashed"] = crashed;
    if (j.contains("names")) out["names"] = j.at("names");
    for (const auto& [key, value] : j.items()) {
      if (!out.contains(key)) out[key] = value;  // anything else the launcher noted
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "glint-eval: warning: --processes %s: %s (processes left at zero)\n", path.c_str(), e.what());
    out["error"] = std::string(e.what());
  }
  return out;
}

json statusJson(const glint::status_t& s) {
  return {{"process", s.process},
          {"sender_id", s.sender_id},
          {"state", static_cast<int>(s.state)},
          {"uptime_s", s.uptime_s},
          {"messages_received", s.messages_received},
          {"messages_published", s.messages_published},
          {"decode_errors", s.decode_errors},
          {"rejected_inputs", s.rejected_inputs},
          {"dropped", s.dropped},
          {"receive_rate_hz", s.receive_rate_hz},
          {"publish_rate_hz", s.publish_rate_hz},
          {"detail", s.detail}};
}

// Per source: MAE, figures, and the pairs.
void addSources(const ev::RunReport& report, json& summary) {
  json mae = json::object(), mae_after = json::object(), sources = json::object();
  for (const auto& [source, src] : report.sources) {
    const std::string name = ev::sourceName(source);
    mae[name] = vec3(src.mae_m);
    mae_after[name] = src.mae_after_m ? vec3(*src.mae_after_m) : json(nullptr);
    json pairs = json::array();
    for (const auto& [pair, err_m] : src.pair_mean_err_m)
      pairs.push_back({{"observer", pair.first}, {"target", pair.second}, {"mean_err_m", err_m}});
    sources[name] = {{"num_estimates", src.num_estimates},
                     {"convergence_time_s", opt(src.convergence_time_s)},
                     {"relative_error_m", {{"mean", opt(src.rel_err_mean_m)}, {"after_convergence", opt(src.rel_err_after_m)}}},
                     {"heading_error_deg",
                      {{"mean", opt(src.heading_err_mean_deg)}, {"after_convergence", opt(src.heading_err_after_deg)}}},
                     {"mae_m", vec3(src.mae_m)},
                     {"pairs", pairs}};
  }
  summary["mae_m"] = mae;
  summary["mae_after_convergence_m"] = mae_after;
  summary["sources"] = sources;
}

json neesJson(const ev::NeesStats& s) {
  return {{"n", s.n},
          {"skipped", s.skipped},
          {"mean", s.n > 0 ? json(s.mean) : json(nullptr)},
          {"median", s.n > 0 ? json(s.median) : json(nullptr)},
          {"inside_95", s.n > 0 ? json(s.inside_95) : json(nullptr)},
          {"above_95", s.n > 0 ? json(s.above_95) : json(nullptr)},
          {"mean_inside_95", s.mean_inside_95()}};
}

// Covariance consistency per source (swarm/consistency.hpp): the position NEES against TRUTH over
// the run and from the source's own convergence time on.
void addConsistency(const ev::RunReport& report, json& summary) {
  std::map<ev::Source, ev::NeesAccumulator> all, after;
  std::map<ev::Source, ev::AxisConsistency> axes;
  for (const auto& e : report.errors) {
    if (!e.has_cov) continue;
    all[e.source].add(e.err_local_m, e.cov_m2);
    axes[e.source].add(e);
    const auto src = report.sources.find(e.source);
    if (src != report.sources.end() && src->second.convergence_time_s && e.t_s >= *src->second.convergence_time_s)
      after[e.source].add(e.err_local_m, e.cov_m2);
  }
  json nees = json::object();
  for (const auto& [source, acc] : all) {
    const auto a = after.find(source);
    nees[ev::sourceName(source)] = {{"run", neesJson(acc.stats())},
                                    {"after_convergence", a != after.end() ? neesJson(a->second.stats()) : json(nullptr)},
                                    {"axis_nees_local", vec3(axes[source].local())},
                                    {"axis_nees_line_of_sight", vec3(axes[source].lineOfSight())}};
  }
  summary["nees"] = nees;
  summary["nees_definition"] =
      "position NEES e^T P^-1 e per estimate, e = estimate - truth and P = its published 3x3 position covariance, "
      "both in the observer frame L_i; chi-square with 3 dof when consistent: mean 3, 95 % inside [0.216, 9.348]";
}

// The fusion against its sources on the same (observer, target) pairs: those with reflection
// estimates (an observer without a camera has only its UWB pose to fuse, whose error the all-pairs
// MAE then mixes in). Per source, the MAE (frame L_i) over its estimates of those pairs.
void addCameraPairs(const ev::RunReport& report, json& summary) {
  std::set<std::pair<int, int>> pairs;
  for (const auto& e : report.errors)
    if (e.source == ev::Source::kReflection) pairs.insert({e.observer, e.target});
  if (pairs.empty()) return;
  std::map<ev::Source, std::pair<Eigen::Vector3d, int>> acc;
  for (const auto& e : report.errors) {
    if (!pairs.count({e.observer, e.target})) continue;
    auto& a = acc.try_emplace(e.source, Eigen::Vector3d::Zero(), 0).first->second;
    a.first += e.err_local_m.cwiseAbs();
    ++a.second;
  }
  json mae = json::object();
  for (const auto& [source, a] : acc) mae[ev::sourceName(source)] = vec3(a.first / a.second);
  json list = json::array();
  for (const auto& [o, t] : pairs) list.push_back({o, t});
  summary["camera_pairs"] = {{"pairs", list}, {"mae_m", mae}};
  // The same instants for every source (swarm/camera_match.hpp).
  const ev::MatchedComparison m = ev::compareMatched(report.errors);
  json matched = json::object();
  for (const auto& [source, s] : m.sources)
    matched[ev::sourceName(source)] = {{"mae_m", vec3(s.mae_m)},
                                       {"mae_norm_m", s.mae_norm_m},
                                       {"nees", neesJson(s.nees)},
                                       {"axis_nees_local", vec3(s.axes.local())},
                                       {"axis_nees_line_of_sight", vec3(s.axes.lineOfSight())}};
  summary["camera_pairs"]["matched"] = {{"samples", m.samples}, {"sources", matched}};
}

// Paper 000, Table III: the reflection estimate against the marker-spacing baseline, paired in
// time per (observer, target); Wilcoxon signed-rank on |err| per axis (frame L_i).
void addReflectionComparison(const ev::RunReport& report, const ev::TruthTrack& truth, const LogContents& log,
                             json& summary) {
  if (!report.sources.count(ev::Source::kReflection)) return;
  summary["max_tracked_range_m"] = {
      {"reflection", ev::maxTrackedRange(truth, log.estimates, ev::Source::kReflection)},
      {"marker_baseline", ev::maxTrackedRange(truth, log.estimates, ev::Source::kMarkerBaseline)}};
  if (!report.sources.count(ev::Source::kMarkerBaseline)) return;
  const ev::PairedSources cmp = ev::compareSources(report.errors, ev::Source::kReflection, ev::Source::kMarkerBaseline);
  json p_two = json::array(), p_less = json::array(), z = json::array();
  for (const auto& t : cmp.axis) {
    p_two.push_back(t.n > 0 ? json(t.p_two_sided) : json(nullptr));
    p_less.push_back(t.n > 0 ? json(t.p_less) : json(nullptr));
    z.push_back(t.z);
  }
  summary["reflection_vs_baseline"] = {
      {"pairs", cmp.pairs},
      {"mae_reflection_m", vec3(cmp.mae_a_m)},
      {"mae_marker_baseline_m", vec3(cmp.mae_b_m)},
      {"wilcoxon_p", p_two},
      {"wilcoxon_p_reflection_smaller", p_less},
      {"wilcoxon_z", z},
      {"test", "Wilcoxon signed-rank on |err_reflection| - |err_baseline| per axis (x, y, z), pairs nearest in "
               "time (<= 75 ms) per observer-target, normal approximation with tie and continuity corrections"}};
}

json formationJson(const ev::RunReport& report, const LogContents& log) {
  if (log.shapes.empty()) return nullptr;
  const auto& shape = log.shapes.back();
  json offsets = json::object();
  for (const auto& [id, f] : shape.offsets_m) offsets[std::to_string(id)] = vec3(f);
  json formation = {{"leader_id", shape.leader_id}, {"offsets_m", offsets}, {"num_changes", log.shapes.size()}};
  if (report.formation.last) {
    const auto& last = *report.formation.last;
    json targets = json::object();
    for (const auto& [id, p] : last.target_world_m) targets[std::to_string(id)] = vec3(p);
    formation["final_yaw_deg"] = last.yaw_rad * 180.0 / M_PI;
    formation["final_targets_world_m"] = targets;
  }
  return formation;
}

// What the log held besides the estimates: counts, decode errors, heartbeats.
void addLogFacts(const ev::RunReport& report, const LogContents& log, const SummarySources& options, json& summary) {
  summary["processes"] = readProcesses(options.processes_path);
  summary["restarts"] = ev::restartsSummary(options.restarts_path, log.output_utimes, summary["t0_utime"].get<int64_t>(), report);
  summary["num_estimates"] = report.errors.size();
  summary["estimates"] = {{"poses_total", log.poses_total},
                          {"invalid", log.poses_invalid},
                          {"stale", log.poses_stale},
                          {"non_finite", log.poses_non_finite},
                          {"self", log.poses_self},
                          {"without_truth", report.estimates_without_truth},
                          {"evaluated", report.errors.size()},
                          {"observers", log.observers}};
  summary["formation"] = formationJson(report, log);
  int64_t decode_total = 0;
  for (const auto& [channel, n] : log.decode_errors) decode_total += n;
  summary["decode_errors"] = {{"total", decode_total}, {"per_channel", log.decode_errors}};
  summary["corrupt_log_records"] = log.corrupt_records;
  summary["truncated_tail_bytes"] = log.truncated_tail_bytes;
  summary["fused_sources"] = log.fused_sources;  // what the valid fused poses rested on (relative_pose_t.sources)
  summary["messages"] = log.messages;
  summary["estimator_rates"] = estimatorRatesJson(log.messages);
  summary["traffic"] = trafficJson(log, summary["agent_ids"].size(), readBusPlacement(options.log_path));
  json heartbeats = json::object();
  for (const auto& [channel, s] : log.last_status) heartbeats[channel] = statusJson(s);
  summary["heartbeats"] = heartbeats;
}

}  // namespace


Headline headline(const ev::RunReport& report) {
  Headline h;
  if (!report.has_primary) return h;
  const auto& src = report.sources.at(report.primary);
  h.rel_mean = src.rel_err_mean_m;
  h.rel_after = src.rel_err_after_m;
  h.heading_mean = src.heading_err_mean_deg;
  h.heading_after = src.heading_err_after_deg;
  return h;
}

json summaryJson(const ev::RunReport& report, const ev::TruthTrack& truth, const LogContents& log,
                 const ev::EvalParams& params, const SummarySources& options) {
  json summary;
  summary["scenario"] = options.scenario_name.empty() ? "unknown" : options.scenario_name;
  summary["log"] = fs::absolute(options.log_path).lexically_normal().string();
  const std::vector<int> ids = truth.ids();
  summary["agents"] = ids.size();
  summary["agent_ids"] = ids;
  summary["duration_s"] = static_cast<double>(truth.lastUtime() - truth.firstUtime()) / 1e6;
  summary["t0_utime"] = truth.firstUtime();
  summary["convergence_time_s"] = opt(report.convergence_time_s);
  summary["convergence"] = {
      {"source", report.has_primary ? json(ev::sourceName(report.primary)) : json(nullptr)},
      {"threshold_m", params.convergence_threshold_m},
      {"moving_average_window_s", params.moving_average_window_s},
      {"definition",
       "earliest time after which the trailing 2 s moving average of the per-time mean relative error "
       "(over all observer/target pairs, 0.1 s bins, source above: fused if present, else uwb) stays "
       "below the threshold to the end of the run"}};
  const Headline h = headline(report);
  summary["relative_error_m"] = {{"mean", opt(h.rel_mean)}, {"after_convergence", opt(h.rel_after)}};
  summary["heading_error_deg"] = {{"mean", opt(h.heading_mean)}, {"after_convergence", opt(h.heading_after)}};
  summary["formation_error_m"] = {{"mean", opt(report.formation_err_mean_m)},
                                  {"after_convergence", opt(report.formation_err_after_m)},
                                  {"samples", report.formation_err_samples}};
  addSources(report, summary);
  const double half_s = 0.5 * static_cast<double>(truth.lastUtime() - truth.firstUtime()) / 1e6;
  const bool planar = ev::planarRun(log.dataset);
  summary["dataset"] = ev::datasetJson(log.dataset);
  summary["per_pair"] = ev::perPairJson(ev::pairFigures(report.errors, report.primary, half_s, planar),
                                        ev::sourceName(report.primary), half_s, planar);
  summary["robust_ranges"] = ev::robustJson(log.last_status);
  if (!log.bridges.empty()) summary["mavlink_bridges"] = log.bridges.json();
  if (!log.radios.empty()) summary["uwb_radios"] = log.radios.json();
  if (const auto recorder = readRecorder(options.log_path)) summary["recorder"] = *recorder;
  addConsistency(report, summary);
  addCameraPairs(report, summary);
  addReflectionComparison(report, truth, log, summary);
  addLogFacts(report, log, options, summary);
  summary["frames"] = {
      {"relative_error.csv", "err_x/y/z: Rz(frame_yaw_i) p_hat_ij - (p_j - p_i), world frame W (Eq. 33)"},
      {"mae_m", "mean |p_hat_ij - Rz(-frame_yaw_i)(p_j - p_i)| per axis, observer frame L_i"},
      {"trajectories.csv", "TRUTH positions, world frame W"},
      {"formation_error_m", "Eq. 34, leader-anchored, best-fitting formation yaw, mean over followers"}};
  summary["files"] = json::array({"summary.json", "relative_error.csv", "errors_over_time.csv", "formation_error.csv",
                                  "trajectories.csv"});
  summary["plots"] = json::array();
  return summary;
}

// summary.json's "phases": the figures per phase of the run's faults.json.
std::vector<ev::PhaseFigures> addPhases(const ev::RunReport& report, LogContents& log, int64_t t0_utime,
                                        const std::string& phases_path, json& summary) {
  std::set<int> followers(log.observers);
  if (!log.shapes.empty()) followers.erase(log.shapes.back().leader_id);
  for (auto& c : log.commands) c.t_s -= t0_utime * 1e-6;
  const auto figures = ev::evaluatePhases(report, log.commands, ev::readPhases(phases_path, t0_utime), followers);
  summary["phases"] = ev::phasesJson(figures);
  return figures;
}

}  // namespace glint::eval

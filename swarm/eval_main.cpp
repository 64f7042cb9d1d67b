// glint-eval LOG [--out DIR] [--processes FILE] [--scenario-name NAME] [--swarm-key FILE] [--no-plots] [--tolerate-corrupt]
//
// The offline evaluation of a recorded run (paper 001, Sec. IV): reads an lcm-logger log
// (TRUTH, REL_POSE_<i>, FORMATION, STATUS_*), computes the relative localization error (Eq. 33),
// the relative heading error, the formation control error (Eq. 34), the convergence time and the
// per-source, per-axis mean absolute errors (swarm/eval.hpp), and writes into DIR (default: the
// log's folder) summary.json, relative_error.csv, errors_over_time.csv, formation_error.csv,
// trajectories.csv and, unless --no-plots, PNG plots made by scripts/plot_run.py.
//
// Message time only: t_s = utime * 1e-6 - the first TRUTH utime. A message that fails to decode
// is counted (per channel, in summary.json) and skipped. With --swarm-key only signed messages
// count (runtime/signing.hpp): what a process without the key put on the bus is refused.
//
// Exit codes: 0 written (plots may have been skipped with a warning), 1 the log cannot be
// evaluated (unreadable, no TRUTH), 2 bad usage or an output that cannot be written, 3 written,
// but corrupt records or undecodable messages had to be skipped (a damaged or tampered log
// scores only what is left; --tolerate-corrupt accepts that with exit 0). A last record cut off (a
// logger stopped mid-write) is a truncated tail, not corruption: a warning, summary.json's
// truncated_tail_bytes, exit 0.
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include <CLI/CLI.hpp>
#include <glint/velocity_cmd_t.hpp>
#include <nlohmann/json.hpp>

#include <glint/agent_state_t.hpp>
#include <glint/formation_t.hpp>
#include <glint/velocity_cmd_t.hpp>
#include <glint/relative_poses_t.hpp>
#include <glint/status_t.hpp>
#include <glint/truth_t.hpp>

#include "geometry/line_of_sight.hpp"
#include "runtime/child_process.hpp"
#include "runtime/cli_checks.hpp"
#include "runtime/data_dir.hpp"
#include "runtime/identity.hpp"
#include "runtime/log_bus.hpp"
#include "runtime/signing.hpp"
#include "swarm/bridge_summary.hpp"
#include "swarm/radio_summary.hpp"
#include "swarm/camera_match.hpp"
#include "swarm/consistency.hpp"
#include "swarm/eval.hpp"
#include "swarm/eval_dataset.hpp"
#include "swarm/phase_report.hpp"
#include "swarm/formation_message.hpp"
#include "swarm/truth_message.hpp"
#include "swarm/restarts_summary.hpp"

#ifndef GLINT_SCRIPTS_DIR
#define GLINT_SCRIPTS_DIR "scripts"
#endif

namespace fs = std::filesystem;
using nlohmann::json;
namespace ev = glint::eval;

namespace {

struct Options {
  std::string log_path;
  std::string out_dir;
  std::string processes_path;
  std::string scenario_name;
  bool no_plots = false;
  bool tolerate_corrupt = false;
  std::string swarm_key_path;  // empty: every message counts
  std::string permissions_path;  // identities: count only what permitted identities signed
  std::string phases_path;     // a run's faults.json: figures per phase
  std::string restarts_path;   // glint-launch's restarts.json (default: beside --processes)
};

// Everything read from the log.
struct LogContents {
  std::vector<ev::TruthSample> truth;
  std::vector<ev::Estimate> estimates;  // valid, not stale, finite
  std::vector<ev::FormationShape> shapes;
  std::map<std::string, glint::status_t> last_status;  // per STATUS_* channel
  glint::swarm::BridgeSummary bridges;                  // STATUS_MAVLINK_*: the autopilot bridges
  glint::swarm::RadioSummary radios;                    // STATUS_UWB_*, the simulator's modules, UWB_RANGE
  std::map<std::string, int64_t> messages;             // per channel
  std::map<std::string, int64_t> decode_errors;        // per channel
  int64_t events = 0, corrupt_records = 0;
  int64_t truncated_tail_bytes = 0;  // a last record cut off (not corruption)
  std::map<std::string, int64_t> fused_sources;  // valid fused poses per set of sources used
  int64_t poses_total = 0, poses_invalid = 0, poses_stale = 0, poses_non_finite = 0, poses_self = 0;
  std::set<int> observers;
  std::optional<glint::dataset_info_t> dataset;  // an imported log (glint-import): what from
  std::vector<ev::CommandSample> commands;  // CMD_VEL_*, t_s = utime / 1e6 (not yet from t0)
  std::map<std::string, std::vector<int64_t>> output_utimes;  // REL_POSE_i, AGENT_STATE_i, CMD_VEL_i
};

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
  log.decode_errors = bus->decodeErrorsPerChannel();
  log.corrupt_records = bus->stats().corrupt_records;
  log.truncated_tail_bytes = bus->stats().truncated_tail_bytes;
  return true;
}

// ---------------------------------------------------------------------------------------------
// Output helpers
// ---------------------------------------------------------------------------------------------

json opt(const std::optional<double>& v) { return v && std::isfinite(*v) ? json(*v) : json(nullptr); }
json vec3(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

std::string num(double v, int decimals = 4) {
  if (!std::isfinite(v)) return "";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string showOpt(const std::optional<double>& v, const char* unit, int decimals = 3) {
  return v ? num(*v, decimals) + " " + unit : std::string("-");
}

class CsvFile {
 public:
  CsvFile(const fs::path& path, const std::string& header) : path_(path), out_(path) {
    if (!out_) throw std::runtime_error("cannot write " + path.string());
    out_ << header << '\n';
  }
  std::ofstream& out() { return out_; }
  void close() {
    out_.close();
    if (!out_) throw std::runtime_error("error writing " + path_.string());
  }

 private:
  fs::path path_;
  std::ofstream out_;
};

void writeJson(const fs::path& path, const json& j) {
  std::ofstream out(path);
  out << j.dump(2) << '\n';
  out.close();
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

// Runs argv (searched on PATH) and waits (at most 10 minutes); the exit code (127: it could not
// start), or -1 if it was killed or timed out. quiet: its output to /dev/null, else to ours.
int runProgram(const std::vector<std::string>& args, bool quiet) {
  try {
    glint::runtime::ChildProcess child(args, quiet ? "/dev/null" : "");
    const int code = child.waitExit(std::chrono::minutes(10));
    return code < 0 ? -1 : code;
  } catch (const std::exception&) {
    return -1;
  }
}

// A Python 3 with matplotlib and numpy: $GLINT_PYTHON, else python3 on PATH, else /usr/bin/python3
// (a pyenv or venv python3 on PATH often lacks Debian's python3-matplotlib).
std::optional<std::string> findPython() {
  std::vector<std::string> candidates;
  if (const char* env = std::getenv("GLINT_PYTHON"); env && *env) candidates.emplace_back(env);
  candidates.emplace_back("python3");
  candidates.emplace_back("/usr/bin/python3");
  for (const auto& py : candidates) {
    if (runProgram({py, "-c", "import matplotlib, numpy"}, true) == 0) return py;
  }
  return std::nullopt;
}

fs::path scriptsDir() {
  return glint::runtime::dataDir("GLINT_SCRIPTS_DIR", "scripts", GLINT_SCRIPTS_DIR);
}

// ---------------------------------------------------------------------------------------------

// glint-launch's restarts.json: --restarts, else beside --processes ("" if neither).
std::string restartsPath(const Options& options) {
  if (!options.restarts_path.empty() || options.processes_path.empty()) return options.restarts_path;
  return (fs::path(options.processes_path).parent_path() / "restarts.json").string();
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

json readProcesses(const std::string& path) {
  json out = {{"started", 0}, {"crashed", 0}};
  if (path.empty()) return out;
  try {
    std::ifstream in(path);
    if (!in) throw std::runtime_error("cannot open");
    const json j = json::parse(in);
    out["started"] = j.at("started").get<int>();
    out["crashed"] = j.at("crashed").get<int>();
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

// --- relative_error.csv: every evaluated estimate, long format (errors in W, Eq. 33).
void writeRelativeErrorCsv(const ev::RunReport& report, const fs::path& out_dir) {
  std::vector<const ev::EstimateError*> rows;
  for (const auto& e : report.errors) rows.push_back(&e);
  std::stable_sort(rows.begin(), rows.end(), [](const auto* a, const auto* b) {
    return std::tie(a->t_s, a->observer, a->target) < std::tie(b->t_s, b->observer, b->target);
  });
  CsvFile csv(out_dir / "relative_error.csv", "t_s,observer,target,source,err_x,err_y,err_z,err_norm_m,heading_err_deg");
  for (const auto* e : rows) {
    csv.out() << num(e->t_s, 3) << ',' << e->observer << ',' << e->target << ',' << ev::sourceName(e->source) << ','
              << num(e->err_world_m.x()) << ',' << num(e->err_world_m.y()) << ',' << num(e->err_world_m.z()) << ','
              << num(e->err_norm_m) << ',' << num(e->heading_err_deg, 3) << '\n';
  }
  csv.close();
}

// --- consistency.csv: every estimate with a covariance, its error and standard deviations in the
// line-of-sight frame (depth, lateral, up; swarm/camera_match.hpp) and its NEES.
void writeConsistencyCsv(const ev::RunReport& report, const fs::path& out_dir) {
  CsvFile csv(out_dir / "consistency.csv",
              "t_s,observer,target,source,range_m,e_depth,e_lat,e_up,sd_depth,sd_lat,sd_up,nees");
  for (const auto& e : report.errors) {
    if (!e.has_cov) continue;
    const auto eps = ev::positionNees(e.err_local_m, e.cov_m2);
    const Eigen::Matrix3d F = glint::geometry::lineOfSightBasis(e.true_local_m);
    const Eigen::Vector3d el = F.transpose() * e.err_local_m;
    const Eigen::Vector3d sd = (F.transpose() * e.cov_m2 * F).diagonal().cwiseMax(0.0).cwiseSqrt();
    csv.out() << num(e.t_s, 3) << ',' << e.observer << ',' << e.target << ',' << ev::sourceName(e.source) << ','
              << num(e.true_local_m.norm()) << ',' << num(el.x()) << ',' << num(el.y()) << ',' << num(el.z()) << ','
              << num(sd.x()) << ',' << num(sd.y()) << ',' << num(sd.z()) << ',' << (eps ? num(*eps) : "") << '\n';
  }
  csv.close();
}

// --- errors_over_time.csv: the primary source's per-time means on the 0.1 s grid, with the
// formation error of the TRUTH samples in each bin.
void writeErrorsOverTimeCsv(const ev::RunReport& report, const ev::EvalParams& params, const fs::path& out_dir) {
  struct Row {
    std::optional<double> rel, ma, heading;
    int pairs = 0, formation_n = 0;
    double formation_sum = 0.0;
  };
  std::map<long long, Row> grid;
  if (report.has_primary) {
    const auto& src = report.sources.at(report.primary);
    for (std::size_t k = 0; k < src.bins.size(); ++k) {
      Row& row = grid[std::llround(src.bins[k].t_s / params.bin_s)];
      row.rel = src.bins[k].rel_err_m;
      row.ma = src.rel_err_ma_m[k];
      row.heading = src.bins[k].heading_err_deg;
      row.pairs = src.bins[k].num_pairs;
    }
  }
  for (std::size_t k = 0; k < report.formation.t_s.size(); ++k) {
    Row& row = grid[std::llround(report.formation.t_s[k] / params.bin_s)];
    row.formation_sum += report.formation.mean_err_m[k];
    ++row.formation_n;
  }
  CsvFile csv(out_dir / "errors_over_time.csv",
              "t_s,rel_err_mean_m,rel_err_ma2s_m,heading_err_mean_deg,formation_err_m,num_pairs");
  for (const auto& [key, row] : grid) {
    csv.out() << num(static_cast<double>(key) * params.bin_s, 1) << ',' << (row.rel ? num(*row.rel) : "") << ','
              << (row.ma ? num(*row.ma) : "") << ',' << (row.heading ? num(*row.heading, 3) : "") << ','
              << (row.formation_n ? num(row.formation_sum / row.formation_n) : "") << ',' << row.pairs << '\n';
  }
  csv.close();
}

// --- formation_error.csv (Eq. 34 per follower at every TRUTH sample) and trajectories.csv
// (TRUTH positions in W).
void writeFormationAndTrajectoryCsv(const ev::RunReport& report, const ev::TruthTrack& truth, int64_t t0_utime,
                                    const fs::path& out_dir) {
  CsvFile formation(out_dir / "formation_error.csv", "t_s,id,err_m");
  for (std::size_t k = 0; k < report.formation.t_s.size(); ++k) {
    for (const auto& [id, err_m] : report.formation.err_m[k])
      formation.out() << num(report.formation.t_s[k], 3) << ',' << id << ',' << num(err_m) << '\n';
  }
  formation.close();
  CsvFile csv(out_dir / "trajectories.csv", "t_s,id,x,y,z,yaw_rad");
  for (const auto& sample : truth.samples()) {
    const std::string t = num(static_cast<double>(sample.utime - t0_utime) / 1e6, 3);
    for (const auto& [id, a] : sample.agents) {
      csv.out() << t << ',' << id << ',' << num(a.position_m.x()) << ',' << num(a.position_m.y()) << ','
                << num(a.position_m.z()) << ',' << num(a.yaw_rad) << '\n';
    }
  }
  csv.close();
}

// The headline figures of the primary source (fused if present, else uwb).
struct Headline {
  std::optional<double> rel_mean, rel_after, heading_mean, heading_after;
};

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
void addLogFacts(const ev::RunReport& report, const LogContents& log, const Options& options, json& summary) {
  summary["processes"] = readProcesses(options.processes_path);
  summary["restarts"] = ev::restartsSummary(restartsPath(options), log.output_utimes, summary["t0_utime"].get<int64_t>(), report);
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
  json heartbeats = json::object();
  for (const auto& [channel, s] : log.last_status) heartbeats[channel] = statusJson(s);
  summary["heartbeats"] = heartbeats;
}

json summaryJson(const ev::RunReport& report, const ev::TruthTrack& truth, const LogContents& log,
                 const ev::EvalParams& params, const Options& options) {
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

// PNG plots by scripts/plot_run.py; the ones made are listed in summary.json (written again).
void writePlots(const fs::path& out_dir, json& summary) {
  static const char* const kPlots[] = {"trajectories.png", "relative_error.png", "formation_error.png",
                                       "errors_over_time.png"};
  std::error_code ec;
  for (const char* png : kPlots) fs::remove(out_dir / png, ec);  // no stale plots of an earlier run
  const fs::path script = scriptsDir() / "plot_run.py";
  const auto python = fs::exists(script) ? findPython() : std::nullopt;
  if (!fs::exists(script)) {
    std::fprintf(stderr, "glint-eval: warning: %s not found (set GLINT_SCRIPTS_DIR): no plots\n", script.c_str());
    return;
  }
  if (!python) {
    std::fprintf(stderr,
                 "glint-eval: warning: no python3 with matplotlib and numpy (apt-get install python3-matplotlib "
                 "python3-numpy, or set GLINT_PYTHON): no plots; JSON and CSV written\n");
    return;
  }
  const int rc = runProgram({*python, script.string(), out_dir.string()}, false);
  if (rc != 0) std::fprintf(stderr, "glint-eval: warning: %s exited with %d: plots may be missing\n", script.c_str(), rc);
  json plots = json::array();
  for (const char* png : kPlots) {
    if (fs::exists(out_dir / png)) plots.push_back(png);
  }
  summary["plots"] = plots;
  writeJson(out_dir / "summary.json", summary);
}

void printSummary(const ev::RunReport& report, const json& summary, const fs::path& out_dir) {
  const Headline h = headline(report);
  std::printf("glint-eval: %s, %zu agents, %.1f s, %zu estimates (%s)\n", summary["scenario"].get<std::string>().c_str(),
              summary["agent_ids"].size(), summary["duration_s"].get<double>(), report.errors.size(),
              report.has_primary ? ev::sourceName(report.primary) : "no estimates");
  std::printf("  convergence time   %s\n", showOpt(report.convergence_time_s, "s", 1).c_str());
  std::printf("  relative error     mean %s, after convergence %s\n", showOpt(h.rel_mean, "m").c_str(),
              showOpt(h.rel_after, "m").c_str());
  std::printf("  heading error      mean %s, after convergence %s\n", showOpt(h.heading_mean, "deg", 1).c_str(),
              showOpt(h.heading_after, "deg", 1).c_str());
  std::printf("  formation error    mean %s, after convergence %s\n", showOpt(report.formation_err_mean_m, "m").c_str(),
              showOpt(report.formation_err_after_m, "m").c_str());
  if (const json& d = summary["dataset"]; !d.is_null())
    std::printf("  dataset            %s, %s, heights %s\n", d["format"].get<std::string>().c_str(),
                d["odometry"].get<std::string>().c_str(), d["heights"].get<std::string>().c_str());
  for (const json& p : summary["per_pair"]["pairs"]) {
    const auto show = [](const json& v) { return v.is_null() ? std::string("-") : num(v.get<double>(), 3); };
    std::printf("  pair %d->%d          median %s m, second half %s m, heading median %s deg (%d estimates)\n",
                p["observer"].get<int>(), p["target"].get<int>(), show(p["relative_error_median_m"]).c_str(),
                show(p["relative_error_median_second_half_m"]).c_str(), show(p["heading_error_median_deg"]).c_str(),
                p["estimates"].get<int>());
  }
  const json& rr = summary["robust_ranges"];
  if (rr["joint_ranges"].get<long long>() + rr["pairwise_ranges"].get<long long>() > 0)
    std::printf("  outlier ranges     %lld/%lld down-weighted (joint), %lld/%lld gated (pairwise)\n",
                rr["joint_downweighted"].get<long long>(), rr["joint_ranges"].get<long long>(),
                rr["pairwise_gated"].get<long long>(), rr["pairwise_ranges"].get<long long>());
  const int64_t decode_total = summary["decode_errors"]["total"].get<int64_t>();
  if (decode_total > 0) std::printf("  decode errors      %lld (skipped)\n", static_cast<long long>(decode_total));
  std::printf("  written to %s\n", out_dir.c_str());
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

int run(const Options& options) {
  LogContents log;
  std::string error;
  if (!readLog(options.log_path, log, error, options.swarm_key_path, options.permissions_path, fs::exists(restartsPath(options)))) {
    std::fprintf(stderr, "glint-eval: %s\n", error.c_str());
    return 1;
  }
  int64_t undecodable = 0;
  for (const auto& [channel, n] : log.decode_errors) undecodable += n;
  const bool skipped = log.corrupt_records > 0 || undecodable > 0;
  // A last record cut off (a logger stopped mid-write) loses only that record: a warning, exit 0.
  if (log.truncated_tail_bytes > 0)
    std::fprintf(stderr, "glint-eval: warning: %s ends with a truncated record (%lld bytes, ignored)\n",
                 options.log_path.c_str(), static_cast<long long>(log.truncated_tail_bytes));
  if (skipped)
    std::fprintf(stderr, "glint-eval: %s: skipped %lld corrupt records and %lld undecodable messages%s\n",
                 options.log_path.c_str(), static_cast<long long>(log.corrupt_records),
                 static_cast<long long>(undecodable),
                 options.tolerate_corrupt ? " (tolerated)" : "; the figures cover only the rest (exit 3; --tolerate-corrupt accepts it)");
  if (log.truth.empty()) {
    std::fprintf(stderr, "glint-eval: %s holds no decodable TRUTH message (%lld events): nothing to evaluate against\n",
                 options.log_path.c_str(), static_cast<long long>(log.events));
    return 1;
  }
  const ev::TruthTrack truth(std::move(log.truth));
  const int64_t t0_utime = truth.firstUtime();
  const ev::EvalParams params;
  const ev::RunReport report = ev::evaluateRun(truth, log.estimates, log.shapes, t0_utime, params);

  fs::path out_dir = options.out_dir.empty() ? fs::path(options.log_path).parent_path() : fs::path(options.out_dir);
  if (out_dir.empty()) out_dir = ".";
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) {
    std::fprintf(stderr, "glint-eval: cannot create %s: %s\n", out_dir.c_str(), ec.message().c_str());
    return 2;
  }
  json summary;
  std::vector<ev::PhaseFigures> phases;
  try {
    writeRelativeErrorCsv(report, out_dir);
    writeConsistencyCsv(report, out_dir);
    writeErrorsOverTimeCsv(report, params, out_dir);
    writeFormationAndTrajectoryCsv(report, truth, t0_utime, out_dir);
    summary = summaryJson(report, truth, log, params, options);
    if (!options.phases_path.empty()) phases = addPhases(report, log, t0_utime, options.phases_path, summary);
    writeJson(out_dir / "summary.json", summary);
    if (!options.no_plots) writePlots(out_dir, summary);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "glint-eval: %s\n", e.what());
    return 2;
  }
  printSummary(report, summary, out_dir);
  ev::printPhases(phases);
  return skipped && !options.tolerate_corrupt ? 3 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  CLI::App app{"glint-eval: relative localization, heading and formation errors of a recorded run"};
  app.add_option("LOG", options.log_path, "LCM log written by lcm-logger")->required();
  app.add_option("--out", options.out_dir, "output folder (default: the log's folder)");
  app.add_option("--processes", options.processes_path,
                 "JSON {\"started\": N, \"crashed\": M, \"names\": [...]} from the launcher");
  app.add_option("--scenario-name", options.scenario_name, "scenario name for summary.json");
  app.add_option("--restarts", options.restarts_path, "glint-launch's restarts.json (default: beside --processes)");
  auto* key = app.add_option("--swarm-key", options.swarm_key_path, "the swarm key: count only messages signed with it");
  app.add_option("--permissions", options.permissions_path,
                 "a glint-keys permissions file: count only messages its identities signed on channels they may publish")
      ->excludes(key);
  app.add_option("--phases", options.phases_path, "a run's faults.json (glint-launch): figures per phase");
  app.add_flag("--no-plots", options.no_plots, "write JSON and CSV only");
  app.add_flag("--tolerate-corrupt", options.tolerate_corrupt,
               "exit 0 even when corrupt records or undecodable messages were skipped (default: exit 3)");
  if (const int code = glint::runtime::cli::parse(app, argc, argv); code >= 0) return code;
  try {
    return run(options);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "glint-eval: %s\n", e.what());
    return 2;
  }
}

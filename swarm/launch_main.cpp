// glint-launch: starts a simulated swarm as independent processes over LCM — glint-sim and, per
// aircraft, its agent (glint-agent; glint-sim-agent when the scenario gives it a simulated
// camera), glint-estimator and glint-controller, and with the scenario's autopilot its MAVLink
// bridge (glint-mavlink, against the aircraft's emulated autopilot in glint-sim), and with the
// scenario's uwb device its radio's driver (glint-uwb on the emulated LinkTrack's terminal, started
// once the simulator has named it) — configured by the swarm configuration
// (swarm_config.hpp), records everything with glint-record (or lcm-logger) into the run folder, shows one live
// progress line, and stops everything at the end of the scenario or on Ctrl-C. A process that
// dies is restarted under a policy with back-off and a budget (swarm/supervisor.hpp); only a
// spent budget, or the simulator's death, ends the run (exit code 1, naming it). A scenario's
// `kills:` (swarm/kill_schedule.hpp) are sent on simulated time. restarts.json in the run folder
// records the restarts and kills (glint-eval merges it into summary.json). The progress line's
// formation error is glint-eval's (FormationErrorMean), so the last line printed equals
// summary.json's mean.
// Exit codes: 0 the run finished or was stopped cleanly; 1 a process died beyond its restart
// budget or did not stop cleanly; 2 a rejected command line, scenario or run folder (nothing was
// started).
#include <glint/agent_state_t.hpp>
#include <glint/formation_t.hpp>
#include <glint/odometry_t.hpp>
#include <glint/relative_poses_t.hpp>
#include <glint/status_t.hpp>
#include <glint/truth_t.hpp>
#include <glint/velocity_cmd_t.hpp>
#include <nlohmann/json.hpp>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <set>

#include "controller/controller_process.hpp"
#include "runtime/child_process.hpp"
#include "runtime/cli_checks.hpp"
#include "runtime/process.hpp"
#include "sim/emulated_linktrack.hpp"
#include "swarm/eval.hpp"
#include "swarm/fault_plan.hpp"
#include "swarm/formation_message.hpp"
#include "swarm/host_launch.hpp"
#include "swarm/kill_schedule.hpp"
#include "swarm/live_recovery.hpp"
#include "swarm/process_names.hpp"
#include "swarm/supervised_set.hpp"
#include "swarm/swarm_config.hpp"
#include "swarm/swarm_key.hpp"

namespace fs = std::filesystem;
using glint::runtime::ChildProcess;

namespace {

struct LaunchOptions {
  std::string scenario = "formation-converge";
  double speed = 1.0;
  std::string out_dir;
  bool capture = false;  // the emulated devices' bytes into RUN/capture
  int view_port = 0;     // > 0: glint-view on 127.0.0.1:view_port beside the swarm
  std::string recorder = "glint-record";  // or lcm-logger
  // A supervised process silent on its watchdog this long is restarted; < 0 (the default): 2 s,
  // or 40 ms per process this host starts when more (hangTimeoutFor).
  double hang_timeout_s = -1.0;
  double tau_s = 0.0;  // > 0: override the swarm's forgetting time
  double rejoin_after_s = -1.0;  // >= 0: override every estimator's rejoin silence
  bool record = true;
  std::string buses = "split";  // "split": swarm + onboard + simulator buses; "one": everything on the URL
  // Per host (host_launch.hpp): the aircraft this host runs ("" = all), without the simulator,
  // the multicast TTL (-1: as the URL says), and the wall-clock waits.
  std::string aircraft;
  bool no_sim = false;
  int ttl = -1;
  double wait_swarm_s = 10.0, wait_sim_s = 300.0, sim_silence_s = 10.0;
  std::set<int> local_ids;  // resolved from `aircraft`
  glint::swarm::SwarmOverrides overrides;
  glint::runtime::ProcessOptions process;
  glint::swarm::RestartPolicy restart;
};

// What the progress line shows, on message time.
struct Progress {
  int64_t sim_utime = 0, first_utime = -1, ranges = 0, poses = 0, last_ranges = 0, last_poses = 0;
  glint::eval::FormationErrorMean formation;
  std::optional<glint::eval::FormationShape> shape;  // the latest FORMATION heard
  std::set<std::string> heard;                       // heartbeat channels
  std::unique_ptr<glint::swarm::LiveRecovery> recovery;  // with scheduled kills: their recovery figures
};

void onTruth(const glint::truth_t& t, Progress* p) {
  p->sim_utime = t.utime;
  if (p->first_utime < 0) p->first_utime = t.utime;
  if (p->recovery) p->recovery->onTruth(t);
  if (!p->shape || t.num_agents < 0 || static_cast<int>(t.agent_id.size()) != t.num_agents) return;
  std::map<int, Eigen::Vector3d> positions_m;
  for (int k = 0; k < t.num_agents; ++k) {
    const Eigen::Vector3d x(t.position_m[k][0], t.position_m[k][1], t.position_m[k][2]);
    if (x.allFinite()) positions_m[t.agent_id[k]] = x;
  }
  p->formation.add(positions_m, *p->shape);
}

void onFormation(const glint::formation_t& f, Progress* p) {
  p->shape = glint::eval::toFormationShape(f);
  if (p->recovery) p->recovery->onFormation(f);
}

// With scheduled kills: when each process's output is back, and what recovery needs besides.
void subscribeRecovery(glint::runtime::Bus& bus, Progress& p) {
  bus.subscribe<glint::agent_state_t>("AGENT_STATE_[0-9]+", [&p](const glint::agent_state_t& m, const std::string& c) {
    p.recovery->onOutput(c, m.utime);
  }, 1000);
  bus.subscribe<glint::velocity_cmd_t>("CMD_VEL_[0-9]+", [&p](const glint::velocity_cmd_t& m, const std::string& c) {
    p.recovery->onOutput(c, m.utime);
  }, 1000);
}

// What the progress line (and, with kills, the recovery figures) needs from the bus.
void subscribeProgress(glint::runtime::Bus& bus, Progress& p) {
  bus.subscribe<glint::truth_t>("TRUTH", [&](const glint::truth_t& t, const std::string&) { onTruth(t, &p); }, 200);
  bus.subscribe<glint::formation_t>("FORMATION", [&](const glint::formation_t& f, const std::string&) { onFormation(f, &p); }, 10);
  // Exchanges, as the agents carry them on the swarm bus (each by both ends: the lower id's copy
  // counts). Not UWB_RANGE itself: it lives on the aircraft's own buses or links, and hearing
  // those would wake the launcher for every odometry and command of the swarm.
  bus.subscribe<glint::agent_state_t>("AGENT_STATE_[0-9]+", [&](const glint::agent_state_t& m, const std::string&) {
    for (const auto& r : m.ranges) p.ranges += m.sender_id == std::min(r.initiator_id, r.responder_id);
  }, 1000);
  if (p.recovery) {
    bus.subscribe<glint::relative_poses_t>("REL_POSE_[0-9]+", [&](const glint::relative_poses_t& m, const std::string& c) {
      ++p.poses;
      if (c == "REL_POSE_" + std::to_string(m.sender_id)) p.recovery->onRelPoses(m.sender_id, m, c);
    }, 500);
  } else {
    // Only counted: not decoded (at forty aircraft they are 4 MB a second).
    bus.subscribeRecording("REL_POSE_[0-9]+", [&](int64_t, const void*, uint32_t, const std::string&) { ++p.poses; }, 500);
  }
  if (p.recovery) subscribeRecovery(bus, p);
  bus.subscribe<glint::status_t>("STATUS_.*", [&](const glint::status_t& s, const std::string& c) {
    if (s.process != "glint-launch") p.heard.insert(c);
  }, 1000);
}

std::string progressLine(const Progress& p, double duration_s, double since_s) {
  auto show = [](std::optional<double> v) {
    char b[16];
    if (!v) return std::string("  -  ");
    std::snprintf(b, sizeof(b), "%.3f", *v);
    return std::string(b);
  };
  char line[256];
  std::snprintf(line, sizeof(line),
                "t %6.1f / %.0f s | ranges %5.0f/s | rel poses %4.0f/s | formation error %s m (mean %s m)",
                p.sim_utime * 1e-6, duration_s, (p.ranges - p.last_ranges) / since_s,
                (p.poses - p.last_poses) / since_s, show(p.formation.last()).c_str(), show(p.formation.mean()).c_str());
  return line;
}

// runs/<scenario>-<local time>.
std::string defaultRunFolder(const std::string& scenario) {
  char stamp[32];
  const std::time_t now = std::time(nullptr);
  std::strftime(stamp, sizeof(stamp), "%Y%m%d-%H%M%S", std::localtime(&now));
  return "runs/" + scenario + "-" + stamp;
}

// The identities folder as every child needs it: absolute. Each child finds its own key in it; one
// key named for all of them (--identity-key) would not be theirs.
void absoluteIdentities(glint::runtime::ProcessOptions& options) {
  if (!options.identity_key_path.empty() || !options.permissions_path.empty())
    throw std::runtime_error("glint-launch takes --identities DIR (a glint-keys folder), not --identity-key/--permissions");
  if (!options.identities_dir.empty()) options.identities_dir = fs::absolute(options.identities_dir).string();
}

// The swarm's buses (docs/buses.md): with --buses split on udpm, the swarm bus (the URL), the
// simulator's on the next port and each aircraft's link to it, telemetry and command (the URL's
// TTL: they reach the aircraft of other hosts), each aircraft's onboard bus (ttl=0); otherwise the
// URL alone.
struct SwarmBuses {
  bool split = false;
  std::string swarm, sim, telemetry, command;
  glint::runtime::BusPlacement placement;
  std::set<int> all_ids;
  std::string onboard(int id) const { return glint::runtime::onboardBusUrl(swarm, id); }
  std::string link(int id) const { return std::to_string(id) + "=" + glint::runtime::linkBusUrl(swarm, id); }
  // A regex of every channel on the onboard buses: "(BLOBS|CAMERA|REL_POSE)(_[0-9]+)?".
  std::string onboardChannels() const {
    std::string bases;
    for (const auto& [base, place] : placement.table())
      if (place == glint::runtime::BusPlace::kOnboard) bases += (bases.empty() ? "" : "|") + base;
    return "(" + bases + ")(_[0-9]+)?";
  }
  // The simulator's host hears every aircraft's link (the simulator is on all of them): its
  // recorder keeps them all; another host only its own aircraft's.
  std::set<int> simHostLinks(const LaunchOptions& opt) const { return opt.no_sim ? std::set<int>{} : all_ids; }
  // A child's buses besides its --lcm-url: an aircraft's process (id >= 0) its onboard bus and its
  // link, the simulator (id -1, link_ids: every aircraft) the links, a ground tool every onboard
  // bus and link in ground_ids (and the links in link_ids).
  glint::runtime::ProcessOptions options(int id, const std::set<int>& ground_ids = {}, const std::set<int>& link_ids = {}) const {
    glint::runtime::ProcessOptions o;
    if (!split) return o;
    o.sim_url = sim;
    o.telemetry_url = telemetry;
    o.command_url = command;
    std::set<int> onboards = ground_ids, links = link_ids;
    if (id >= 0) onboards.insert(id);
    links.insert(onboards.begin(), onboards.end());
    for (const int g : onboards) o.onboard_urls.push_back(onboard(g));
    for (const int l : links) o.link_urls.push_back(link(l));
    o.bus_placement = placement.overrides();
    return o;
  }
  // The same as command-line arguments.
  std::vector<std::string> args(int id, const std::set<int>& ground_ids = {}, const std::set<int>& link_ids = {}) const {
    if (!split) return {};
    const glint::runtime::ProcessOptions o = options(id, ground_ids, link_ids);
    std::vector<std::string> out{"--sim-url", o.sim_url, "--telemetry-url", o.telemetry_url, "--command-url", o.command_url};
    for (const auto& u : o.onboard_urls) out.insert(out.end(), {"--onboard-url", u});
    for (const auto& l : o.link_urls) out.insert(out.end(), {"--link-url", l});
    if (!o.bus_placement.empty()) out.insert(out.end(), {"--bus-placement", o.bus_placement});
    return out;
  }
  // RUN/buses.json: which bus carried what (glint-eval splits summary.json's traffic by it).
  void write(const std::string& out_dir, const std::set<int>& ids) const {
    nlohmann::json j{{"mode", split ? "split" : "one"}, {"swarm", swarm}};
    if (split) {
      j["sim"] = sim;
      j["telemetry"] = telemetry;
      j["command"] = command;
      for (const int id : ids) j["onboard"][std::to_string(id)] = onboard(id);
      for (const int id : ids) j["link"][std::to_string(id)] = glint::runtime::linkBusUrl(swarm, id);
      j["placement"] = placement.overrides();
      nlohmann::json table = nlohmann::json::object();
      for (const auto& [base, place] : placement.table()) table[base] = glint::runtime::toString(place);
      j["table"] = table;
    }
    std::ofstream(fs::path(out_dir) / "buses.json") << j.dump(2) << "\n";
  }
  // The launcher's own buses: what its recorder records.
  void apply(glint::runtime::ProcessOptions& into, const std::set<int>& ground_ids, const std::set<int>& link_ids) const {
    if (!split) return;
    const glint::runtime::ProcessOptions o = options(-1, ground_ids, link_ids);
    into.sim_url = o.sim_url;
    into.telemetry_url = o.telemetry_url;
    into.command_url = o.command_url;
    into.onboard_urls = o.onboard_urls;
    into.link_urls = o.link_urls;
    into.bus_placement = o.bus_placement;
  }
};

SwarmBuses swarmBuses(const std::string& mode, const std::string& url, const glint::swarm::SwarmConfig& config) {
  SwarmBuses b;
  b.swarm = url;
  b.split = mode == "split" && url.rfind("udpm://", 0) == 0;
  if (!b.split) return b;
  b.sim = glint::runtime::simBusUrl(url);
  b.telemetry = glint::runtime::telemetryBusUrl(url);
  b.command = glint::runtime::commandBusUrl(url);
  for (const auto& a : config.aircraft) b.all_ids.insert(a.id);
  b.placement = glint::swarm::busPlacement(config);
  glint::runtime::linkBusUrl(url, config.scenario.numAgents() - 1);  // every aircraft's ports exist (throws)
  return b;
}

// The bus options of a child: its id, the URLs, the swarm key or the identities folder (each
// child signs with its own key from it), or --insecure, as the launcher was told.
std::vector<std::string> withBus(std::vector<std::string> argv, int id, const std::string& url,
                                 const glint::runtime::ProcessOptions& bus, const std::vector<std::string>& buses = {}) {
  std::vector<std::string> head{argv.front()};
  if (id >= 0) head.insert(head.end(), {"--id", std::to_string(id)});
  head.insert(head.end(), {"--lcm-url", url});
  head.insert(head.end(), buses.begin(), buses.end());
  if (!bus.swarm_key_path.empty()) head.insert(head.end(), {"--swarm-key", bus.swarm_key_path});
  if (!bus.identities_dir.empty()) head.insert(head.end(), {"--identities", bus.identities_dir});
  if (bus.insecure) head.push_back("--insecure");
  head.insert(head.end(), argv.begin() + 1, argv.end());
  return head;
}

constexpr const char* kViewProcessName = "glint-view";

// The default watchdog: 2 s, longer on a host crowded with processes. A loop that is merely not
// scheduled is not hung: at forty aircraft 121 processes share two cores, and a joint solve that
// takes 0.2 s of CPU can take seconds of wall time; a 2 s watchdog then killed healthy estimators
// in waves (each restart's resume adding to the load).
double hangTimeoutFor(const glint::swarm::SwarmConfig& config, const std::set<int>& local_ids) {
  // Counted from the very lists the launcher starts (argv and all: cheap), so the count cannot
  // drift from what runs when an aircraft gains a bridge or a driver.
  std::size_t processes = 1;  // the simulator
  for (const auto& a : config.aircraft)
    if (local_ids.count(a.id)) processes += glint::swarm::aircraftProcesses(config, a, "", "").size();
  return std::max(2.0, 0.04 * static_cast<double>(processes));
}

class Launcher {
 public:
  Launcher(const LaunchOptions& opt, glint::swarm::SwarmConfig config, std::string url, SwarmBuses buses)
      : opt_(opt), config_(std::move(config)), url_(std::move(url)), buses_(std::move(buses)),
        bin_dir_(fs::canonical("/proc/self/exe").parent_path().string()),
        set_(opt.restart, (fs::path(opt.out_dir) / "logs").string()) {
    set_.setHangTimeout(opt.hang_timeout_s);
  }

  // Testing: the scenario's faults, over the launcher's own --fault-* (which go to every process).
  void setFaults(glint::swarm::FaultPlan plan, glint::runtime::FaultSpec base) {
    plan_ = std::move(plan);
    base_ = std::move(base);
  }

  // Every aircraft's process is supervised; the simulator is the swarm's clock: its end (exit 0)
  // ends the run, its death fails it.
  void start(const std::string& label, std::vector<std::string> argv) {
    // The view watches the swarm under test: no injected faults of its own.
    if (label != kViewProcessName)
      for (auto& a : glint::runtime::faultArgs(glint::swarm::faultsForProcess(plan_, label, base_))) argv.push_back(a);
    const bool sim = label == glint::swarm::kSimProcessName;
    set_.start(label, std::move(argv), /*supervised=*/!sim, /*ends_run=*/sim);
  }

  // Per aircraft of this host: agent, estimator, controller (and with an autopilot its bridge);
  // each with exactly the configured settings (swarm_config.hpp: aircraftProcesses).
  void startAircraft() {
    for (const auto& a : config_.aircraft) {
      if (opt_.local_ids.count(a.id) == 0) continue;  // another host's aircraft
      for (auto& p : glint::swarm::aircraftProcesses(config_, a, bin_dir_, opt_.out_dir))
        start(p.name, withBus(std::move(p.argv), a.id, url_, opt_.process, buses_.args(a.id)));
    }
  }

  // Every binary this host starts must be there (a scenario with an autopilot needs glint-mavlink).
  std::string missingBinary() const {
    std::vector<std::string> binaries;
    if (!opt_.no_sim) binaries.push_back(bin_dir_ + "/glint-sim");
    if (opt_.record && opt_.recorder == "glint-record") binaries.push_back(bin_dir_ + "/glint-record");
    if (opt_.view_port > 0) binaries.push_back(bin_dir_ + "/glint-view");
    for (const auto& a : config_.aircraft) {
      if (opt_.local_ids.count(a.id) == 0) continue;
      for (const auto& p : glint::swarm::aircraftProcesses(config_, a, bin_dir_, opt_.out_dir)) binaries.push_back(p.argv.front());
      for (const auto& p : glint::swarm::uwbProcesses(config_, a, bin_dir_, "-")) binaries.push_back(p.argv.front());
    }
    for (const auto& b : binaries)
      if (::access(b.c_str(), X_OK) != 0) return b;
    return "";
  }

  // glint-view beside the swarm, supervised like an aircraft's process (docs/view.md).
  void startView() {
    if (opt_.view_port <= 0) return;
    start(kViewProcessName, withBus({bin_dir_ + "/glint-view", "--port", std::to_string(opt_.view_port), "--bind", "127.0.0.1"},
                                -1, url_, opt_.process, buses_.args(-1, opt_.local_ids)));
    spdlog::info("live view: http://127.0.0.1:{}/ (glint-view)", opt_.view_port);
  }

  void startSim() {
    const std::string run_dir = fs::absolute(opt_.out_dir).lexically_normal().string();
    for (const auto& a : config_.aircraft) {  // a reused run folder: no earlier run's terminals
      std::error_code ec;
      fs::remove(glint::sim::linktrackPtyFile(run_dir, a.id), ec);
    }
    std::vector<std::string> sim{bin_dir_ + "/glint-sim"};
    for (auto& s : glint::swarm::simArgs(config_, opt_.speed, run_dir)) sim.push_back(s);
    std::set<int> every;
    for (const auto& a : config_.aircraft) every.insert(a.id);
    start(glint::swarm::kSimProcessName, withBus(sim, -1, url_, opt_.process, buses_.args(-1, {}, every)));
  }

  // With the scenario's uwb device: once the simulator named every radio's terminal
  // (RUN/linktrack_<i>.pty, written before its clock starts), each local aircraft's glint-uwb on
  // it, supervised (a restarted driver reopens the same terminal: the simulator holds it open).
  // The terminals' names, or the reason they are not there.
  std::string startUwbDrivers(glint::runtime::Bus& bus, double wait_s) {
    if (!glint::swarm::usesLinkTrack(config_)) return "";
    const std::string run_dir = fs::absolute(opt_.out_dir).lexically_normal().string();
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(static_cast<int64_t>(wait_s * 1e3));
    std::map<int, std::string> devices;
    while (devices.size() < opt_.local_ids.size()) {
      for (const int id : opt_.local_ids) {
        std::ifstream in(glint::sim::linktrackPtyFile(run_dir, id));
        std::string path;
        if (in && std::getline(in, path) && !path.empty()) devices[id] = path;
      }
      if (devices.size() == opt_.local_ids.size()) break;
      if (std::chrono::steady_clock::now() > deadline || glint::runtime::Process::stopFlag())
        return "the simulator named " + std::to_string(devices.size()) + " of " + std::to_string(opt_.local_ids.size()) +
               " LinkTrack terminals in " + run_dir;
      bus.spinOnce(20);
    }
    for (const auto& a : config_.aircraft) {
      if (devices.count(a.id) == 0) continue;
      for (auto& p : glint::swarm::uwbProcesses(config_, a, bin_dir_, devices[a.id]))
        start(p.name, withBus(std::move(p.argv), a.id, url_, opt_.process, buses_.args(a.id)));
    }
    spdlog::info("{} glint-uwb drivers on the emulated LinkTracks' terminals ({}..{})", devices.size(), devices.begin()->second,
                 devices.rbegin()->second);
    return "";
  }

  // Restarts what is due; the fatal death ("" if none); *finished when the simulator ended the
  // scenario. Sends the scheduled kills that are due on simulated time.
  std::string firstDeath(bool* finished, const Progress& p) {
    const double sim_s = p.first_utime < 0 ? -1.0 : (p.sim_utime - p.first_utime) * 1e-6;
    while (p.first_utime >= 0 && next_kill_ < kills_.size() && kills_[next_kill_].at_s <= sim_s) {
      const auto& k = kills_[next_kill_++];
      const bool sent = set_.signal(k.process, k.signal);
      set_.noteKill(k.process, k.signal_name, k.at_s, sim_s, sent);
      if (p.recovery && sent) p.recovery->noteKill(k.process, sim_s);
      spdlog::info("scheduled kill at {:.1f} s: SIG{} to {}{}", sim_s, k.signal_name, k.process, sent ? "" : " (not running)");
    }
    const double now_s = std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
    return set_.poll(now_s, sim_s, finished);
  }

  void setKills(std::vector<glint::swarm::ScheduledKill> kills) { kills_ = std::move(kills); }

  // Stops every process; the names of those that did not stop cleanly.
  std::vector<std::string> stopAll() { return set_.stopAll(); }

  void writeProcesses(const std::vector<std::string>& crashed) const {
    nlohmann::json processes;
    processes["started"] = set_.size();
    processes["crashed"] = crashed.size();
    processes["crashed_names"] = crashed;
    processes["names"] = set_.names();
    processes["restarts"] = set_.totalRestarts();
    processes["argv"] = set_.argvByName();
    std::ofstream(fs::path(opt_.out_dir) / "processes.json") << processes.dump(2) << "\n";
    std::ofstream(fs::path(opt_.out_dir) / "restarts.json") << set_.record().dump(2) << "\n";
  }

  size_t size() const { return set_.size(); }
  // The processes each aircraft has (3, or 4 with the bridge to its autopilot).
  int processesPerAircraft() const {
    return static_cast<int>(glint::swarm::aircraftProcessKinds(config_.scenario.autopilot.enabled).size());
  }
  const std::string& binDir() const { return bin_dir_; }
  const std::string& scenarioPath() const { return config_.scenario_path; }

 private:
  const LaunchOptions& opt_;
  glint::swarm::SwarmConfig config_;
  std::string url_;
  SwarmBuses buses_;
  std::string bin_dir_;
  glint::swarm::SupervisedSet set_;
  std::vector<glint::swarm::ScheduledKill> kills_;
  size_t next_kill_ = 0;
  glint::swarm::FaultPlan plan_;
  glint::runtime::FaultSpec base_;
};

void parse(CLI::App& app, LaunchOptions& opt) {
  glint::runtime::addCommonOptions(app, opt.process, /*with_id=*/false);
  app.add_option("--scenario", opt.scenario, "scenario name (config/scenarios/NAME.yaml) or path");
  using glint::runtime::cli::InRange;
  using glint::runtime::cli::Positive;
  app.add_option("--agents", opt.overrides.agents, "number of aircraft (default: the scenario's)")
      ->check(InRange(1, glint::sim::kMaxAgents));
  app.add_option("--duration", opt.overrides.duration_s, "simulated seconds (default: the scenario's)")
      ->check(Positive(glint::sim::kMaxDurationS));
  app.add_option("--speed", opt.speed, "real-time factor of the simulator")->check(InRange(0.01, glint::sim::kMaxSpeed));
  app.add_option("--seed", opt.overrides.seed, "random seed (default: the scenario's)")->check(CLI::NonNegativeNumber);
  app.add_option("--out", opt.out_dir, "run folder (default runs/<scenario>-<time>)");
  app.add_option_function<std::string>(
         "--estimator", [&opt](const std::string& name) { opt.overrides.estimator = *glint::estimator::parseEstimatorKind(name); },
         "UWB estimator of every agent: aml or ekf")
      ->check(CLI::IsMember({"aml", "ekf"}));
  app.add_option("--tau", opt.tau_s, "forgetting time constant of every UWB estimator, s (default: the swarm's)")
      ->check(Positive(3600.0));
  app.add_option("--joint", opt.overrides.joint, "joint refinement of every estimator: auto (on for aml, off for ekf), on, off")
      ->check(CLI::IsMember({"auto", "on", "off"}));
  app.add_option("--rejoin-after", opt.rejoin_after_s,
                 "every estimator: a neighbour silent for longer, s, starts afresh, invalid until re-acquired (0, default: off)")
      ->check(InRange(0.0, 600.0));
  app.add_flag("!--no-record", opt.record, "do not record the run");
  app.add_option("--buses", opt.buses,
                 "split (default): the swarm bus on the URL, the simulator's bus on its next port, each aircraft's "
                 "onboard bus on port + 2 + id (ttl=0; docs/buses.md); one: every channel on the URL")
      ->check(CLI::IsMember({"split", "one"}));
  app.add_option("--recorder", opt.recorder,
                 "what records the run: glint-record (counts every message it could not record; RUN/recorder.json) "
                 "or lcm-logger (LCM's own, which drops silently when its 30-message queue overflows)")
      ->check(CLI::IsMember({"glint-record", "lcm-logger"}));
  app.add_option("--view", opt.view_port,
                 "start glint-view, the live view in the browser, on http://127.0.0.1:PORT/ (read-only; docs/view.md)")
      ->expected(0, 1)
      ->default_str("8080")
      ->check(CLI::Range(1, 65535));
  app.add_flag("--capture", opt.capture,
               "write what the emulated devices send into RUN/capture: each LinkTrack radio's bytes "
               "(linktrack_<i>.bin) and each simulated camera's frames (camera_<i>.mkv, lossless, with camera_<i>.csv)");
  app.add_option("--autopilot-address", opt.overrides.autopilot_address,
                 "with the scenario's autopilot: the IPv4 address of the simulator's host, where the emulated autopilots "
                 "listen and every host's bridges send (default: the scenario's autopilot.address)")
      ->check(CLI::ValidIPV4);
  app.add_option("--hang-timeout", opt.hang_timeout_s,
                 "restart a process whose loop stopped pinging its watchdog for this long, s (wall clock; 0: off; default 2, "
                 "or 40 ms per process this host starts when more: 4.8 s at forty aircraft)")
      ->check(glint::runtime::cli::InRange(0.0, 3600.0));
  app.add_option("--restart-budget", opt.restart.budget, "restarts allowed per process over the run (0: a death fails the run)")
      ->check(CLI::Range(0, 1000));
  app.add_option("--restart-backoff", opt.restart.backoff_initial_s, "wait before the first restart of a series, s (doubling; default 0.1)")
      ->check(InRange(0.0, 60.0));
  app.add_option("--restart-backoff-max", opt.restart.backoff_max_s, "longest wait before a restart, s")
      ->check(InRange(0.0, 600.0));
  // A swarm across hosts (README, "A swarm across hosts").
  app.add_option("--aircraft", opt.aircraft, "only these aircraft's processes on this host, e.g. 0,1 (default: all)");
  app.add_flag("--no-sim", opt.no_sim, "no simulator on this host: wait for another host's (TRUTH/ODOM) and stop at the scenario's end");
  app.add_option("--ttl", opt.ttl, "multicast TTL of the udpm URL: 0 stays on this host, 1 crosses the LAN")
      ->check(InRange(0, 1));
  app.add_option("--wait-swarm", opt.wait_swarm_s, "with the simulator: seconds to wait for every aircraft's heartbeats before it starts")
      ->check(InRange(0.0, 3600.0));
  app.add_option("--wait-sim", opt.wait_sim_s, "with --no-sim: seconds to wait for the simulator")->check(Positive(86400.0));
  app.add_option("--sim-silence", opt.sim_silence_s, "with --no-sim: seconds the simulator may fall silent before the run is given up")
      ->check(Positive(3600.0));
}

// This host's share of the swarm: its aircraft, and the URL with the TTL it sends with. Throws
// with the reason (a bad --aircraft, --ttl on a URL that is not udpm).
std::string configureHost(LaunchOptions& opt, int num_agents, const std::string& url) {
  if (opt.aircraft.empty()) {
    for (int id = 0; id < num_agents; ++id) opt.local_ids.insert(id);
  } else {
    try {
      opt.local_ids = glint::swarm::parseAircraftList(opt.aircraft, num_agents);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(std::string("--aircraft: ") + e.what());
    }
  }
  std::string host_url = url;
  try {
    if (opt.ttl >= 0) host_url = glint::swarm::withTtl(url, opt.ttl);
    // One LAN at most: a swarm's traffic is never routed beyond it.
    if (host_url.rfind("udpm://", 0) == 0 && glint::swarm::udpmTtl(host_url) > 1)
      throw std::invalid_argument("ttl=" + std::to_string(glint::swarm::udpmTtl(host_url)) +
                                  " would route the swarm beyond its LAN (0: this host, 1: the LAN)");
    if (host_url.rfind("udpm://", 0) == 0 && glint::swarm::udpmTtl(host_url) > 0 &&
        glint::swarm::multicastRouteInterface() == "lo")
      spdlog::warn("ttl {} but multicast is routed to lo: no other host will hear this one (route 224.0.0.0/4 to the "
                   "LAN interface: ip route replace 224.0.0.0/4 dev IFACE)", glint::swarm::udpmTtl(host_url));
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(std::string("--ttl/--lcm-url: ") + e.what());
  }
  return host_url;
}

// RUN/faults.json: the phases glint-eval reports on and every process's injected faults (as its
// arguments); throws when a process's faults are out of range. Nothing when there are none.
void writeFaultsJson(const glint::swarm::FaultPlan& plan, const glint::runtime::FaultSpec& base,
                     const glint::swarm::SwarmConfig& config, const std::string& out_dir) {
  nlohmann::json j;
  std::vector<std::string> labels{glint::swarm::kSimProcessName};
  for (const auto& a : config.aircraft)
    for (const auto& kind : glint::swarm::aircraftProcessKinds(config.scenario.autopilot.enabled, glint::swarm::usesLinkTrack(config)))
      labels.push_back(glint::swarm::processName(kind, a.id));
  bool any = !plan.phases.empty();
  for (const auto& label : labels) {
    const auto spec = glint::swarm::faultsForProcess(plan, label, base);
    if (spec.any()) j["processes"][label] = glint::runtime::faultArgsText(spec);
    any = any || spec.any();
  }
  for (const auto& p : plan.phases) j["phases"].push_back({{"name", p.name}, {"from_s", p.from_s}, {"to_s", p.to_s}});
  if (any) std::ofstream(fs::path(out_dir) / "faults.json") << j.dump(2) << "\n";
}

// Runs until the scenario ends, Ctrl-C or a death; returns the death ("" if none).
std::string watch(glint::runtime::Bus& bus, Launcher& launcher, Progress& p, double duration_s, bool* finished,
                  glint::swarm::SimulatorWatch* remote_sim) {
  const bool tty = isatty(STDOUT_FILENO);
  std::string died;
  auto last_print = std::chrono::steady_clock::now();
  while (!glint::runtime::Process::stopFlag()) {
    bus.spinOnce(20);
    died = launcher.firstDeath(finished, p);
    if (remote_sim) {  // another host's simulator: its end, or its silence
      using State = glint::swarm::SimulatorWatch::State;
      const State state = remote_sim->poll(std::chrono::steady_clock::now());
      *finished = state == State::kFinished;
      if (state == State::kNeverHeard || state == State::kSilent) died = remote_sim->describe();
    }
    if (*finished || !died.empty()) break;
    const auto now = std::chrono::steady_clock::now();
    const double since_s = std::chrono::duration<double>(now - last_print).count();
    if (since_s < (tty ? 1.0 : 5.0)) continue;
    const std::string line = progressLine(p, duration_s, since_s);
    p.last_ranges = p.ranges;
    p.last_poses = p.poses;
    last_print = now;
    if (tty) std::printf("\r%s", line.c_str()); else std::printf("%s\n", line.c_str());
    std::fflush(stdout);
  }
  // The final lines: the whole run's mean, which summary.json's formation_error_m.mean equals
  // (the same function over the same TRUTH samples, unless the recorder lost one).
  // Over the time since the last line: its counts are since then (a fixed second overstated them).
  const double since_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - last_print).count();
  std::printf("%s%s\n", tty ? "\r" : "", progressLine(p, duration_s, std::max(since_s, 1e-3)).c_str());
  if (const auto mean = p.formation.mean()) std::printf("formation error over the run: mean %.6f m (%zu samples)\n", *mean, p.formation.count());
  return died;
}

// Starts the simulator here, once the whole swarm (on any host) sent its heartbeats; or, with
// --no-sim, returns the watch that follows another host's simulator.
std::unique_ptr<glint::swarm::SimulatorWatch> startSimulator(const LaunchOptions& opt, glint::runtime::Bus& bus,
                                                             Launcher& launcher, Progress& p, int n, double duration_s) {
  if (opt.no_sim) {
    // Another host's simulator: the run follows its time (TRUTH, or this host's ODOM_<i>).
    auto watch = std::make_unique<glint::swarm::SimulatorWatch>(duration_s, opt.wait_sim_s, opt.sim_silence_s,
                                                                 std::chrono::steady_clock::now());
    auto on_time = [w = watch.get()](int64_t utime, const std::string& c) { w->onTime(c, utime, std::chrono::steady_clock::now()); };
    bus.subscribe<glint::truth_t>("TRUTH", [on_time](const glint::truth_t& t, const std::string& c) { on_time(t.utime, c); }, 200);
    for (const int id : opt.local_ids)
      bus.subscribe<glint::odometry_t>(glint::runtime::channel("ODOM", id),
                                       [on_time](const glint::odometry_t& o, const std::string& c) { on_time(o.utime, c); }, 200);
    spdlog::info("{} processes started (aircraft {}), no simulator on this host: waiting for it up to {} s; run folder {}",
                 launcher.size(), opt.aircraft.empty() ? "all" : opt.aircraft, opt.wait_sim_s, opt.out_dir);
    return watch;
  }
  const auto wait_deadline = std::chrono::steady_clock::now() +
                             std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(opt.wait_swarm_s));
  const int expected = launcher.processesPerAircraft() * n;
  while (static_cast<int>(p.heard.size()) < expected && std::chrono::steady_clock::now() < wait_deadline &&
         !glint::runtime::Process::stopFlag())
    bus.spinOnce(50);
  const size_t heartbeats_from = p.heard.size();
  launcher.startSim();
  if (const std::string why = launcher.startUwbDrivers(bus, 10.0); !why.empty()) {
    spdlog::error("{}: no ranges without the drivers; stopping", why);
    glint::runtime::Process::stopFlag() = true;
  }
  spdlog::info("{} processes started ({} of the swarm's {} heartbeats before the simulator); run folder {}",
               launcher.size(), heartbeats_from, expected, opt.out_dir);
  return nullptr;
}

// The run's recorder (not supervised: it outlives every other process): glint-record or
// lcm-logger; nullptr without --record.
std::unique_ptr<ChildProcess> startRecorder(const LaunchOptions& opt, const std::string& bin_dir, const std::string& url,
                                            const SwarmBuses& buses, const std::string& log_path) {
  if (!opt.record) return nullptr;
  if (opt.recorder == "lcm-logger")
    return std::make_unique<ChildProcess>(std::vector<std::string>{"lcm-logger", "-f", "--lcm-url=" + url, log_path},
                                          (fs::path(opt.out_dir) / "logs" / "lcm-logger.log").string());
  // The bus options as every child gets them (the key signs its own heartbeat).
  auto argv = withBus({bin_dir + "/glint-record", "--out", log_path, "--summary",
                             (fs::path(opt.out_dir) / "recorder.json").string()},
                            -1, url, opt.process, buses.args(-1, opt.local_ids, buses.simHostLinks(opt)));
  // A host without the simulator (another host's aircraft and ground station beside): its share
  // of the run is what only it hears, its aircraft's onboard buses; glint-log-join joins them.
  if (buses.split && opt.no_sim) argv.insert(argv.end(), {"--channels", buses.onboardChannels()});
  return std::make_unique<ChildProcess>(argv, (fs::path(opt.out_dir) / "logs" / "glint-record.log").string());
}

// Stops the recorder last, so that it keeps every process's final heartbeat; glint-record's last
// line (what it recorded and what it could not) goes into the launcher's log.
void stopRecorder(const LaunchOptions& opt, ChildProcess* recorder) {
  if (recorder == nullptr) return;
  recorder->stop(std::chrono::milliseconds(3000), SIGINT);
  if (opt.recorder != "glint-record") return;
  const std::string out = recorder->output();
  const auto at = out.rfind("glint-record: ");
  if (at != std::string::npos) spdlog::info("{}", out.substr(at, out.find('\n', at) - at));
}

}  // namespace

int main(int argc, char** argv) {
  LaunchOptions opt;
  CLI::App app{"glint-launch: a simulated swarm as independent processes over LCM"};
  parse(app, opt);
  if (const int code = glint::runtime::cli::parse(app, argc, argv); code >= 0) return code;
  if (opt.tau_s > 0) opt.overrides.tau_s = opt.tau_s;
  if (opt.rejoin_after_s >= 0) opt.overrides.rejoin_after_s = opt.rejoin_after_s;

  glint::swarm::SwarmConfig config;
  glint::swarm::FaultPlan plan;
  glint::runtime::FaultSpec fault_base;
  std::vector<glint::swarm::ScheduledKill> kills;
  std::unique_ptr<glint::runtime::Process> self;
  std::string url = glint::runtime::resolveLcmUrl(opt.process.lcm_url);
  SwarmBuses buses;
  try {
    config = glint::swarm::configureSwarm(opt.scenario, opt.overrides);
    config.sim_speed = opt.speed;
    url = opt.process.lcm_url = configureHost(opt, config.scenario.numAgents(), url);
    if (opt.out_dir.empty()) opt.out_dir = defaultRunFolder(config.scenario.name);
    if (opt.no_sim && glint::swarm::usesLinkTrack(config))
      throw std::runtime_error("--no-sim: scenario " + config.scenario.name +
                               " has uwb device linktrack, whose emulated radios are terminals on the simulator's host");
    if (const std::string why = glint::swarm::checkPolicy(opt.restart); !why.empty())
      throw std::runtime_error("--restart-backoff-max: " + why);
    std::vector<int> ids;
    for (const auto& a : config.aircraft) ids.push_back(a.id);
    kills = glint::swarm::loadKills(config.scenario_path, ids, config.scenario.duration_s, config.scenario.autopilot.enabled,
                                    glint::swarm::usesLinkTrack(config));
    if (config.scenario.numAgents() > glint::sim::kMaxAgents)
      throw std::runtime_error("the scenario has " + std::to_string(config.scenario.numAgents()) +
                               " aircraft: glint-launch starts at most " + std::to_string(glint::sim::kMaxAgents));
    std::error_code ec;
    fs::remove_all(fs::path(opt.out_dir) / "checkpoints", ec);  // a reused folder: no earlier run's state
    fs::create_directories(fs::path(opt.out_dir) / "logs", ec);
    if (ec || !fs::is_directory(fs::path(opt.out_dir) / "logs"))
      throw std::runtime_error("cannot create the run folder " + opt.out_dir + ": " +
                               (ec ? ec.message() : std::string("not a folder")));
    if (opt.capture) {
      config.capture_dir = (fs::path(opt.out_dir) / "capture").string();
      fs::create_directories(config.capture_dir, ec);
      if (ec) throw std::runtime_error("cannot create " + config.capture_dir + ": " + ec.message());
    }
    opt.process.id = -1;
    plan = glint::swarm::loadFaultPlan(config.scenario_path);
    fault_base = opt.process.faults;  // the launcher's --fault-* are for its children
    opt.process.faults = glint::runtime::FaultSpec{};
    writeFaultsJson(plan, fault_base, config, opt.out_dir);  // checks every process's faults
    // The children get the key file too (--swarm-key, else the scenario's swarm_key).
    opt.process.swarm_key_path = glint::swarm::runSwarmKeyPath(opt.process.swarm_key_path, config);
    absoluteIdentities(opt.process);
    if (opt.buses == "split" && opt.recorder == "lcm-logger")
      throw std::runtime_error("--recorder lcm-logger records one bus: give --buses one with it");
    buses = swarmBuses(opt.buses, url, config);
    buses.apply(opt.process, opt.local_ids, buses.simHostLinks(opt));  // the launcher hears what the recorder records
    self = std::make_unique<glint::runtime::Process>("glint-launch", opt.process);
  } catch (const std::exception& e) {
    std::cerr << "glint-launch: error: " << e.what() << "\n";
    return 2;
  }
  const int n = config.scenario.numAgents();
  const double duration_s = config.scenario.duration_s;
  auto& bus = self->bus();
  const std::string log_path = (fs::path(opt.out_dir) / "swarm.lcmlog").string();
  buses.write(opt.out_dir, opt.local_ids);
  if (opt.hang_timeout_s < 0) opt.hang_timeout_s = hangTimeoutFor(config, opt.local_ids);
  Launcher launcher(opt, std::move(config), url, buses);
  if (const std::string missing = launcher.missingBinary(); !missing.empty()) {
    std::cerr << "glint-launch: error: " << missing << " is missing or not executable (build it: cmake --build build)\n";
    return 2;
  }
  std::unique_ptr<ChildProcess> logger = startRecorder(opt, launcher.binDir(), url, buses, log_path);
  spdlog::info("this host: aircraft {}{}; binaries {}, scenario {}", opt.aircraft.empty() ? "all" : opt.aircraft,
               opt.no_sim ? ", no simulator" : "", launcher.binDir(), launcher.scenarioPath());
  launcher.setFaults(plan, fault_base);
  Progress p;
  if (!kills.empty()) p.recovery = std::make_unique<glint::swarm::LiveRecovery>();
  launcher.setKills(std::move(kills));
  launcher.startAircraft();
  launcher.startView();

  subscribeProgress(bus, p);

  const std::unique_ptr<glint::swarm::SimulatorWatch> remote_sim = startSimulator(opt, bus, launcher, p, n, duration_s);

  bool finished = false;
  const std::string died = watch(bus, launcher, p, duration_s, &finished, remote_sim.get());
  // Stop: processes first, the logger last so it records their final heartbeats.
  const std::vector<std::string> crashed = launcher.stopAll();
  stopRecorder(opt, logger.get());
  launcher.writeProcesses(crashed);
  if (p.recovery)
    for (const auto& line : p.recovery->summaryLines((fs::path(opt.out_dir) / "restarts.json").string())) spdlog::info("{}", line);

  if (!died.empty()) {
    const bool sim_lost = remote_sim && remote_sim->poll(std::chrono::steady_clock::now()) !=
                                            glint::swarm::SimulatorWatch::State::kRunning;
    std::cerr << "glint-launch: " << (sim_lost ? "" : "process died: ") << died << "; its log: " << opt.out_dir << "/logs/\n";
    return 1;
  }
  if (!crashed.empty()) {
    std::cerr << "glint-launch: " << crashed.size() << " process(es) did not stop cleanly:";
    for (const auto& c : crashed) std::cerr << " " << c;
    std::cerr << "\n";
    return 1;
  }
  spdlog::info("{}: {} processes stopped cleanly; log {}", finished ? "scenario finished" : "stopped", launcher.size(),
               opt.record ? log_path : "(not recorded)");
  return 0;
}

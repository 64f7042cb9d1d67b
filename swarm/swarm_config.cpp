#include "swarm/swarm_config.hpp"

#include "controller/controller_process.hpp"
#include "runtime/process.hpp"

#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "sim/scenario_path.hpp"
#include "swarm/process_names.hpp"

namespace glint::swarm {

AircraftConfig defaultAircraft(int id, const SwarmOverrides& overrides, bool leader, double anchor_after_s) {
  AircraftConfig a;
  a.id = id;
  a.agent.id = id;
  a.estimator.swarm.kind = overrides.estimator;
  a.estimator.swarm.pairwise.tau_s = overrides.tau_s.value_or(kSwarmTauS);
  a.estimator.joint_mode = overrides.joint;
  a.estimator.swarm.lever_arms = overrides.lever_arms;
  if (overrides.rejoin_after_s) a.estimator.rejoin.silent_after_s = *overrides.rejoin_after_s;
  a.controller.leader = leader;
  if (leader) a.controller.anchor_after_s = anchor_after_s;
  return a;
}

SwarmConfig configureSwarm(const std::string& scenario_name_or_path, const SwarmOverrides& overrides) {
  SwarmConfig config;
  config.overrides = overrides;
  config.scenario_path = sim::resolveScenarioPath(scenario_name_or_path);
  config.scenario = sim::loadScenario(config.scenario_path);
  sim::Scenario& s = config.scenario;
  if (overrides.agents > 0) s = sim::resizeScenario(s, overrides.agents);
  if (overrides.duration_s > 0) s.duration_s = overrides.duration_s;
  if (overrides.seed >= 0) s.seed = static_cast<uint64_t>(overrides.seed);
  if (!overrides.autopilot_address.empty()) {
    if (!s.autopilot.enabled)
      throw std::runtime_error("--autopilot-address: scenario " + s.name + " has no autopilot section");
    s.autopilot.address = overrides.autopilot_address;
    sim::validateScenario(s, "--autopilot-address");
  }
  // The leader anchors once the take-off is over (half a second after it).
  config.leader_anchor_after_s = s.takeoff_duration_s + 0.5;
  const double anchor_after_s = config.leader_anchor_after_s;
  for (int id = 0; id < s.numAgents(); ++id) {
    AircraftConfig a = defaultAircraft(id, overrides, id == s.leader_id, anchor_after_s);
    a.camera = s.hasCamera(id);
    a.agent.camera = a.camera;
    for (const auto& l : s.uwb.tag_offsets_m) a.agent.tag_offsets_m.push_back({l.x(), l.y(), l.z()});
    if (a.camera) {
      const auto& c = s.camera;
      a.estimator.calibration_path = sim::calibrationPath(c.calibration);
      a.estimator.reflection_preset = c.reflection;
      a.estimator.marker_spacing_m = c.marker_spacing_m;
      a.estimator.mount_pitch_rad = c.mount_pitch_rad;
    }
    config.aircraft.push_back(std::move(a));
  }
  return config;
}

std::vector<std::string> simArgs(const SwarmConfig& config, double speed, const std::string& run_dir) {
  std::vector<std::string> a{"--scenario", config.scenario_path, "--speed", runtime::exactArg(speed), "--duration",
                             runtime::exactArg(config.scenario.duration_s)};
  if (config.overrides.agents > 0) a.insert(a.end(), {"--agents", std::to_string(config.overrides.agents)});
  if (config.overrides.seed >= 0) a.insert(a.end(), {"--seed", std::to_string(config.overrides.seed)});
  if (!config.overrides.autopilot_address.empty())
    a.insert(a.end(), {"--autopilot-address", config.overrides.autopilot_address});
  if (usesLinkTrack(config)) {
    if (run_dir.empty()) throw std::invalid_argument("simArgs: the scenario's uwb device linktrack needs the run folder");
    a.insert(a.end(), {"--uwb-pty-dir", run_dir});
    if (!config.capture_dir.empty()) a.insert(a.end(), {"--uwb-capture", config.capture_dir});
  }
  return a;
}

bool usesLinkTrack(const SwarmConfig& config) { return config.scenario.uwb.device == "linktrack"; }

std::vector<std::string> uwbArgs(const SwarmConfig& config, int id, const std::string& device) {
  if (!usesLinkTrack(config)) throw std::invalid_argument("uwbArgs: the scenario has no uwb device");
  const int n = config.scenario.numAgents();
  if (id < 0 || id >= n) throw std::invalid_argument("uwbArgs: no aircraft " + std::to_string(id));
  if (device.empty()) throw std::invalid_argument("uwbArgs: no device for aircraft " + std::to_string(id));
  std::vector<std::string> a{"--device", device, "--clock", "device", "--clock-offset-us", "0"};
  if (config.scenario.uwb.tag_offsets_m.size() == 1) {  // the module is the aircraft's one tag
    std::string map;
    for (int j = 0; j < n; ++j) map += (j ? "," : "") + std::to_string(j) + ":" + std::to_string(j) + "/0";
    a.insert(a.end(), {"--own-tag", "0", "--node-map", map});
  }
  return a;
}

std::vector<ProcessLaunch> uwbProcesses(const SwarmConfig& config, const AircraftConfig& a, const std::string& bin_dir,
                                        const std::string& device) {
  if (!usesLinkTrack(config)) return {};
  std::vector<std::string> argv{bin_dir + "/glint-uwb"};
  for (auto& s : uwbArgs(config, a.id, device)) argv.push_back(s);
  return {{processName(kUwbProcessKind, a.id), std::move(argv)}};
}

std::vector<std::string> bridgeArgs(const SwarmConfig& config, int id) {
  const auto& ap = config.scenario.autopilot;
  if (!ap.enabled) throw std::invalid_argument("bridgeArgs: the scenario has no autopilot");
  if (id < 0 || id >= config.scenario.numAgents()) throw std::invalid_argument("bridgeArgs: no aircraft " + std::to_string(id));
  return {"--link", "udp://" + ap.address + ":" + std::to_string(ap.base_port + id), "--autopilot", ap.flavour,
          "--clock", "autopilot", "--time-scale", runtime::exactArg(config.sim_speed)};
}

runtime::BusPlacement busPlacement(const SwarmConfig& config) {
  runtime::BusPlacement placement;
  if (!config.scenario.autopilot.enabled) {
    placement.set("ODOM", runtime::BusPlace::kLink);
    placement.set("CMD_VEL", runtime::BusPlace::kLink);
  }
  // The simulator as the radios: each range on its two ends' links (glint-sim).
  if (!usesLinkTrack(config)) placement.set("UWB_RANGE", runtime::BusPlace::kLink);
  return placement;
}

std::vector<ProcessLaunch> aircraftProcesses(const SwarmConfig& config, const AircraftConfig& a,
                                             const std::string& bin_dir, const std::string& run_dir) {
  namespace fs = std::filesystem;
  // With a camera, the simulator's build of the agent: the scenario gives the scene it renders.
  std::vector<std::string> agent{bin_dir + (a.camera ? "/glint-sim-agent" : "/glint-agent")};
  for (auto& s : agents::agentArgs(a.agent)) agent.push_back(s);
  if (a.camera) agent.insert(agent.end(), {"--scenario", config.scenario_path});
  if (a.camera && !config.capture_dir.empty()) agent.insert(agent.end(), {"--camera-capture", config.capture_dir});
  std::vector<std::string> est{bin_dir + "/glint-estimator"};
  for (auto& s : estimator::estimatorArgs(a.estimator)) est.push_back(s);
  est.insert(est.end(), {"--checkpoint-dir", (fs::path(run_dir) / "checkpoints").string()});
  std::vector<std::string> ctl{bin_dir + "/glint-controller"};
  for (auto& s : controller::controllerArgs(a.controller)) ctl.push_back(s);
  std::vector<ProcessLaunch> out{{processName("agent", a.id), std::move(agent)},
                                 {processName("estimator", a.id), std::move(est)},
                                 {processName("controller", a.id), std::move(ctl)}};
  if (config.scenario.autopilot.enabled) {
    std::vector<std::string> bridge{bin_dir + "/glint-mavlink"};
    for (auto& s : bridgeArgs(config, a.id)) bridge.push_back(s);
    out.push_back({processName(kBridgeProcessKind, a.id), std::move(bridge)});
  }
  return out;
}

}  // namespace glint::swarm

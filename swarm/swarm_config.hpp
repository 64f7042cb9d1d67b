// One swarm configuration: a scenario plus the command line's overrides mapped, once, to every
// process's settings — the simulator's, and per aircraft the agent's (rate, camera), the estimator's (kind, forgetting time,
// joint refinement, camera: calibration file, reflection preset, marker spacing, mount pitch) and
// the controller's (leader, anchor delay). glint-launch turns them into arguments (exactly: each
// room's toArgs), glint-replay builds the same process objects from them directly, so a replay
// runs the live processes' exact parameters.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "agents/agent_process.hpp"
#include "controller/controller_node.hpp"
#include "estimator/estimator_process.hpp"
#include "runtime/bus_placement.hpp"
#include "sim/scenario.hpp"

namespace glint::swarm {

// What a user may override on the command line (unset: the scenario's or the swarm default).
struct SwarmOverrides {
  int agents = 0;                    // > 0: resize the scenario
  double duration_s = 0.0;           // > 0
  int64_t seed = -1;                 // >= 0
  estimator::EstimatorKind estimator = estimator::EstimatorKind::kAml;
  std::string joint = "auto";        // auto | on | off
  std::optional<double> tau_s;       // forgetting time of every UWB estimator
  bool lever_arms = true;            // false: every estimator ignores the antennas' offsets
  std::optional<double> rejoin_after_s;  // every estimator: silence before a neighbour starts afresh (0: off)
  // With the scenario's autopilot: the IPv4 address its emulated autopilots listen on (the
  // simulator's host, which every host's bridges reach); "": the scenario's autopilot.address.
  std::string autopilot_address;
};

// The swarm's forgetting time: shorter than the estimator's own default (15 s) because the
// simulated odometry bias (about 0.5 m of integrated error a minute, as in paper 001) makes a
// shorter memory track better in hover.
inline constexpr double kSwarmTauS = 8.0;

struct AircraftConfig {
  int id = 0;
  bool camera = false;                     // the scenario gives it a (simulated) camera
  agents::AgentSettings agent;             // broadcast rate, camera on
  estimator::EstimatorSettings estimator;
  controller::ControllerNodeOptions controller;
};

struct SwarmConfig {
  sim::Scenario scenario;          // overrides applied
  std::string scenario_path;       // the file it came from
  SwarmOverrides overrides;
  std::vector<AircraftConfig> aircraft;  // index = id
  double leader_anchor_after_s = 0.5;    // the leader anchors half a second after the take-off
  // The simulator's real-time factor (glint-launch --speed): the autopilot bridges' clocks run at
  // it, so the emulated autopilots see the setpoint rates and timeouts a real one would.
  double sim_speed = 1.0;
  // glint-launch --capture: the folder the emulated devices also write to ("": none): the
  // simulator's LinkTrack streams (--uwb-capture) and the simulated cameras (--camera-capture).
  std::string capture_dir;
};

// Throws sim::ScenarioError (or std::runtime_error) with the file and field on a bad scenario.
SwarmConfig configureSwarm(const std::string& scenario_name_or_path, const SwarmOverrides& overrides);

// The settings of aircraft `id` when no scenario is known (a log of unknown origin): the swarm
// defaults, no camera, follower unless leader.
AircraftConfig defaultAircraft(int id, const SwarmOverrides& overrides, bool leader, double anchor_after_s);

// The arguments of glint-sim for this configuration and real-time factor; with the scenario's uwb
// device linktrack, run_dir is where it names the radios' terminals (--uwb-pty-dir).
std::vector<std::string> simArgs(const SwarmConfig& config, double speed, const std::string& run_dir = "");

// The arguments of aircraft id's glint-mavlink in a scenario with an autopilot: its link to the
// emulated autopilot (udp://address:(base_port + id)), the flavour, and the autopilot's clock
// (simulation time: the emulators boot at the simulator's start).
std::vector<std::string> bridgeArgs(const SwarmConfig& config, int id);

// Whether the scenario's aircraft range through emulated LinkTrack radios (uwb: {device: linktrack}).
bool usesLinkTrack(const SwarmConfig& config);

// Which bus each channel lives on in this swarm (runtime/bus_placement.hpp, docs/buses.md): the
// default table, but where the simulator stands in for an aircraft's hardware directly (no
// emulated autopilot: odometry and commands, on each aircraft's link; no emulated radio: ranges,
// on both ends' links) those channels are where the simulator publishes and listens.
runtime::BusPlacement busPlacement(const SwarmConfig& config);

// The arguments of aircraft id's glint-uwb on its radio's terminal `device` (the slave's path the
// simulator wrote to linktrack_<id>.pty): the module's system time is simulation time in ms, so
// --clock device with a zero offset; with the scenario's one tag, the antennas.
std::vector<std::string> uwbArgs(const SwarmConfig& config, int id, const std::string& device);

// One process as glint-launch starts it: its name (swarm/process_names.hpp) and its binary with
// its own options (the bus options --id, --lcm-url, --swarm-key and the faults are added by the
// launcher).
struct ProcessLaunch {
  std::string name;
  std::vector<std::string> argv;
};
// Aircraft a's processes, binaries in bin_dir, the estimator's checkpoints under run_dir: agent
// (glint-sim-agent with a simulated camera), estimator, controller, and with the scenario's
// autopilot its bridge.
std::vector<ProcessLaunch> aircraftProcesses(const SwarmConfig& config, const AircraftConfig& a,
                                             const std::string& bin_dir, const std::string& run_dir);
// With the scenario's uwb device: aircraft a's driver on `device` (glint-uwb-<id>), which the
// launcher starts once the simulator named the terminal; empty without a device.
std::vector<ProcessLaunch> uwbProcesses(const SwarmConfig& config, const AircraftConfig& a, const std::string& bin_dir,
                                        const std::string& device);

}  // namespace glint::swarm

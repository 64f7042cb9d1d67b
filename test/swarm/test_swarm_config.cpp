// The one swarm configuration: a scenario plus overrides to every process's settings, and the
// arguments that carry those settings to a launched process bit for bit.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "agents/agent_process.hpp"
#include "controller/controller_process.hpp"
#include "sim/scenario_path.hpp"
#include "swarm/fault_plan.hpp"
#include "swarm/kill_schedule.hpp"
#include "swarm/process_names.hpp"
#include "swarm/swarm_config.hpp"

namespace {

// Parses argv (as a launched process would) into settings bound by add_options.
template <class Settings, class AddOptions>
Settings parsed(const std::vector<std::string>& args, AddOptions add_options) {
  Settings s;
  CLI::App app;
  add_options(app, s);
  std::vector<std::string> reversed(args.rbegin(), args.rend());
  app.parse(reversed);  // CLI11 takes a reversed vector
  return s;
}

}  // namespace

TEST(SwarmConfig, ScenarioAndOverridesGiveEveryProcessItsSettings) {
  glint::swarm::SwarmOverrides o;
  o.agents = 5;
  o.estimator = glint::estimator::EstimatorKind::kEkf;
  o.joint = "off";
  const auto config = glint::swarm::configureSwarm("fusion", o);
  ASSERT_EQ(config.aircraft.size(), 5u);
  EXPECT_EQ(config.scenario.numAgents(), 5);
  int cameras = 0;
  for (const auto& a : config.aircraft) {
    EXPECT_EQ(a.estimator.swarm.kind, glint::estimator::EstimatorKind::kEkf);
    EXPECT_EQ(a.estimator.joint_mode, "off");
    EXPECT_FALSE(a.estimator.resolvedSwarmParams().joint.enabled);
    EXPECT_EQ(a.estimator.swarm.pairwise.tau_s, glint::swarm::kSwarmTauS);  // the swarm's, not the estimator's 15 s
    EXPECT_EQ(a.controller.leader, a.id == config.scenario.leader_id);
    EXPECT_EQ(a.agent.camera, a.camera);
    if (!a.camera) {
      EXPECT_TRUE(a.estimator.calibration_path.empty());
      continue;
    }
    ++cameras;
    EXPECT_TRUE(std::filesystem::exists(a.estimator.calibration_path)) << a.estimator.calibration_path;
    EXPECT_EQ(a.estimator.reflection_preset, config.scenario.camera.reflection);
    EXPECT_EQ(a.estimator.marker_spacing_m, config.scenario.camera.marker_spacing_m);
  }
  EXPECT_GT(cameras, 0);
  const auto& leader = config.aircraft[config.scenario.leader_id].controller;
  EXPECT_EQ(leader.anchor_after_s, config.scenario.takeoff_duration_s + 0.5);
}

TEST(SwarmConfig, TauOverrideAndBadScenario) {
  glint::swarm::SwarmOverrides o;
  o.tau_s = 12.5;
  const auto config = glint::swarm::configureSwarm("formation-converge", o);
  for (const auto& a : config.aircraft) EXPECT_EQ(a.estimator.swarm.pairwise.tau_s, 12.5);
  EXPECT_ANY_THROW(glint::swarm::configureSwarm("/nonexistent/scenario.yaml", o));
}

// Numbers travel as numbers: settings that are no round decimal come back bit for bit.
TEST(SwarmConfig, ArgumentsCarryTheSettingsExactly) {
  glint::estimator::EstimatorSettings e;
  e.swarm.kind = glint::estimator::EstimatorKind::kAml;
  e.swarm.pairwise.tau_s = 8.0 / 3.0;
  e.swarm.stale_after_s = 0.1 + 0.2;
  e.joint_mode = "on";
  e.calibration_path = "/some/calib.txt";
  e.reflection_preset = "outdoor";
  e.marker_spacing_m = std::nextafter(0.35, 1.0);
  e.mount_pitch_rad = 10.0 * M_PI / 180.0;
  const auto back = parsed<glint::estimator::EstimatorSettings>(
      glint::estimator::estimatorArgs(e), [](CLI::App& app, auto& s) { glint::estimator::addEstimatorOptions(app, s); });
  EXPECT_EQ(back.swarm.pairwise.tau_s, e.swarm.pairwise.tau_s);
  EXPECT_EQ(back.swarm.stale_after_s, e.swarm.stale_after_s);
  EXPECT_EQ(back.joint_mode, "on");
  EXPECT_EQ(back.calibration_path, e.calibration_path);
  EXPECT_EQ(back.reflection_preset, "outdoor");
  EXPECT_EQ(back.marker_spacing_m, e.marker_spacing_m);
  EXPECT_EQ(back.mount_pitch_rad, e.mount_pitch_rad);

  glint::controller::ControllerNodeOptions c;
  c.leader = true;
  c.anchor_after_s = 4.0 + 1.0 / 3.0;
  c.params.k_xy_1ps = 0.7;
  c.params.v_sat_mps = std::nextafter(0.3, 0.0);
  const auto cb = parsed<glint::controller::ControllerNodeOptions>(
      glint::controller::controllerArgs(c), [](CLI::App& app, auto& s) { glint::controller::addControllerOptions(app, s); });
  EXPECT_TRUE(cb.leader);
  EXPECT_EQ(cb.anchor_after_s, c.anchor_after_s);
  EXPECT_EQ(cb.params.k_xy_1ps, c.params.k_xy_1ps);
  EXPECT_EQ(cb.params.v_sat_mps, c.params.v_sat_mps);
  EXPECT_FALSE(cb.params.leader_weight.has_value());  // auto, the default
  c.params.leader_weight = std::nextafter(1.0, 2.0);
  const auto fixed = parsed<glint::controller::ControllerNodeOptions>(
      glint::controller::controllerArgs(c), [](CLI::App& app, auto& s) { glint::controller::addControllerOptions(app, s); });
  ASSERT_TRUE(fixed.params.leader_weight.has_value());
  EXPECT_EQ(*fixed.params.leader_weight, *c.params.leader_weight);
  for (const char* bad : {"0", "-1", "nan", "1e9", "automatic", ""}) {
    EXPECT_THROW((parsed<glint::controller::ControllerNodeOptions>(
                     {"--leader-weight", bad},
                     [](CLI::App& app, auto& s) { glint::controller::addControllerOptions(app, s); })),
                 std::exception)
        << bad;
  }
}

// Antennas: the scenario's tags reach every agent, and --tag / --ignore-lever-arms carry them exactly.
TEST(SwarmConfig, AntennasReachTheAgentsAndTheEstimatorsExactly) {
  const auto config = glint::swarm::configureSwarm("antennas-nlos", {});
  ASSERT_EQ(config.aircraft.size(), 5u);
  for (const auto& a : config.aircraft) {
    ASSERT_EQ(a.agent.tag_offsets_m.size(), 2u);
    EXPECT_EQ(a.agent.tag_offsets_m[0][0], 0.15);
    EXPECT_EQ(a.agent.tag_offsets_m[1][1], 0.15);
    EXPECT_TRUE(a.estimator.swarm.lever_arms);
  }
  EXPECT_DOUBLE_EQ(config.scenario.noise.range_outlier_prob, 0.10);
  glint::agents::AgentSettings s;
  s.tag_offsets_m = {{std::nextafter(0.15, 1.0), -1.0 / 3.0, 0.0}, {0.0, 0.2, -0.05}};
  const auto back = parsed<glint::agents::AgentSettings>(
      glint::agents::agentArgs(s), [](CLI::App& app, auto& st) { glint::agents::addAgentOptions(app, st); });
  ASSERT_EQ(back.tag_offsets_m.size(), 2u);
  EXPECT_EQ(back.tag_offsets_m[0], s.tag_offsets_m[0]);
  EXPECT_EQ(back.tag_offsets_m[1], s.tag_offsets_m[1]);
  EXPECT_THROW((parsed<glint::agents::AgentSettings>({"--tag", "0.1,nan,0"},
                                                     [](CLI::App& app, auto& st) { glint::agents::addAgentOptions(app, st); })),
               CLI::ValidationError);
  EXPECT_THROW((parsed<glint::agents::AgentSettings>({"--tag", "9,0,0"},
                                                     [](CLI::App& app, auto& st) { glint::agents::addAgentOptions(app, st); })),
               CLI::ValidationError);
  glint::swarm::SwarmOverrides o;
  o.lever_arms = false;
  const auto ignored = glint::swarm::configureSwarm("antennas-nlos", o);
  const auto eb = parsed<glint::estimator::EstimatorSettings>(
      glint::estimator::estimatorArgs(ignored.aircraft[0].estimator),
      [](CLI::App& app, auto& st) { glint::estimator::addEstimatorOptions(app, st); });
  EXPECT_FALSE(eb.swarm.lever_arms);
}

// A scenario with an autopilot: every aircraft gets its glint-mavlink, on its own port of the
// simulator's emulated autopilots; without one, nothing changes.
TEST(SwarmConfig, MavlinkScenarioGivesEachAircraftItsBridge) {
  auto config = glint::swarm::configureSwarm("mavlink", {});
  config.sim_speed = 2.0;  // glint-launch --speed 2: the bridges' clocks run at it
  ASSERT_EQ(config.aircraft.size(), 5u);
  EXPECT_EQ(config.scenario.seed, 7u);
  for (const auto& a : config.aircraft) {
    const auto procs = glint::swarm::aircraftProcesses(config, a, "/opt/glint/bin", "/runs/x");
    ASSERT_EQ(procs.size(), 4u);
    const std::string id = std::to_string(a.id);
    EXPECT_EQ(procs[0].name, "glint-agent-" + id);
    EXPECT_EQ(procs[1].name, "glint-estimator-" + id);
    EXPECT_EQ(procs[2].name, "glint-controller-" + id);
    EXPECT_EQ(procs[3].name, "glint-mavlink-" + id);
    const std::vector<std::string> bridge{"/opt/glint/bin/glint-mavlink", "--link", "udp://127.0.0.1:" + std::to_string(14560 + a.id),
                                          "--autopilot", "px4", "--clock", "autopilot", "--time-scale", "2"};
    EXPECT_EQ(procs[3].argv, bridge);
    EXPECT_EQ(procs[0].argv.front(), "/opt/glint/bin/glint-agent");
  }
  EXPECT_EQ(glint::swarm::aircraftProcessKinds(true).size(), 4u);
  // The simulator is started as without an autopilot (the section is in the scenario it reads).
  const auto sim = glint::swarm::simArgs(config, 2.0);
  EXPECT_EQ(std::count(sim.begin(), sim.end(), "--autopilot-address"), 0);

  const auto plain = glint::swarm::configureSwarm("formation-converge", {});
  EXPECT_FALSE(plain.scenario.autopilot.enabled);
  EXPECT_EQ(glint::swarm::aircraftProcesses(plain, plain.aircraft[1], "/b", "/r").size(), 3u);
  EXPECT_THROW(glint::swarm::bridgeArgs(plain, 1), std::invalid_argument);
  EXPECT_THROW(glint::swarm::bridgeArgs(config, 5), std::invalid_argument);
}

// The devices scenario: every aircraft behind its emulated autopilot (glint-mavlink) and its
// emulated LinkTrack: a glint-uwb per aircraft on the terminal the simulator names, on the radio's
// clock (system time = simulation time in ms: offset 0); the simulator is told the run folder.
TEST(SwarmConfig, DevicesScenarioGivesEachAircraftItsUwbDriver) {
  const auto config = glint::swarm::configureSwarm("devices", {});
  ASSERT_EQ(config.aircraft.size(), 5u);
  EXPECT_TRUE(glint::swarm::usesLinkTrack(config));
  EXPECT_TRUE(config.scenario.autopilot.enabled);
  for (const auto& a : config.aircraft) {
    const std::string id = std::to_string(a.id);
    const auto procs = glint::swarm::aircraftProcesses(config, a, "/opt/glint/bin", "/runs/x");
    ASSERT_EQ(procs.size(), 4u);
    EXPECT_EQ(procs[3].name, "glint-mavlink-" + id);
    const auto uwb = glint::swarm::uwbProcesses(config, a, "/opt/glint/bin", "/dev/pts/" + std::to_string(10 + a.id));
    ASSERT_EQ(uwb.size(), 1u);
    EXPECT_EQ(uwb[0].name, "glint-uwb-" + id);
    const std::vector<std::string> argv{"/opt/glint/bin/glint-uwb", "--device", "/dev/pts/" + std::to_string(10 + a.id),
                                        "--clock", "device", "--clock-offset-us", "0"};
    EXPECT_EQ(uwb[0].argv, argv);
  }
  EXPECT_EQ(glint::swarm::aircraftProcessKinds(true, true).back(), "uwb");
  const auto sim = glint::swarm::simArgs(config, 2.0, "/runs/x");
  const auto dir = std::find(sim.begin(), sim.end(), "--uwb-pty-dir");
  ASSERT_NE(dir, sim.end());
  EXPECT_EQ(*(dir + 1), "/runs/x");
  EXPECT_THROW(glint::swarm::simArgs(config, 2.0), std::invalid_argument);  // the run folder is needed
  EXPECT_THROW(glint::swarm::uwbArgs(config, 5, "/dev/pts/1"), std::invalid_argument);

  // Without the device: no driver, and the simulator is not told of terminals.
  const auto plain = glint::swarm::configureSwarm("mavlink", {});
  EXPECT_FALSE(glint::swarm::usesLinkTrack(plain));
  EXPECT_TRUE(glint::swarm::uwbProcesses(plain, plain.aircraft[1], "/b", "/dev/pts/1").empty());
  const auto plain_sim = glint::swarm::simArgs(plain, 2.0, "/runs/x");
  EXPECT_EQ(std::count(plain_sim.begin(), plain_sim.end(), "--uwb-pty-dir"), 0);
  EXPECT_THROW(glint::swarm::uwbArgs(plain, 1, "/dev/pts/1"), std::invalid_argument);
}

// Across hosts the bridges reach the simulator's host: --autopilot-address goes to the
// simulator (where it listens) and to every bridge (where they send).
TEST(SwarmConfig, AutopilotAddressReachesTheSimulatorAndTheBridges) {
  glint::swarm::SwarmOverrides o;
  o.autopilot_address = "10.77.0.1";
  o.agents = 3;
  const auto config = glint::swarm::configureSwarm("mavlink", o);
  EXPECT_EQ(config.scenario.autopilot.address, "10.77.0.1");
  EXPECT_EQ(glint::swarm::bridgeArgs(config, 2)[1], "udp://10.77.0.1:14562");
  const auto sim = glint::swarm::simArgs(config, 1.0);
  const auto at = std::find(sim.begin(), sim.end(), "--autopilot-address");
  ASSERT_NE(at, sim.end());
  EXPECT_EQ(*(at + 1), "10.77.0.1");
  o.autopilot_address = "10.77.0.300";
  EXPECT_ANY_THROW(glint::swarm::configureSwarm("mavlink", o));
  o.autopilot_address = "10.77.0.1";
  EXPECT_ANY_THROW(glint::swarm::configureSwarm("formation-converge", o));  // no autopilot to address

  // ArduPilot: the flavour reaches the bridge.
  const std::string path = ::testing::TempDir() + "/mavlink-ardupilot-" + std::to_string(::getpid()) + ".yaml";
  {
    std::ifstream in(glint::sim::resolveScenarioPath("mavlink"));
    std::stringstream text;
    text << in.rdbuf();
    std::string yaml = text.str();
    const auto f = yaml.find("flavour: px4");
    ASSERT_NE(f, std::string::npos);
    yaml.replace(f, 12, "flavour: ardupilot");
    std::ofstream(path) << yaml;
  }
  const auto ardu = glint::swarm::configureSwarm(path, {});
  EXPECT_EQ(glint::swarm::bridgeArgs(ardu, 0)[3], "ardupilot");
  std::filesystem::remove(path);
}

// Kills and faults may name the bridges of a scenario with an autopilot.
TEST(SwarmConfig, KillsAndFaultsNameTheBridges) {
  const std::string kills = "kills:\n  - {at_s: 10, process: glint-mavlink-2, signal: KILL}\n";
  const auto k = glint::swarm::parseKills(kills, "k.yaml", {0, 1, 2, 3, 4}, 60.0, /*with_bridges=*/true);
  ASSERT_EQ(k.size(), 1u);
  EXPECT_EQ(k[0].process, "glint-mavlink-2");
  EXPECT_THROW(glint::swarm::parseKills(kills, "k.yaml", {0, 1, 2, 3, 4}, 60.0), std::runtime_error);
  // ... and the radio drivers of a scenario with emulated LinkTracks.
  const std::string uwb_kill = "kills:\n  - {at_s: 5, process: glint-uwb-4}\n";
  EXPECT_EQ(glint::swarm::parseKills(uwb_kill, "k.yaml", {0, 1, 2, 3, 4}, 60.0, true, /*with_uwb=*/true).at(0).process,
            "glint-uwb-4");
  EXPECT_THROW(glint::swarm::parseKills(uwb_kill, "k.yaml", {0, 1, 2, 3, 4}, 60.0, true), std::runtime_error);
  const auto plan = glint::swarm::parseFaultPlan("faults:\n  rules:\n    - {processes: [mavlink], loss: 0.1}\n");
  EXPECT_DOUBLE_EQ(glint::swarm::faultsForProcess(plan, "glint-mavlink-3").loss, 0.1);
  EXPECT_DOUBLE_EQ(glint::swarm::faultsForProcess(plan, "glint-estimator-3").loss, 0.0);
}

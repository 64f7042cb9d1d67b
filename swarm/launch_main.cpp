// glint-launch: starts a simulated swarm as independent processes over LCM — glint-sim and, per
// agent, glint-agent, glint-estimator and glint-controller — records everything with lcm-logger
// into the run folder, shows one live progress line, and stops everything at the end of the
// scenario, on Ctrl-C, or when a process dies (exit code 1, naming it).
#include <Eigen/Geometry>
#include <glint/relative_poses_t.hpp>
#include <glint/status_t.hpp>
#include <glint/truth_t.hpp>
#include <glint/uwb_range_t.hpp>
#include <nlohmann/json.hpp>
#include <signal.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <set>

#include "controller/formation_controller.hpp"
#include "runtime/child_process.hpp"
#include "runtime/process.hpp"
#include "sim/scenario.hpp"
#include "sim/scenario_path.hpp"

namespace fs = std::filesystem;
using glint::runtime::ChildProcess;

namespace {

struct LaunchOptions {
  std::string scenario = "formation-converge";
  int agents = 0;
  double duration_s = 0;
  double speed = 1.0;
  int64_t seed = -1;
  std::string out_dir;
  std::string estimator = "aml";
  // 8 s rather than the estimator default of 15 s: with the simulated odometry bias (~0.5 m of
  // integrated error a minute, as in paper 001) a shorter memory tracks better in hover.
  double tau_s = 8.0;
  std::string joint = "auto";  // glint-estimator --joint
  bool record = true;
  glint::runtime::ProcessOptions process;
};

struct Managed {
  std::string name;  // "glint-estimator[3]"
  std::unique_ptr<ChildProcess> child;
};

// Formation error (Eq. 34) of one truth sample: followers vs the shape rotated by the best yaw.
double formationError(const glint::truth_t& truth, const glint::sim::Scenario& scenario) {
  const int leader = scenario.leader_id;
  if (leader >= truth.num_agents) return NAN;
  std::vector<Eigen::Vector3d> rel, targets;
  const Eigen::Vector3d p_leader(truth.position_m[leader][0], truth.position_m[leader][1], truth.position_m[leader][2]);
  for (int k = 0; k < truth.num_agents && k < scenario.numAgents(); ++k) {
    if (k == leader) continue;
    rel.push_back(Eigen::Vector3d(truth.position_m[k][0], truth.position_m[k][1], truth.position_m[k][2]) - p_leader);
    targets.push_back(scenario.formation_offsets_m[k]);
  }
  if (rel.empty()) return NAN;
  const auto fit = glint::controller::fitFormationYaw(rel, targets);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(fit.yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  double sum = 0;
  for (size_t k = 0; k < rel.size(); ++k) sum += (rel[k] - R * targets[k]).norm();
  return sum / rel.size();
}

}  // namespace

int main(int argc, char** argv) {
  LaunchOptions opt;
  CLI::App app{"glint-launch: a simulated swarm as independent processes over LCM"};
  glint::runtime::addCommonOptions(app, opt.process, /*with_id=*/false);
  app.add_option("--scenario", opt.scenario, "scenario name (config/scenarios/NAME.yaml) or path");
  app.add_option("--agents", opt.agents, "number of aircraft (default: the scenario's)");
  app.add_option("--duration", opt.duration_s, "simulated seconds (default: the scenario's)");
  app.add_option("--speed", opt.speed, "real-time factor of the simulator");
  app.add_option("--seed", opt.seed, "random seed (default: the scenario's)");
  app.add_option("--out", opt.out_dir, "run folder (default runs/<scenario>-<time>)");
  app.add_option("--estimator", opt.estimator, "UWB estimator of every agent: aml or ekf")->check(CLI::IsMember({"aml", "ekf"}));
  app.add_option("--tau", opt.tau_s, "forgetting time constant of every UWB estimator, s");
  app.add_option("--joint", opt.joint, "joint refinement of every estimator: auto (on for aml, off for ekf), on, off")
      ->check(CLI::IsMember({"auto", "on", "off"}));
  app.add_flag("!--no-record", opt.record, "do not record the run with lcm-logger");
  CLI11_PARSE(app, argc, argv);

  glint::sim::Scenario scenario;
  try {
    scenario = glint::sim::loadScenario(glint::sim::resolveScenarioPath(opt.scenario));
    if (opt.agents > 0) scenario = glint::sim::resizeScenario(scenario, opt.agents);
    if (opt.duration_s > 0) scenario.duration_s = opt.duration_s;
  } catch (const std::exception& e) {
    std::cerr << "glint-launch: error: " << e.what() << "\n";
    return 2;
  }
  const int n = scenario.numAgents();
  if (opt.out_dir.empty()) {
    char stamp[32];
    const std::time_t now = std::time(nullptr);
    std::strftime(stamp, sizeof(stamp), "%Y%m%d-%H%M%S", std::localtime(&now));
    opt.out_dir = "runs/" + scenario.name + "-" + stamp;
  }
  fs::create_directories(fs::path(opt.out_dir) / "logs");
  const std::string url = glint::runtime::resolveLcmUrl(opt.process.lcm_url);
  const std::string bin_dir = fs::canonical("/proc/self/exe").parent_path().string();

  std::unique_ptr<glint::runtime::Process> self;
  try {
    opt.process.id = -1;
    self = std::make_unique<glint::runtime::Process>("glint-launch", opt.process);
  } catch (const std::exception& e) {
    std::cerr << "glint-launch: error: " << e.what() << "\n";
    return 2;
  }
  auto& bus = self->bus();

  std::vector<Managed> managed;
  auto start = [&](const std::string& label, std::vector<std::string> argv) {
    const std::string log = (fs::path(opt.out_dir) / "logs" / (label + ".log")).string();
    managed.push_back(Managed{label, std::make_unique<ChildProcess>(std::move(argv), log)});
  };
  const std::string log_path = (fs::path(opt.out_dir) / "swarm.lcmlog").string();
  std::unique_ptr<ChildProcess> logger;
  if (opt.record) {
    logger = std::make_unique<ChildProcess>(std::vector<std::string>{"lcm-logger", "-f", "--lcm-url=" + url, log_path},
                                            (fs::path(opt.out_dir) / "logs" / "lcm-logger.log").string());
  }
  const std::string url_arg = url;
  for (int id = 0; id < n; ++id) {
    const std::string sid = std::to_string(id);
    std::vector<std::string> agent{bin_dir + "/glint-agent", "--id", sid, "--lcm-url", url_arg};
    std::vector<std::string> est{bin_dir + "/glint-estimator", "--id", sid, "--lcm-url", url_arg, "--estimator", opt.estimator};
    if (opt.tau_s > 0) { est.push_back("--tau"); est.push_back(std::to_string(opt.tau_s)); }
    est.push_back("--joint");
    est.push_back(opt.joint);
    if (scenario.hasCamera(id)) {
      // The scenario gives this aircraft a (simulated) camera: the agent renders it, the
      // estimator adds the reflection and marker-baseline estimates.
      const auto& c = scenario.camera;
      agent.insert(agent.end(), {"--camera", "--scenario", glint::sim::resolveScenarioPath(opt.scenario)});
      const std::string calib = c.calibration.front() == '/' ? c.calibration : glint::sim::configDir() + "/" + c.calibration;
      est.insert(est.end(), {"--calib", calib, "--reflection", c.reflection, "--marker-spacing",
                             std::to_string(c.marker_spacing_m), "--camera-pitch-deg",
                             std::to_string(c.mount_pitch_rad * 180.0 / M_PI)});
    }
    start("glint-agent-" + sid, agent);
    start("glint-estimator-" + sid, est);
    std::vector<std::string> ctl{bin_dir + "/glint-controller", "--id", sid, "--lcm-url", url_arg};
    if (id == scenario.leader_id) {
      ctl.push_back("--leader");
      ctl.push_back("--anchor-after");
      ctl.push_back(std::to_string(scenario.takeoff_duration_s + 0.5));
    }
    start("glint-controller-" + sid, ctl);
  }

  // Progress: rates and formation error on message time.
  int64_t sim_utime = 0, ranges = 0, poses = 0, last_ranges = 0, last_poses = 0;
  double formation_error_m = NAN;
  int heartbeats_from = 0;
  std::set<std::string> heard;
  bus.subscribe<glint::truth_t>("TRUTH", [&](const glint::truth_t& t, const std::string&) {
    sim_utime = t.utime;
    formation_error_m = formationError(t, scenario);
  }, 200);
  bus.subscribe<glint::uwb_range_t>("UWB_RANGE", [&](const glint::uwb_range_t&, const std::string&) { ++ranges; }, 5000);
  bus.subscribe<glint::relative_poses_t>("REL_POSE_[0-9]+", [&](const glint::relative_poses_t&, const std::string&) { ++poses; }, 500);
  bus.subscribe<glint::status_t>("STATUS_.*", [&](const glint::status_t& s, const std::string& c) {
    if (s.process != "glint-launch") heard.insert(c);
  }, 1000);

  // Wait until every process is up (its first heartbeat) before the simulator starts.
  const auto wait_deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (static_cast<int>(heard.size()) < 3 * n && std::chrono::steady_clock::now() < wait_deadline &&
         !glint::runtime::Process::stopFlag())
    bus.spinOnce(50);
  heartbeats_from = static_cast<int>(heard.size());
  std::vector<std::string> sim_argv{bin_dir + "/glint-sim", "--lcm-url", url_arg, "--scenario",
                                    glint::sim::resolveScenarioPath(opt.scenario), "--speed", std::to_string(opt.speed),
                                    "--duration", std::to_string(scenario.duration_s)};
  if (opt.agents > 0) { sim_argv.push_back("--agents"); sim_argv.push_back(std::to_string(opt.agents)); }
  if (opt.seed >= 0) { sim_argv.push_back("--seed"); sim_argv.push_back(std::to_string(opt.seed)); }
  start("glint-sim", sim_argv);
  spdlog::info("{} processes started ({} heartbeats before the simulator); run folder {}", managed.size(),
               heartbeats_from, opt.out_dir);

  const bool tty = isatty(STDOUT_FILENO);
  std::string died;
  bool finished = false;
  auto last_print = std::chrono::steady_clock::now();
  while (!glint::runtime::Process::stopFlag()) {
    bus.spinOnce(20);
    for (auto& m : managed) {
      if (m.child->alive()) continue;
      if (m.name == "glint-sim" && m.child->exitCode() == 0) { finished = true; break; }
      died = m.name + " (" + m.child->describeExit() + ")";
      break;
    }
    if (finished || !died.empty()) break;
    const auto now = std::chrono::steady_clock::now();
    const double since_s = std::chrono::duration<double>(now - last_print).count();
    if (since_s >= (tty ? 1.0 : 5.0)) {
      char line[256];
      std::snprintf(line, sizeof(line), "t %6.1f / %.0f s | ranges %5.0f/s | rel poses %4.0f/s | formation error %s m",
                    sim_utime * 1e-6, scenario.duration_s, (ranges - last_ranges) / since_s, (poses - last_poses) / since_s,
                    std::isfinite(formation_error_m) ? std::to_string(formation_error_m).substr(0, 5).c_str() : "  -  ");
      last_ranges = ranges;
      last_poses = poses;
      last_print = now;
      if (tty) std::printf("\r%s", line); else std::printf("%s\n", line);
      std::fflush(stdout);
    }
  }
  if (tty) std::printf("\n");

  // Stop: processes first, the logger last so it records their final heartbeats.
  int crashed = 0;
  std::vector<std::string> crashed_names;
  for (auto& m : managed) {
    const bool was_alive = m.child->alive();
    const int code = m.child->stop(std::chrono::milliseconds(2000));
    if ((!was_alive && !(m.name == "glint-sim" && code == 0)) || (was_alive && code != 0)) {
      ++crashed;
      crashed_names.push_back(m.name + " (" + m.child->describeExit() + ")");
    }
  }
  if (logger) logger->stop(std::chrono::milliseconds(3000), SIGINT);

  nlohmann::json processes;
  processes["started"] = managed.size();
  processes["crashed"] = crashed;
  processes["crashed_names"] = crashed_names;
  for (auto& m : managed) processes["names"].push_back(m.name);
  std::ofstream(fs::path(opt.out_dir) / "processes.json") << processes.dump(2) << "\n";

  if (!died.empty()) {
    std::cerr << "glint-launch: process died: " << died << "; its log: " << opt.out_dir << "/logs/\n";
    return 1;
  }
  if (crashed > 0) {
    std::cerr << "glint-launch: " << crashed << " process(es) did not stop cleanly:";
    for (auto& c : crashed_names) std::cerr << " " << c;
    std::cerr << "\n";
    return 1;
  }
  spdlog::info("{}: {} processes stopped cleanly; log {}", finished ? "scenario finished" : "stopped", managed.size(),
               opt.record ? log_path : "(not recorded)");
  return 0;
}

// glint-sim: the simulated world. Publishes UWB_RANGE (every exchange, ~250 Hz in all), ODOM_<i>
// (50 Hz), TRUTH (50 Hz) and FORMATION (the scenario's shape, at start and every second), and
// applies CMD_VEL_<i>. Paced against the wall clock by --speed (the only glint process that
// reads the wall clock for its logic); message times are simulation time.
#include <glint/formation_t.hpp>
#include <glint/odometry_t.hpp>
#include <glint/truth_t.hpp>
#include <glint/uwb_range_t.hpp>
#include <glint/velocity_cmd_t.hpp>

#include <cmath>

#include "runtime/cli_checks.hpp"
#include "runtime/process.hpp"
#include "sim/command_gate.hpp"
#include "sim/messages.hpp"
#include "sim/scenario.hpp"
#include "sim/scenario_path.hpp"
#include "sim/world.hpp"

using glint::runtime::Process;

namespace {

struct SimOptions {
  std::string scenario = "formation-converge";
  int agents = 0;          // 0: as the scenario says
  int64_t seed = -1;       // -1: as the scenario says
  double duration_s = 0;   // 0: as the scenario says
  double speed = 1.0;      // real-time factor
  double step_ms = 2.0;    // integration step
};

glint::formation_t formationMessage(const glint::sim::Scenario& scenario, int64_t utime) {
  glint::formation_t msg{};
  msg.utime = utime;
  msg.sender_id = -1;
  msg.leader_id = scenario.leader_id;
  msg.num_agents = scenario.numAgents();
  for (int id = 0; id < scenario.numAgents(); ++id) {
    msg.agent_id.push_back(id);
    const auto& f = scenario.formation_offsets_m[id];
    msg.offset_m.push_back({f.x(), f.y(), f.z()});
  }
  return msg;
}

class SimProcess {
 public:
  SimProcess(Process& process, const SimOptions& options) : process_(process), options_(options) {
    glint::sim::Scenario scenario = glint::sim::loadScenario(glint::sim::resolveScenarioPath(options.scenario));
    if (options.agents > 0) scenario = glint::sim::resizeScenario(scenario, options.agents);
    if (options.seed >= 0) scenario.seed = static_cast<uint64_t>(options.seed);
    if (options.duration_s > 0) scenario.duration_s = options.duration_s;
    if (!(options.speed > 0)) throw std::invalid_argument("--speed must be positive");
    world_ = std::make_unique<glint::sim::World>(scenario, 0);
    spdlog::info("scenario {} ({} agents, {:.0f} s, seed {}), speed x{}", scenario.name, scenario.numAgents(),
                 scenario.duration_s, scenario.seed, options.speed);

    auto& bus = process.bus();
    bus.subscribe<glint::velocity_cmd_t>("CMD_VEL_[0-9]+", [this](const glint::velocity_cmd_t& cmd, const std::string& channel) {
      onCommand(cmd, channel);
    }, 1000);
    bus.addTimer(std::chrono::milliseconds(2), [this] { advance(); });
    wall_start_ = std::chrono::steady_clock::now();
    publishFormation();
  }

 private:
  // CMD_VEL_<i> moves aircraft i only (sim/command_gate.hpp); its timeout runs from the
  // simulator's own time of receipt, whatever the command's utime says.
  void onCommand(const glint::velocity_cmd_t& cmd, const std::string& channel) {
    Eigen::Vector3d vel_mps;
    if (auto why = glint::sim::commandRefusal(channel, cmd, world_->numAgents(), &vel_mps); !why.empty())
      return process_.bus().reject(channel, why);
    if (!world_->setVelocityCommand(cmd.target_id, vel_mps, world_->utime()))
      process_.bus().reject(channel, "command for an unknown aircraft or not finite");
  }

  void publishFormation() {
    process_.bus().publish("FORMATION", formationMessage(world_->scenario(), world_->utime()));
    next_formation_utime_ = world_->utime() + 1000000;
  }

  void advance() {
    const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start_).count();
    const int64_t target_utime = static_cast<int64_t>(wall_s * options_.speed * 1e6);
    const double dt_s = options_.step_ms * 1e-3;
    // Bounded work per tick so commands are still handled when the machine falls behind.
    for (int k = 0; k < 200 && world_->utime() < target_utime && !world_->done(); ++k) publish(world_->step(dt_s));
    if (world_->utime() >= next_formation_utime_) publishFormation();
    if (world_->done()) {
      spdlog::info("scenario finished at t = {:.1f} s", world_->timeSinceStart_s());
      Process::stopFlag() = true;
    }
  }

  void publish(const glint::sim::StepEvents& events) {
    auto& bus = process_.bus();
    for (const auto& r : events.ranges) bus.publish("UWB_RANGE", glint::sim::toMessage(r));
    for (const auto& o : events.odometry) bus.publish(glint::runtime::channel("ODOM", o.id), glint::sim::toMessage(o));
    for (const auto& t : events.truth) bus.publish("TRUTH", glint::sim::toMessage(t));
  }

  Process& process_;
  SimOptions options_;
  std::unique_ptr<glint::sim::World> world_;
  std::chrono::steady_clock::time_point wall_start_;
  int64_t next_formation_utime_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  SimOptions options;
  std::unique_ptr<SimProcess> sim;
  return glint::runtime::processMain(
      "glint-sim", argc, argv,
      [&](CLI::App& app) {
        app.add_option("--scenario", options.scenario, "scenario name (config/scenarios/NAME.yaml) or YAML path");
        using glint::runtime::cli::InRange;
        using glint::runtime::cli::Positive;
        app.add_option("--agents", options.agents, "number of aircraft (default: the scenario's)")
            ->check(InRange(1, glint::sim::kMaxAgents));
        app.add_option("--seed", options.seed, "random seed (default: the scenario's)")->check(CLI::NonNegativeNumber);
        app.add_option("--duration", options.duration_s, "simulated seconds (default: the scenario's)")
            ->check(Positive(glint::sim::kMaxDurationS));
        app.add_option("--speed", options.speed, "real-time factor")->check(InRange(0.01, glint::sim::kMaxSpeed));
        app.add_option("--step-ms", options.step_ms, "integration step, ms")->check(InRange(0.1, 100.0));
      },
      [&](Process& process) { sim = std::make_unique<SimProcess>(process, options); },
      /*with_id=*/false);
}

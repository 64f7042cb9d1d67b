// glint-sim: the simulated world. Publishes UWB_RANGE (every exchange, ~250 Hz in all; with the
// ranges placed on the links, each on both ends' links with sender_id = that end), ODOM_<i>
// (50 Hz), TRUTH (50 Hz) and FORMATION (the scenario's shape, at start and every second), and
// applies CMD_VEL_<i>. Paced against the wall clock by --speed (the only glint process that
// reads the wall clock for its logic); message times are simulation time.
// With a scenario's `autopilot:` every aircraft flies behind an emulated autopilot instead
// (sim/emulated_fleet.hpp): MAVLink on UDP address:(base_port + id), which glint-mavlink bridges;
// then glint-sim publishes no ODOM_<i> and takes no CMD_VEL_<i> (UWB_RANGE, TRUTH and FORMATION
// as before).
// With a scenario's `uwb: {device: linktrack}` every aircraft's radio is an emulated Nooploop
// LinkTrack (sim/emulated_linktrack.hpp) on a pseudo-terminal whose slave path glint-sim writes
// to --uwb-pty-dir/linktrack_<i>.pty; glint-uwb reads it and publishes UWB_RANGE, glint-sim does
// not (--uwb-capture DIR: each stream also into DIR/linktrack_<i>.bin, and every range the world
// drew into DIR/ranges.csv — utime_us,initiator_id,responder_id,range_m,nlos with range_m exact
// (%.17g) — what a driver reading the captures must give back to the module's mm).
#include <glint/formation_t.hpp>
#include <glint/odometry_t.hpp>
#include <glint/truth_t.hpp>
#include <glint/uwb_range_t.hpp>
#include <glint/velocity_cmd_t.hpp>

#include <sys/resource.h>

#include <cmath>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <optional>
#include <memory>
#include <vector>

#include "autopilot/link.hpp"

#include "runtime/cli_checks.hpp"
#include "runtime/process.hpp"
#include "sim/command_gate.hpp"
#include "sim/emulated_fleet.hpp"
#include "sim/emulated_linktrack.hpp"
#include "sim/linktrack_pty.hpp"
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
  std::string autopilot_address;  // "": the scenario's (autopilot.address)
  std::string uwb_pty_dir;        // with uwb.device linktrack: where linktrack_<i>.pty are written
  std::string uwb_capture_dir;    // "": no capture; else linktrack_<i>.bin per aircraft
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
    if (!options.autopilot_address.empty()) {
      if (!scenario.autopilot.enabled)
        throw std::invalid_argument("--autopilot-address: scenario " + scenario.name + " has no autopilot section");
      scenario.autopilot.address = options.autopilot_address;
      glint::sim::validateScenario(scenario, "--autopilot-address");
    }
    world_ = std::make_unique<glint::sim::World>(scenario, 0);
    spdlog::info("scenario {} ({} agents, {:.0f} s, seed {}), speed x{}", scenario.name, scenario.numAgents(),
                 scenario.duration_s, scenario.seed, options.speed);
    raisePriority();

    auto& bus = process.bus();
    if (scenario.uwb.device == "linktrack") openRadios(scenario);
    if (scenario.autopilot.enabled) {
      openAutopilots(scenario);
    } else {
      bus.subscribe<glint::velocity_cmd_t>("CMD_VEL_[0-9]+", [this](const glint::velocity_cmd_t& cmd, const std::string& channel) {
        onCommand(cmd, channel);
      }, 1000);
    }
    bus.addTimer(std::chrono::milliseconds(2), [this] { advance(); });
    wall_start_ = std::chrono::steady_clock::now();
    publishFormation();
  }

 private:
  // One emulated LinkTrack per aircraft on its pseudo-terminal, named in the run folder before
  // the world's clock starts (the launcher starts the drivers once every file is there).
  void openRadios(const glint::sim::Scenario& scenario) {
    if (options_.uwb_pty_dir.empty())
      throw std::invalid_argument("scenario " + scenario.name + " has uwb device linktrack: --uwb-pty-dir DIR is needed");
    for (int id = 0; id < scenario.numAgents(); ++id) {
      const std::string capture =
          options_.uwb_capture_dir.empty() ? "" : options_.uwb_capture_dir + "/linktrack_" + std::to_string(id) + ".bin";
      radios_.push_back(std::make_unique<glint::sim::EmulatedLinkTrack>(id));
      ptys_.push_back(std::make_unique<glint::sim::LinkTrackPty>(capture));
      process_.bus().addReadable(ptys_.back()->masterFd(), [this, id] { ptys_[static_cast<std::size_t>(id)]->drainInput(); });
    }
    if (!options_.uwb_capture_dir.empty()) {
      const std::string path = options_.uwb_capture_dir + "/ranges.csv";
      drawn_ranges_.reset(std::fopen(path.c_str(), "w"));
      if (!drawn_ranges_) throw std::runtime_error("cannot write " + path + ": " + std::strerror(errno));
      std::fprintf(drawn_ranges_.get(), "utime_us,initiator_id,responder_id,range_m,nlos\n");
    }
    for (int id = 0; id < scenario.numAgents(); ++id)
      glint::sim::writeFileAtomically(glint::sim::linktrackPtyFile(options_.uwb_pty_dir, id),
                                      ptys_[static_cast<std::size_t>(id)]->slavePath() + "\n");
    spdlog::info("{} emulated LinkTrack radios (NodeFrame2, system time = sim time in ms) on {}..{}, named in {}; no UWB_RANGE",
                 scenario.numAgents(), ptys_.front()->slavePath(), ptys_.back()->slavePath(), options_.uwb_pty_dir);
  }

  // At the scenario's end the emulated radios hand over what they still hold: the simulator stays
  // (for at most a second of wall time) until every driver has read its last frame, so a run's
  // last exchanges reach UWB_RANGE too; a driver that is gone does not hold it up longer.
  bool radiosDrained() {
    if (radios_.empty()) return true;
    const auto now = std::chrono::steady_clock::now();
    if (!drain_deadline_) drain_deadline_ = now + std::chrono::seconds(1);
    bool drained = true;
    for (std::size_t id = 0; id < radios_.size(); ++id)
      drained = drained && radios_[id]->queued().empty() && ptys_[id]->unread() == 0;
    if (!drained && now >= *drain_deadline_) {
      spdlog::warn("scenario end: a radio's driver did not read its last frames within 1 s");
      return true;
    }
    return drained;
  }

  void flushRadios() {
    for (std::size_t id = 0; id < radios_.size(); ++id) ptys_[id]->flush(*radios_[id]);
  }

  // One emulated autopilot per aircraft, booted at the world's start (its time_boot_ms is
  // simulation time), each on its own UDP port, read in the bus's loop.
  void openAutopilots(const glint::sim::Scenario& scenario) {
    const auto& a = scenario.autopilot;
    fleet_ = std::make_unique<glint::sim::EmulatedFleet>(scenario, world_->utime());
    for (int id = 0; id < scenario.numAgents(); ++id) {
      links_.push_back(std::make_unique<glint::autopilot::UdpListenLink>(a.address, static_cast<uint16_t>(a.base_port + id)));
      process_.bus().addReadable(links_.back()->fd(), [this, id] { onLinkReadable(id); });
    }
    unsent_.assign(links_.size(), 0);
    for (int id = 0; id < fleet_->size(); ++id) modes_.push_back(fleet_->autopilot(id).customMode());
    spdlog::info("{} emulated {} autopilots (MAVLink) on udpin://{}:{}..{}; no ODOM_<i>, no CMD_VEL_<i>",
                 scenario.numAgents(), a.flavour, a.address, a.base_port, a.base_port + scenario.numAgents() - 1);
  }

  void onLinkReadable(int id) {
    uint8_t buffer[2048];
    for (int k = 0; k < 64; ++k) {  // bounded: the other links and the clock are served too
      const long n = links_[static_cast<std::size_t>(id)]->read(buffer, sizeof(buffer));
      if (n <= 0) break;
      fleet_->onBytes(id, buffer, static_cast<std::size_t>(n), world_->utime());
    }
    fleet_->applySetpoints(*world_);
    flushFrames(id);
  }

  void flushFrames(int id) {
    auto& link = *links_[static_cast<std::size_t>(id)];
    const uint32_t mode = fleet_->autopilot(id).customMode();
    if (mode != modes_[static_cast<std::size_t>(id)]) {  // the operator's view of the handshake
      spdlog::info("aircraft {}: autopilot mode {} -> {} at t = {:.3f} s", id, modes_[static_cast<std::size_t>(id)], mode,
                   world_->timeSinceStart_s());
      modes_[static_cast<std::size_t>(id)] = mode;
    }
    // One frame a datagram; before the bridge's first datagram there is nobody to send to.
    for (const auto& f : fleet_->takeFrames(id))
      if (!link.write(f.data(), f.size())) ++unsent_[static_cast<std::size_t>(id)];
  }

  void updateDetail() {
    std::string detail;
    uint64_t drops = 0;
    for (std::size_t id = 0; id < radios_.size(); ++id) {
      const auto& c = radios_[id]->counters();
      detail += (id ? " " : "") + std::string("uwb") + std::to_string(id) + "=frames:" + std::to_string(c.frames) +
                ",written:" + std::to_string(c.frames_written) + ",dropped:" + std::to_string(c.dropped);
      drops += c.dropped;
    }
    // The frames a full terminal refused are the heartbeat's drops too.
    process_.bus().countDropped(static_cast<int64_t>(drops - reported_drops_));
    reported_drops_ = drops;
    for (std::size_t id = 0; id < links_.size(); ++id) {
      const auto& ap = fleet_->autopilot(static_cast<int>(id));
      const auto& c = ap.counters();
      detail += (detail.empty() ? "" : " ") + std::string("ap") + std::to_string(id) + "=mode:" + std::to_string(ap.customMode()) +
                ",in:" + std::to_string(c.frames_in) + ",sp:" + std::to_string(c.setpoints_applied) + "/" +
                std::to_string(c.setpoints_received) + ",refused:" + std::to_string(c.mode_switches_refused) +
                ",failsafes:" + std::to_string(c.failsafes) + ",unsent:" + std::to_string(unsent_[id]);
    }
    process_.setDetail(detail);
  }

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
    for (int k = 0; k < 200 && world_->utime() < target_utime && !world_->done(); ++k) {
      publish(world_->step(dt_s));
      if (fleet_) fleet_->applySetpoints(*world_);  // a failsafe's hold, from the step's tick
    }
    // The radios first: a range then reaches its agent before the telemetry of the same step,
    // whose odometry may close the agent's broadcast period (else the range rides the next one).
    flushRadios();
    if (fleet_)
      for (int id = 0; id < fleet_->size(); ++id) flushFrames(id);
    if ((fleet_ || !radios_.empty()) && world_->utime() >= next_detail_utime_) {
      updateDetail();
      next_detail_utime_ = world_->utime() + 1000000;
    }
    if (world_->utime() >= next_formation_utime_) publishFormation();
    if (world_->done() && radiosDrained()) {
      if (fleet_ || !radios_.empty()) updateDetail();  // the stopping heartbeat carries the final counts
      spdlog::info("scenario finished at t = {:.1f} s", world_->timeSinceStart_s());
      Process::stopFlag() = true;
    }
  }

  void publish(const glint::sim::StepEvents& events) {
    auto& bus = process_.bus();
    if (radios_.empty() && bus.onLinks("UWB_RANGE")) {
      // Each end's radio reports the exchange on its own aircraft's link, as a driver would
      // onboard: an agent wakes for its own ranges only, not the swarm's 250 a second.
      for (const auto& r : events.ranges) {
        glint::uwb_range_t msg = glint::sim::toMessage(r);
        for (const int id : {r.id_a, r.id_b}) {
          msg.sender_id = id;
          bus.publishForAircraft(id, "UWB_RANGE", msg);
        }
      }
    } else if (radios_.empty()) {
      for (const auto& r : events.ranges) bus.publish("UWB_RANGE", glint::sim::toMessage(r));
    } else {
      for (const auto& r : events.ranges) {  // both ends' modules hear the exchange
        for (const int id : {r.id_a, r.id_b}) radios_[static_cast<std::size_t>(id)]->onRange(r);
        if (drawn_ranges_)
          std::fprintf(drawn_ranges_.get(), "%lld,%d,%d,%.17g,%d\n", static_cast<long long>(r.utime), r.id_a, r.id_b,
                       r.range_m, r.nlos ? 1 : 0);
      }
    }
    if (fleet_) {
      fleet_->onStep(events, world_->utime());  // the autopilots' telemetry instead of ODOM_<i>
    } else {
      for (const auto& o : events.odometry) bus.publish(glint::runtime::channel("ODOM", o.id), glint::sim::toMessage(o));
    }
    for (const auto& t : events.truth) bus.publish("TRUTH", glint::sim::toMessage(t));
  }

  // The simulator is the world's clock, and physics does not wait: on a host shared with the
  // aircraft's processes (each would have a computer of its own) it asks to be scheduled first,
  // so a busy swarm falls behind the world instead of slowing it. Without the privilege
  // (CAP_SYS_NICE) it runs as before.
  static void raisePriority() {
    constexpr int kNice = -5;
    if (::setpriority(PRIO_PROCESS, 0, kNice) == 0)
      spdlog::info("scheduling priority raised to nice {} (the world's clock before the swarm's processes)", kNice);
    else
      spdlog::info("scheduling priority not raised ({}): the simulator shares the CPU equally", std::strerror(errno));
  }

  Process& process_;
  SimOptions options_;
  std::unique_ptr<glint::sim::World> world_;
  std::chrono::steady_clock::time_point wall_start_;
  int64_t next_formation_utime_ = 0;
  // With the scenario's autopilot: the emulators, their links, frames no peer was there for.
  std::unique_ptr<glint::sim::EmulatedFleet> fleet_;
  std::vector<std::unique_ptr<glint::autopilot::UdpListenLink>> links_;
  std::vector<uint64_t> unsent_;
  std::vector<uint32_t> modes_;  // per aircraft, the autopilot mode last logged
  int64_t next_detail_utime_ = 0;
  // With the scenario's uwb device linktrack: the emulated modules and their terminals.
  std::vector<std::unique_ptr<glint::sim::EmulatedLinkTrack>> radios_;
  std::vector<std::unique_ptr<glint::sim::LinkTrackPty>> ptys_;
  struct CloseFile {
    void operator()(std::FILE* f) const { std::fclose(f); }
  };
  std::unique_ptr<std::FILE, CloseFile> drawn_ranges_;  // --uwb-capture: DIR/ranges.csv
  std::optional<std::chrono::steady_clock::time_point> drain_deadline_;  // the end's wait for the drivers
  uint64_t reported_drops_ = 0;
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
        app.add_option("--autopilot-address", options.autopilot_address,
                       "with the scenario's autopilot: the IPv4 address its emulated autopilots listen on "
                       "(default: the scenario's autopilot.address)")
            ->check(CLI::ValidIPV4);
        app.add_option("--uwb-pty-dir", options.uwb_pty_dir,
                       "with the scenario's uwb device linktrack: the folder where linktrack_<i>.pty names aircraft i's "
                       "pseudo-terminal (the run folder)")
            ->check(CLI::ExistingDirectory);
        app.add_option("--uwb-capture", options.uwb_capture_dir,
                       "with uwb device linktrack: also write each radio's byte stream to DIR/linktrack_<i>.bin and every drawn range to DIR/ranges.csv")
            ->check(CLI::ExistingDirectory);
      },
      [&](Process& process) { sim = std::make_unique<SimProcess>(process, options); },
      /*with_id=*/false);
}

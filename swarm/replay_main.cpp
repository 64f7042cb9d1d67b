// glint-replay LOG --out LOG2 [--scenario NAME] [--estimator aml|ekf] [--joint auto|on|off]
//              [--tau S] [--controllers] [--leader ID] [--anchor-after S] [--quiet] [--swarm-key FILE] [--tolerate-corrupt]
//
// Deterministic offline replay of a recorded run: the live processes' own objects — one
// EstimatorProcess per aircraft (and, with --controllers, one ControllerProcess) — run on a
// LogBus over LOG, configured by the same swarm configuration glint-launch uses (swarm_config.hpp:
// the run's --scenario gives the cameras, the leader and its anchor delay; without it the swarm
// defaults). LOG2 holds every input event, except the recorded estimates REL_POSE_* and their
// digests POSE_SUMMARY_* (and, with --controllers, CMD_VEL_*), plus what the processes publish, each right after the event that
// caused it and with its timestamp. Nothing reads the wall clock, so the same LOG gives a
// byte-identical LOG2; glint-eval reads LOG2 like a live recording.
//
// A signed log (runtime/signing.hpp): with --swarm-key every input is verified (unsigned, badly
// signed and replayed ones refused and counted) and what the replay publishes is signed as
// "glint-replay" with a counter from 1, so LOG2 stays byte-identical run to run; without it the
// trailers are stripped unchecked and the log is trusted. With --permissions (identities) the
// inputs are verified the same way and the output is left unsigned (the replay holds no
// identity key; its own estimates reach its controllers unchecked, never from the log).
//
// With --controllers the simulator in the log does not react to the commands (open loop): they
// show what the controllers would have commanded from the replayed estimates.
//
// Exit codes: 0 written, 1 the input cannot be read or holds no AGENT_STATE_<i>, 2 bad usage or
// the output cannot be written, 3 written, but corrupt records or undecodable messages had to be
// skipped (--tolerate-corrupt accepts that with exit 0). A last record cut off (a logger stopped
// mid-write) is a truncated tail, not corruption: a warning, exit 0.
#include <unistd.h>

#include <glint/formation_t.hpp>
#include <glint/status_t.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "controller/controller_process.hpp"
#include "estimator/estimator_process.hpp"
#include "runtime/cli_checks.hpp"
#include "runtime/log_bus.hpp"
#include "runtime/identity.hpp"
#include "runtime/signing.hpp"
#include "runtime/process.hpp"
#include "swarm/log_scan.hpp"
#include "swarm/swarm_config.hpp"

namespace fs = std::filesystem;

namespace {

struct ReplayOptions {
  std::string in_path, out_path;
  std::string scenario;  // the run's: cameras, and (--controllers) leader and anchor delay
  glint::swarm::SwarmOverrides overrides;
  double tau_s = 0.0;  // > 0: override
  bool controllers = false;
  int leader_id = -1;          // --controllers: -1 = the scenario's, else the log's FORMATION, else 0
  double anchor_after_s = -1;  // --controllers: < 0 = the scenario's take-off + 0.5 s
  bool quiet = false;
  bool tolerate_corrupt = false;
  std::string swarm_key_path;  // empty: signature trailers stripped, not checked
  std::string permissions_path;  // identities: inputs verified, the output unsigned
};

// A progress bar on stderr (a terminal only), shown once a replay has taken more than 0.5 s.
class Progress {
 public:
  explicit Progress(bool enabled) : enabled_(enabled && isatty(STDERR_FILENO) != 0), start_(clock::now()), last_(start_) {}
  void update(double fraction) {
    if (!enabled_ || (++calls_ & 1023) != 0) return;  // the clock only every 1024 events
    const auto now = clock::now();
    if (now - start_ < std::chrono::milliseconds(500) || now - last_ < std::chrono::milliseconds(100)) return;
    last_ = now;
    const int filled = static_cast<int>(std::min(1.0, fraction) * 40);
    std::fprintf(stderr, "\rglint-replay [%s%s] %5.1f %%", std::string(filled, '#').c_str(),
                 std::string(40 - filled, '.').c_str(), 100.0 * fraction);
    shown_ = true;
  }
  void finish() {
    if (shown_) std::fprintf(stderr, "\n");
  }
  double elapsedS() const { return std::chrono::duration<double>(clock::now() - start_).count(); }

 private:
  using clock = std::chrono::steady_clock;
  bool enabled_;
  clock::time_point start_, last_;
  uint64_t calls_ = 0;
  bool shown_ = false;
};

// Per aircraft in the log: its configuration (the scenario's where it has one).
std::map<int, glint::swarm::AircraftConfig> configure(const ReplayOptions& opt, const glint::swarm::LogScan& scan,
                                                      int* leader_id) {
  std::optional<glint::swarm::SwarmConfig> swarm;
  if (!opt.scenario.empty()) swarm = glint::swarm::configureSwarm(opt.scenario, opt.overrides);
  *leader_id = opt.leader_id >= 0 ? opt.leader_id
               : swarm            ? swarm->scenario.leader_id
                                  : scan.formation_leader_id.value_or(0);
  const double anchor_after_s =
      opt.anchor_after_s >= 0 ? opt.anchor_after_s : swarm ? swarm->leader_anchor_after_s : 0.5;
  std::map<int, glint::swarm::AircraftConfig> out;
  for (int id : scan.agent_ids) {
    const bool in_scenario = swarm && id < static_cast<int>(swarm->aircraft.size());
    auto a = in_scenario ? swarm->aircraft[id] : glint::swarm::defaultAircraft(id, opt.overrides, false, 0.0);
    a.controller.leader = id == *leader_id;
    a.controller.anchor_after_s = a.controller.leader ? anchor_after_s : 0.0;
    out[id] = a;
  }
  return out;
}

// One STATUS_REPLAY_ESTIMATOR_<i> per replayed estimator, at the log's last time: what its UWB
// estimators refused or down-weighted as outliers (the live heartbeat's detail says the same; the
// recorded STATUS_ESTIMATOR_<i> stay copied one to one).
void publishRobustCounts(glint::runtime::LogBus& bus,
                         const std::vector<std::unique_ptr<glint::estimator::EstimatorProcess>>& estimators) {
  for (const auto& e : estimators) {
    glint::status_t s{};
    s.utime = bus.stats().last_timestamp_us;
    s.sender_id = e->node().selfId();
    s.process = "glint-replay";
    s.state = glint::status_t::STATE_STOPPING;
    s.last_message_utime = s.utime;
    s.detail = "estimator (replayed); " + glint::estimator::robustCountsText(e->robustCounts());
    bus.publish(glint::runtime::channel("STATUS_REPLAY_ESTIMATOR", s.sender_id), s);
  }
}

int replay(const ReplayOptions& opt) {
  glint::swarm::LogScan scan;
  if (!glint::swarm::scanLog(opt.in_path, &scan)) {
    std::cerr << "glint-replay: error: cannot open the log " << opt.in_path << "\n";
    return 1;
  }
  if (scan.agent_ids.empty()) {
    std::cerr << "glint-replay: error: " << opt.in_path << " holds no AGENT_STATE_<i> channel (" << scan.events
              << " events)\n";
    return 1;
  }
  int leader_id = 0;
  std::map<int, glint::swarm::AircraftConfig> aircraft;
  try {
    aircraft = configure(opt, scan, &leader_id);
  } catch (const std::exception& e) {
    std::cerr << "glint-replay: error: " << e.what() << "\n";
    return 2;
  }
  std::unique_ptr<glint::runtime::LogBus> bus;
  try {
    bus = std::make_unique<glint::runtime::LogBus>(glint::runtime::LogBusOptions{
        opt.in_path, opt.out_path,
        opt.controllers ? "REL_POSE_.*|POSE_SUMMARY_.*|CMD_VEL_.*" : "REL_POSE_.*|POSE_SUMMARY_.*"});
  } catch (const std::exception& e) {
    std::cerr << "glint-replay: error: " << e.what() << "\n";
    return 2;
  }
  std::shared_ptr<glint::runtime::MessageVerifier> verifier;
  if (!opt.permissions_path.empty()) {
    try {
      verifier = glint::runtime::installSigning(*bus, nullptr,
                                                std::make_shared<const glint::runtime::Permissions>(
                                                    glint::runtime::Permissions::fromFile(opt.permissions_path)),
                                                "glint-replay", 1)
                     .verifier;
    } catch (const std::exception& e) {
      std::cerr << "glint-replay: error: " << e.what() << "\n";
      return 2;
    }
  } else if (opt.swarm_key_path.empty()) {
    glint::runtime::installTrailerStripping(*bus);
  } else {
    try {
      verifier = glint::runtime::installSigning(*bus, glint::runtime::SwarmKey::fromFile(opt.swarm_key_path),
                                                "glint-replay", 1).verifier;
    } catch (const std::exception& e) {
      std::cerr << "glint-replay: error: " << e.what() << "\n";
      return 2;
    }
  }
  std::vector<std::unique_ptr<glint::estimator::EstimatorProcess>> estimators;
  std::vector<std::unique_ptr<glint::controller::ControllerProcess>> controllers;
  int cameras = 0;
  try {
    for (const auto& [id, a] : aircraft) {
      estimators.push_back(std::make_unique<glint::estimator::EstimatorProcess>(*bus, id, a.estimator));
      cameras += a.estimator.calibration_path.empty() ? 0 : 1;
    }
    if (opt.controllers)
      for (const auto& [id, a] : aircraft)
        controllers.push_back(std::make_unique<glint::controller::ControllerProcess>(*bus, id, a.controller));
  } catch (const std::exception& e) {
    std::cerr << "glint-replay: error: " << e.what() << "\n";
    return 2;
  }
  if (cameras == 0 && scan.blob_events > 0 && !opt.quiet)
    std::cerr << "glint-replay: warning: the log holds BLOBS_<i> but no camera is configured; pass --scenario "
                 "(the run's) for the reflection and marker-baseline estimates\n";

  Progress progress(!opt.quiet);
  while (bus->spinOnce(0) > 0) progress.update(bus->fractionRead());
  progress.finish();
  publishRobustCounts(*bus, estimators);
  if (!bus->outputGood()) {
    std::cerr << "glint-replay: error: writing " << opt.out_path << " failed\n";
    return 2;
  }
  if (!opt.quiet) {
    const auto& s = bus->stats();
    const auto& c = bus->counters();
    const double log_s = (s.last_timestamp_us - s.first_timestamp_us) * 1e-6, wall_s = progress.elapsedS();
    std::fprintf(stderr,
                 "glint-replay: %lld events in, %lld out (%lld recorded REL_POSE/CMD_VEL dropped, %lld corrupt "
                 "records skipped); %zu estimators (%s, tau %.3g s)%s; %lld published; %lld malformed; %lld inputs "
                 "refused; %d cameras; %.2f s (%.0fx the log's %.1f s)\n",
                 static_cast<long long>(s.events_in), static_cast<long long>(bus->eventsWritten()),
                 static_cast<long long>(s.dropped_inputs), static_cast<long long>(s.corrupt_records), estimators.size(),
                 glint::estimator::toString(aircraft.begin()->second.estimator.swarm.kind),
                 aircraft.begin()->second.estimator.swarm.pairwise.tau_s,
                 opt.controllers ? (", controllers, leader " + std::to_string(leader_id)).c_str() : "",
                 static_cast<long long>(c.published), static_cast<long long>(c.decode_errors),
                 static_cast<long long>(c.rejected), cameras, wall_s, log_s / std::max(wall_s, 1e-6), log_s);
    if (verifier) {
      const auto& v = verifier->counts();
      std::fprintf(stderr, "glint-replay: %s: %lld accepted; refused %lld unsigned, %lld bad signature, %lld replayed, %lld truncated",
                   opt.permissions_path.empty() ? "swarm key" : "identities", static_cast<long long>(v.accepted),
                   static_cast<long long>(v.unsigned_messages), static_cast<long long>(v.bad_signature),
                   static_cast<long long>(v.replayed), static_cast<long long>(v.truncated));
      if (!opt.permissions_path.empty())
        std::fprintf(stderr, ", %lld unknown sender, %lld not permitted", static_cast<long long>(v.unknown_sender),
                     static_cast<long long>(v.not_permitted));
      std::fprintf(stderr, "\n");
    }
  }
  // A last record cut off (a logger stopped mid-write) loses only that record: a warning, exit 0.
  if (const int64_t tail = bus->stats().truncated_tail_bytes; tail > 0)
    std::fprintf(stderr, "glint-replay: warning: %s ends with a truncated record (%lld bytes, ignored)\n",
                 opt.in_path.c_str(), static_cast<long long>(tail));
  const int64_t corrupt = bus->stats().corrupt_records, undecodable = bus->counters().decode_errors;
  if (corrupt == 0 && undecodable == 0) return 0;
  if (!opt.tolerate_corrupt || !opt.quiet)
    std::fprintf(stderr, "glint-replay: %s: %s %lld corrupt records and %lld undecodable messages%s\n",
                 opt.tolerate_corrupt ? "warning" : "error", opt.in_path.c_str(), static_cast<long long>(corrupt),
                 static_cast<long long>(undecodable),
                 opt.tolerate_corrupt ? " skipped (tolerated)"
                                      : " skipped; the output holds only the rest (exit 3; --tolerate-corrupt accepts it)");
  return opt.tolerate_corrupt ? 0 : 3;
}

}  // namespace

int main(int argc, char** argv) {
  ReplayOptions opt;
  CLI::App app{"glint-replay: the estimators (and controllers) offline over a recorded log, deterministically"};
  app.add_option("log", opt.in_path, "recorded log (lcm-logger)")->required()->check(CLI::ExistingFile);
  app.add_option("--out", opt.out_path, "output log (overwritten)")->required();
  app.add_option_function<std::string>(
         "--estimator", [&opt](const std::string& name) { opt.overrides.estimator = *glint::estimator::parseEstimatorKind(name); },
         "UWB pose estimator of every aircraft: aml (paper 001) or ekf")
      ->check(CLI::IsMember({"aml", "ekf"}));
  app.add_option("--joint", opt.overrides.joint, "joint refinement: auto (on for aml), on, off")
      ->check(CLI::IsMember({"auto", "on", "off"}));
  app.add_option("--tau", opt.tau_s, "forgetting time constant of every UWB estimator, s (default: the swarm's)")
      ->check(glint::runtime::cli::Positive(3600.0));
  app.add_flag("--ignore-lever-arms", [&opt](int64_t) { opt.overrides.lever_arms = false; },
               "every estimator treats the UWB antennas as if at the body origins");
  app.add_flag("--controllers", opt.controllers, "also run the formation controllers (CMD_VEL_<i>)");
  app.add_option("--scenario", opt.scenario,
                 "the run's scenario (name or path): its cameras and, with --controllers, its leader and anchor delay, "
                 "configured as glint-launch configures them");
  app.add_option("--leader", opt.leader_id, "--controllers: leader id (default: the scenario's, else the log's FORMATION)")
      ->check(glint::runtime::cli::InRange(0, glint::runtime::kMaxAgentId));
  app.add_option("--anchor-after", opt.anchor_after_s,
                 "--controllers: leader's anchor delay, s (default: scenario take-off + 0.5, as glint-launch)")
      ->check(glint::runtime::cli::InRange(0.0, 3600.0));
  app.add_option("--swarm-key", opt.swarm_key_path,
                 "the swarm key: verify the log's signed messages (refusing unsigned, badly signed and replayed ones) "
                 "and sign the output; without it signatures are stripped unchecked");
  app.add_option("--permissions", opt.permissions_path,
                 "a glint-keys permissions file: verify the log's messages against its identities (refusing unsigned, "
                 "unknown, unpermitted, badly signed and replayed ones); the output is unsigned")
      ->excludes("--swarm-key");
  app.add_flag("--quiet", opt.quiet, "no progress bar, no summary line, no warnings");
  app.add_flag("--tolerate-corrupt", opt.tolerate_corrupt,
               "exit 0 even when corrupt records or undecodable messages were skipped (default: exit 3)");
  if (const int code = glint::runtime::cli::parse(app, argc, argv); code >= 0) return code;
  if (opt.tau_s > 0) opt.overrides.tau_s = opt.tau_s;
  spdlog::set_level(opt.quiet ? spdlog::level::err : spdlog::level::warn);
  if (fs::exists(opt.out_path) && fs::equivalent(opt.in_path, opt.out_path)) {
    std::cerr << "glint-replay: error: --out must differ from the input log\n";
    return 2;
  }
  try {
    return replay(opt);
  } catch (const std::exception& e) {
    std::cerr << "glint-replay: error: " << e.what() << "\n";
    return 2;
  }
}

// What every glint process shares: common options (--lcm-url, --id, --log-level, --swarm-key),
// spdlog logging tagged with the process and agent id, SIGINT/SIGTERM for a clean stop, the bus,
// a 1 Hz status heartbeat on STATUS_<NAME>_<id>, the supervisor's watchdog protocol
// (runtime/service_notify.hpp: READY=1 and WATCHDOG=1 pings from the loop when $NOTIFY_SOCKET is set), and with a swarm key signed messages
// (runtime/signing.hpp): everything published is signed, anything unsigned, badly signed or
// replayed is refused and counted in the status's rejected_inputs.
#pragma once

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "runtime/bus.hpp"
#include "runtime/fault_injector.hpp"
#include "runtime/fault_spec.hpp"
#include "runtime/service_notify.hpp"
#include "runtime/signing.hpp"
#include "runtime/traffic_table.hpp"

namespace glint::runtime {

// The largest agent id a process accepts on its command line.
inline constexpr int kMaxAgentId = 1023;

struct ProcessOptions {
  std::string lcm_url;           // the swarm bus; empty: $LCM_DEFAULT_URL, else kDefaultLcmUrl
  // The other buses (runtime/bus_placement.hpp); none given: one bus, the swarm's, for everything.
  std::vector<std::string> onboard_urls;  // an aircraft's process: its own; a ground tool: several
  std::string sim_url;
  std::vector<std::string> link_urls;  // "ID=URL": aircraft ID's link to the simulator
  std::string bus_placement;     // --bus-placement overrides of the default table
  std::string telemetry_url;     // heartbeats and pose summaries to the ground
  std::string command_url;       // the formation from the ground
  std::string buses_path;        // a run's buses.json (runtime/buses_file.hpp): the URLs not given
  int id = -1;                   // agent id; -1 for swarm-wide processes
  std::string log_level = "info";
  std::string swarm_key_path;    // empty: no signing (messages as LCM encodes them)
  // Identities (runtime/identity.hpp) instead of a swarm key: a glint-keys folder, or the key and
  // the permissions file named one by one (e.g. from systemd credentials).
  std::string identities_dir;
  std::string identity_key_path;
  std::string permissions_path;
  bool insecure = false;         // unsigned on a LAN (udpm ttl >= 1) only with this
  FaultSpec faults;              // testing: injected faults (--fault-*, --clock-*); none by default
};

// This process's identity key and the permissions from the options (--identities DIR gives
// DIR/keys/<name>.key and DIR/permissions.yaml; --identity-key and --permissions override each);
// both empty without identities. Throws std::runtime_error on a half-given pair.
struct IdentityFiles {
  std::string key_path, permissions_path;
  bool any() const { return !key_path.empty() || !permissions_path.empty(); }
};
IdentityFiles identityFiles(const ProcessOptions& options, const std::string& sender_tag);

// Adds --lcm-url, --log-level, --swarm-key, --identities/--identity-key/--permissions, the testing faults (--fault-*, --clock-*) and (when
// with_id) --id to app.
void addCommonOptions(CLI::App& app, ProcessOptions& options, bool with_id = true);

// The buses the options name: the swarm bus (resolveLcmUrl), the onboard and simulator buses,
// the placement; a --buses-file gives the ones not named. Throws std::invalid_argument for a bad
// placement, std::runtime_error for a bad buses file.
BusUrls busUrls(const ProcessOptions& options);

// "glint-estimator", 3 -> "STATUS_ESTIMATOR_3"; id -1 -> "STATUS_ESTIMATOR_ALL".
std::string statusChannel(const std::string& process_name, int id);
// Channel names of the message set: channel("ODOM", 2) -> "ODOM_2".
std::string channel(const std::string& base, int id);
// A number as a command-line argument that parses back to the same double, bit for bit (%.17g):
// the launcher hands settings to its children this way, so they run what the replay runs.
std::string exactArg(double value);

class Process {
 public:
  Process(std::string name, const ProcessOptions& options);
  ~Process();

  Bus& bus() { return *bus_; }
  const std::string& name() const { return name_; }
  int id() const { return options_.id; }

  // Runs the loop until SIGINT/SIGTERM (or the end of a file:// log). Returns the exit code. While
  // it runs, a signal also arms a 0.9 s stop watchdog: a handler stuck on one input cannot keep
  // the process from stopping (it exits with code 3, saying so).
  int run();
  // Set by the signal handler; tests and tools may set it too.
  static std::atomic<bool>& stopFlag();

  void setDetail(std::string detail) { detail_ = std::move(detail); }
  // Runs right before every heartbeat is published (the detail and degraded flag it sets go out
  // in that heartbeat, not the next one).
  void setBeforeHeartbeat(std::function<void()> hook) { before_heartbeat_ = std::move(hook); }
  void setDegraded(bool degraded) { degraded_ = degraded; }
  // With a swarm key: what the verifier accepted and refused; nullptr without one.
  const VerifierCounts* signingCounts() const { return signing_.verifier ? &signing_.verifier->counts() : nullptr; }
  // With injected faults: what they did; nullptr without.
  const FaultInjector* faults() const { return faults_.get(); }

 private:
  void publishHeartbeat(int8_t state);

  std::string name_;
  ProcessOptions options_;
  std::unique_ptr<FaultInjector> faults_;  // before bus_: outlives it
  std::unique_ptr<Bus> bus_;
  BusSigning signing_;
  std::string status_channel_;
  std::string detail_;
  std::function<void()> before_heartbeat_;
  ServiceNotifier notifier_;  // $NOTIFY_SOCKET: READY, the watchdog pings, STOPPING
  bool degraded_ = false;
  int64_t start_wall_us_ = 0;
  int64_t last_received_ = 0, last_published_ = 0, last_beat_wall_us_ = 0;
  TrafficTable traffic_{0};
};

// main() for a glint process: parses the command line (CLI11), builds the Process and calls
// setup(process) to subscribe and add timers, then runs it. Any start-up error is printed as one
// clear line and gives exit code 2; a clean stop gives 0.
int processMain(const std::string& name, int argc, char** argv,
                const std::function<void(CLI::App&)>& add_options,
                const std::function<void(Process&)>& setup, bool with_id = true);

int64_t wallClockMicros();

}  // namespace glint::runtime

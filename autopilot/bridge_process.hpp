// glint-mavlink as an object on a Bus: subscribes CMD_VEL_<I>, publishes ODOM_<I>, and talks
// MAVLink to one autopilot over a Link (autopilot/link.hpp), through AutopilotBridge. Its
// heartbeat (STATUS_MAVLINK_<I>) carries the link's counters in `detail` as key=value pairs.
#pragma once

#include <CLI/CLI.hpp>

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "autopilot/bridge.hpp"
#include "autopilot/link.hpp"
#include "runtime/process.hpp"

namespace glint::autopilot {

struct BridgeSettings {
  std::string link_url;
  std::string autopilot = "px4";   // px4 | ardupilot
  std::string clock = "host";      // host | autopilot
  int64_t clock_offset_us = 0;     // --clock autopilot: bus = autopilot time + this
  std::vector<double> geofence;    // xmin,xmax,ymin,ymax,zmin,zmax in L_i (empty: the default box)
  std::string mavlink_key_path;    // sign and require signed frames
  int mavlink_link_id = 0;
  int target_system = 0;
  int system_id = 245, component_id = 191;
  double time_scale = 1.0;         // the bridge's clock runs this much faster than the wall clock
  BridgeConfig bridge;             // the rules' numbers
};

// Adds glint-mavlink's options to app.
void addBridgeOptions(CLI::App& app, BridgeSettings& settings);
// The settings' checked bridge configuration (throws std::invalid_argument naming the option).
BridgeConfig bridgeConfig(const BridgeSettings& settings);
// A MAVLink signing key from a file: 64 hex digits, or 32 raw bytes.
mavlink::SigningKey loadMavlinkKey(const std::string& path);

class BridgeProcess {
 public:
  BridgeProcess(runtime::Process& process, const BridgeSettings& settings);

  const AutopilotBridge& bridge() const { return bridge_; }

 private:
  void onReadable();
  void onTick();
  void flush();
  void updateStatus();
  int64_t nowUs() const;
  int64_t receiveBusUs() const;

  runtime::Process& process_;
  BridgeSettings settings_;
  AutopilotBridge bridge_;
  std::unique_ptr<Link> link_;
  std::string odom_channel_, cmd_channel_;
  std::string logged_notice_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  int64_t odom_published_ = 0, odom_refused_ = 0, link_read_errors_ = 0;
  // The previous heartbeat's totals, for rates.
  struct Totals {
    int64_t frames_in = 0, frames_out = 0, setpoints = 0, odom = 0, at_us = 0;
  } last_totals_;
};

}  // namespace glint::autopilot

#include "autopilot/bridge_process.hpp"

#include <glint/odometry_t.hpp>
#include <glint/velocity_cmd_t.hpp>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>

#include "autopilot/bridge_messages.hpp"
#include "runtime/cli_checks.hpp"
#include "sanity/message_checks.hpp"

namespace glint::autopilot {

namespace {

int64_t steadyMicros() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

std::string fixed1(double v) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.1f", v);
  return text;
}

}  // namespace

void addBridgeOptions(CLI::App& app, BridgeSettings& s) {
  using runtime::cli::InRange;
  using runtime::cli::Positive;
  BridgeConfig& c = s.bridge;
  app.add_option("--link", s.link_url, "udp://HOST:PORT | udpin://[ADDR]:PORT | serial:/dev/ttyACM0[:BAUD]")->required();
  app.add_option("--autopilot", s.autopilot, "px4 | ardupilot")->check(CLI::IsMember({"px4", "ardupilot"}));
  app.add_option("--clock", s.clock,
                 "host: map the autopilot's time onto this host's clock; autopilot: the autopilot's time is the bus "
                 "clock (+ --clock-offset-us), as under the simulator")
      ->check(CLI::IsMember({"host", "autopilot"}));
  app.add_option("--clock-offset-us", s.clock_offset_us, "with --clock autopilot: bus time = autopilot time + this")
      ->check(InRange(-4.1e15, 4.1e15));
  app.add_flag("--arm", c.arm, "arm the vehicle once in offboard (never without this flag)");
  app.add_flag("--no-request-mode", [&c](int64_t) { c.request_mode = false; },
               "never ask for offboard/guided: the pilot switches, the bridge streams");
  app.add_option("--command-timeout", c.command_timeout_s, "s without CMD_VEL before zero velocity")
      ->check(InRange(0.05, 10.0));
  app.add_option("--hold-after", c.hold_after_s, "s without CMD_VEL before the hold mode")->check(InRange(0.1, 600.0));
  app.add_option("--setpoint-rate", c.setpoint_rate_hz, "setpoint stream, Hz")->check(InRange(10.0, 100.0));
  app.add_option("--stream-before-mode", c.stream_before_mode_s, "s of setpoint stream before offboard is asked for")
      ->check(InRange(0.2, 10.0));
  app.add_option("--heartbeat-timeout", c.heartbeat_timeout_s, "s of autopilot silence before 'autopilot lost'")
      ->check(InRange(0.2, 30.0));
  app.add_option("--max-speed", c.max_speed_mps, "horizontal speed limit, m/s")->check(InRange(0.0, 20.0));
  app.add_option("--max-climb", c.max_climb_mps, "vertical speed limit, m/s")->check(InRange(0.0, 10.0));
  app.add_option("--max-yaw-rate", c.max_yaw_rate_radps, "yaw rate limit, rad/s")->check(InRange(0.0, 6.0));
  app.add_option("--geofence", s.geofence, "xmin,xmax,ymin,ymax,zmin,zmax in L_i (north-west-up of the local frame), m")
      ->delimiter(',')
      ->expected(6)
      ->check(InRange(-10000.0, 10000.0));
  app.add_option("--time-scale", s.time_scale,
                 "the bridge's clock against the wall clock: a simulator's real-time factor (its autopilots "
                 "then see the setpoint rate and timeouts in their own time)")
      ->check(InRange(0.01, 100.0));
  app.add_option("--target-system", s.target_system, "the autopilot's system id (0: the first heard)")
      ->check(InRange(0, 255));
  app.add_option("--system-id", s.system_id, "the bridge's own system id")->check(InRange(1, 255));
  app.add_option("--component-id", s.component_id, "the bridge's own component id")->check(InRange(1, 255));
  app.add_option("--mavlink-key", s.mavlink_key_path, "MAVLink 2 signing key file (64 hex digits or 32 bytes)");
  app.add_option("--mavlink-link-id", s.mavlink_link_id, "signing link id")->check(InRange(0, 255));
}

mavlink::SigningKey loadMavlinkKey(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument("--mavlink-key: cannot read " + path);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (text.size() > 4096) throw std::invalid_argument("--mavlink-key: " + path + " is not a key (too long)");
  mavlink::SigningKey key{};
  std::string hex;
  for (char ch : text)
    if (!std::isspace(static_cast<unsigned char>(ch))) hex.push_back(ch);
  const bool is_hex = hex.size() == 64 && hex.find_first_not_of("0123456789abcdefABCDEF") == std::string::npos;
  if (is_hex) {
    for (std::size_t k = 0; k < 32; ++k) key[k] = static_cast<uint8_t>(std::stoi(hex.substr(2 * k, 2), nullptr, 16));
  } else if (text.size() == 32) {
    for (std::size_t k = 0; k < 32; ++k) key[k] = static_cast<uint8_t>(text[k]);
  } else {
    throw std::invalid_argument("--mavlink-key: " + path + " must hold 64 hex digits or 32 raw bytes");
  }
  bool all_same = true;
  for (uint8_t b : key) all_same = all_same && b == key[0];
  if (all_same) throw std::invalid_argument("--mavlink-key: " + path + " is not a secret (every byte the same)");
  return key;
}

BridgeConfig bridgeConfig(const BridgeSettings& s) {
  BridgeConfig c = s.bridge;
  c.autopilot = s.autopilot == "ardupilot" ? AutopilotKind::kArdupilot : AutopilotKind::kPx4;
  c.target_sysid = static_cast<uint8_t>(s.target_system);
  c.own_sysid = static_cast<uint8_t>(s.system_id);
  c.own_compid = static_cast<uint8_t>(s.component_id);
  c.telemetry.clock.mode = s.clock == "autopilot" ? ClockMode::kDevice : ClockMode::kHost;
  c.telemetry.clock.device_offset_us = s.clock_offset_us;
  if (!s.geofence.empty()) {
    if (s.geofence.size() != 6) throw std::invalid_argument("--geofence: expected xmin,xmax,ymin,ymax,zmin,zmax");
    for (int a = 0; a < 3; ++a) {
      c.geofence.min_m[a] = s.geofence[2 * a];
      c.geofence.max_m[a] = s.geofence[2 * a + 1];
      if (!(c.geofence.min_m[a] < c.geofence.max_m[a]))
        throw std::invalid_argument("--geofence: each minimum must be below its maximum");
    }
  }
  if (!s.mavlink_key_path.empty()) {
    const auto key = loadMavlinkKey(s.mavlink_key_path);
    c.signing = mavlink::SigningOptions{key, static_cast<uint8_t>(s.mavlink_link_id)};
    mavlink::VerifyOptions v;
    v.key = key;
    v.require_signed = true;
    v.clock = [] { return mavlink::signingTimestampFromUnixMicros(runtime::wallClockMicros()); };
    c.verification = v;
  }
  return c;
}

BridgeProcess::BridgeProcess(runtime::Process& process, const BridgeSettings& settings)
    : process_(process), settings_(settings), bridge_(bridgeConfig(settings)), link_(openLink(settings.link_url)) {
  if (process.id() < 0) throw std::invalid_argument("glint-mavlink needs --id");
  odom_channel_ = runtime::channel("ODOM", process.id());
  cmd_channel_ = runtime::channel("CMD_VEL", process.id());
  auto& bus = process.bus();
  // Command authority: only CMD_VEL_<I> with target I moves this aircraft.
  bus.subscribe<glint::velocity_cmd_t>(cmd_channel_, [this](const glint::velocity_cmd_t& cmd, const std::string& channel) {
    if (cmd.target_id != process_.id()) return process_.bus().reject(channel, "command target does not match its channel");
    if (const char* why = sanity::check(cmd); *why) return process_.bus().reject(channel, why);
    bridge_.onCommand(fromMessage(cmd), nowUs());
    flush();
  }, 100);
  bus.addReadable(link_->fd(), [this] { onReadable(); });
  // Ticks at least 2.5 per setpoint period of the wall clock.
  const double period_wall_ms = 1000.0 / (settings.bridge.setpoint_rate_hz * settings.time_scale);
  bus.addTimer(std::chrono::milliseconds(std::max(1, std::min(10, static_cast<int>(period_wall_ms / 2.5)))),
               [this] { onTick(); });
  process.setBeforeHeartbeat([this] { updateStatus(); });
  spdlog::info("MAVLink link {} ({}), clock {}", link_->describe(), settings.autopilot, settings.clock);
  onTick();  // the first HEARTBEAT now: a udp:// vehicle learns where to send
}

int64_t BridgeProcess::nowUs() const {
  // Every rule's time (setpoint rate, timeouts, heartbeats) on a clock that runs time_scale times
  // the wall clock: under a simulator at --speed S the autopilot sees them in its own time.
  const auto wall_us = std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - start_);
  return static_cast<int64_t>(static_cast<double>(wall_us.count()) * settings_.time_scale);
}

int64_t BridgeProcess::receiveBusUs() const {
  // kHost maps onto this host's clock; under the simulator only the differences matter.
  return settings_.clock == "host" ? runtime::wallClockMicros() : steadyMicros();
}

void BridgeProcess::onReadable() {
  uint8_t buffer[2048];
  for (int k = 0; k < 64; ++k) {  // bounded: the bus is served between bursts
    const long n = link_->read(buffer, sizeof(buffer));
    if (n < 0) {
      if (link_read_errors_++ == 0) spdlog::error("link {} failed (device gone?)", link_->describe());
      break;
    }
    if (n == 0) break;
    bridge_.onBytes(buffer, static_cast<std::size_t>(n), nowUs(), receiveBusUs());
  }
  flush();
}

void BridgeProcess::onTick() {
  bridge_.tick(nowUs());
  flush();
}

void BridgeProcess::flush() {
  if (bridge_.notice() != logged_notice_) {  // what the operator must know goes to the log too
    logged_notice_ = bridge_.notice();
    const auto s = bridge_.state();
    if (s == BridgeState::kLost || s == BridgeState::kReleased || s == BridgeState::kRefused)
      spdlog::warn("{} (state {}, mode {})", logged_notice_, stateName(s), bridge_.modeName());
    else
      spdlog::info("{} (state {}, mode {})", logged_notice_, stateName(s), bridge_.modeName());
  }
  for (const auto& frame : bridge_.takeFrames())
    if (!link_->write(frame.data(), frame.size())) process_.bus().countDropped();
  for (const auto& sample : bridge_.takeOdometry()) {
    const glint::odometry_t msg = toMessage(sample, process_.id());
    if (const char* why = sanity::check(msg); *why) {
      ++odom_refused_;
      process_.bus().reject(odom_channel_, why);
      continue;
    }
    process_.bus().publish(odom_channel_, msg);
    ++odom_published_;
  }
}

void BridgeProcess::updateStatus() {
  const auto& p = bridge_.parserCounts();
  const auto& c = bridge_.counts();
  const auto& t = bridge_.telemetryCounts();
  const int64_t now = nowUs();
  Totals totals{static_cast<int64_t>(p.frames), c.frames_out, c.setpoints_sent, odom_published_, now};
  const double dt_s = last_totals_.at_us > 0 ? 1e-6 * static_cast<double>(now - last_totals_.at_us) : 0.0;
  auto rate = [&](int64_t a, int64_t b) { return dt_s > 0 ? static_cast<double>(a - b) / dt_s : 0.0; };
  std::ostringstream d;
  d << "state=" << stateName(bridge_.state()) << " mode=" << (bridge_.autopilotHeard() ? bridge_.modeName() : "none")
    << " armed=" << (bridge_.armed() ? 1 : 0) << " in_hz=" << fixed1(rate(totals.frames_in, last_totals_.frames_in))
    << " out_hz=" << fixed1(rate(totals.frames_out, last_totals_.frames_out))
    << " setpoint_hz=" << fixed1(rate(totals.setpoints, last_totals_.setpoints))
    << " odom_hz=" << fixed1(rate(totals.odom, last_totals_.odom)) << " frames_in=" << p.frames
    << " setpoints=" << c.setpoints_sent << " odom=" << odom_published_ << " crc_errors=" << p.crc_errors
    << " seq_lost=" << p.seq_lost << " unknown_ids=" << p.unknown_ids << " signature_failures="
    << (p.signature_failures + p.unsigned_refused + p.replayed) << " out_of_bounds=" << (t.out_of_bounds + odom_refused_)
    << " limited=" << c.setpoints_limited << " fenced=" << c.setpoints_fenced << " lost=" << c.autopilot_lost
    << " released=" << c.releases << " last_ack=" << bridge_.lastAck();
  if (bridge_.state() == BridgeState::kLost) d << " | autopilot lost";
  if (!bridge_.notice().empty()) d << " | " << bridge_.notice();
  last_totals_ = totals;
  process_.setDetail(d.str());
  const auto s = bridge_.state();
  process_.setDegraded(s == BridgeState::kLost || s == BridgeState::kReleased || s == BridgeState::kRefused ||
                       s == BridgeState::kWaitingForAutopilot);
}

}  // namespace glint::autopilot

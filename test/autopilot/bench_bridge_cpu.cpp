// The CPU of one glint-mavlink process at 50 Hz odometry: a vehicle written here streams
// HEARTBEAT (1 Hz) and DISTANCE_SENSOR + ATTITUDE + LOCAL_POSITION_NED (50 Hz) to it over UDP on
// loopback; the bridge publishes ODOM on a process-local bus (memq://: no traffic) and streams its
// setpoints back. Its user + system time over the measured window, from /proc, as a share of one
// core. Usage: bench_bridge_cpu [GLINT_MAVLINK] [SECONDS] [PORT]
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "autopilot/link.hpp"
#include "autopilot/mavlink_codec.hpp"
#include "runtime/child_process.hpp"

namespace mav = glint::mavlink;

namespace {

// utime + stime of a process, seconds.
double cpuSeconds(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto close = text.rfind(')');
  if (close == std::string::npos) return -1;
  std::istringstream rest(text.substr(close + 2));
  std::string field;
  long long utime = 0, stime = 0;
  for (int k = 3; k <= 15; ++k) {
    rest >> field;
    if (k == 14) utime = std::stoll(field);
    if (k == 15) stime = std::stoll(field);
  }
  return static_cast<double>(utime + stime) / static_cast<double>(sysconf(_SC_CLK_TCK));
}

}  // namespace

int main(int argc, char** argv) {
  const std::string bridge = argc > 1 ? argv[1] : GLINT_BIN_DIR "/glint-mavlink";
  const double seconds = argc > 2 ? std::stod(argv[2]) : 30.0;
  const int port = argc > 3 ? std::stoi(argv[3]) : 14999;
  glint::autopilot::UdpListenLink vehicle("127.0.0.1", static_cast<uint16_t>(port));
  glint::runtime::ChildProcess child({bridge, "--id", "0", "--link", "udp://127.0.0.1:" + std::to_string(port),
                                      "--clock", "autopilot", "--lcm-url", "memq://", "--log-level", "warn"},
                                     "/tmp/bench_bridge_cpu.log");
  mav::Encoder enc(1, 1);
  int64_t setpoints = 0, odometry_samples = 0;
  mav::Parser parser([&](const mav::Frame& f) { setpoints += f.msgid == mav::SetPositionTargetLocalNed::kId; });
  const auto start = std::chrono::steady_clock::now();
  auto next = start;
  double cpu_at_warm = -1, warm_s = 5.0;
  for (int k = 0;; ++k) {
    next += std::chrono::milliseconds(20);
    std::this_thread::sleep_until(next);
    const double t_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    uint8_t buf[2048];
    long n;
    while ((n = vehicle.read(buf, sizeof(buf))) > 0) parser.feed(buf, static_cast<std::size_t>(n));
    if (!vehicle.hasPeer()) continue;  // the bridge's first HEARTBEAT tells where to send
    const auto boot_ms = static_cast<uint32_t>(20 * k);
    auto send = [&](const std::vector<uint8_t>& f) { vehicle.write(f.data(), f.size()); };
    if (k % 50 == 0) {
      mav::Heartbeat hb;
      hb.type = mav::mav_type::kQuadrotor;
      hb.autopilot = mav::mav_autopilot::kPx4;
      hb.base_mode = mav::mav_mode_flag::kCustomModeEnabled | mav::mav_mode_flag::kSafetyArmed;
      hb.custom_mode = 6u << 16;  // OFFBOARD
      send(enc.encode(hb));
    }
    mav::DistanceSensor d;
    d.time_boot_ms = boot_ms; d.min_distance = 5; d.max_distance = 4000; d.current_distance = 150;
    d.orientation = mav::mav_sensor_orientation::kPitch270;
    send(enc.encode(d));
    mav::Attitude a;
    a.time_boot_ms = boot_ms; a.yaw = 0.3f;
    send(enc.encode(a));
    mav::LocalPositionNed p;
    p.time_boot_ms = boot_ms; p.vx = 0.5f; p.z = -1.5f;
    send(enc.encode(p));
    ++odometry_samples;
    if (cpu_at_warm < 0 && t_s >= warm_s) cpu_at_warm = cpuSeconds(child.pid());
    if (t_s >= warm_s + seconds) break;
  }
  const double cpu = cpuSeconds(child.pid()) - cpu_at_warm;
  child.stop(std::chrono::milliseconds(1000));
  std::printf("glint-mavlink at 50 Hz odometry: %.2f %% of one core over %.0f s (%.3f s CPU); %lld telemetry samples "
              "sent, %lld setpoints received (%.1f Hz)\n",
              100.0 * cpu / seconds, seconds, cpu, static_cast<long long>(odometry_samples),
              static_cast<long long>(setpoints), static_cast<double>(setpoints) / (seconds + warm_s));
  return 0;
}

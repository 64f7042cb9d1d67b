#include "uwb/uwb_process.hpp"

#include <fcntl.h>
#include <poll.h>
#include <unistd.h>

#include <glint/uwb_range_t.hpp>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <stdexcept>

#include "runtime/cli_checks.hpp"
#include "sanity/message_checks.hpp"

namespace glint::uwb {

namespace {

int64_t steadyMicros() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

std::string fixed(double v, int digits) {
  char text[48];
  std::snprintf(text, sizeof(text), "%.*f", digits, v);
  return text;
}

}  // namespace

void addUwbOptions(CLI::App& app, UwbSettings& s) {
  using runtime::cli::InRange;
  app.add_option("--device", s.device, "the module: a serial device or pseudo-terminal, or a capture file of its bytes")
      ->required();
  app.add_option("--baud", s.baud, "serial rate (raw 8N1)")->check(CLI::IsMember({9600, 19200, 38400, 57600, 115200,
                                                                                   230400, 460800, 500000, 921600,
                                                                                   1000000, 1500000, 2000000, 3000000}));
  app.add_option("--node-map", s.node_map,
                 "NODE:AIRCRAFT[/TAG],...: the module's node ids as aircraft (and their antennas); default: node id = "
                 "aircraft id, no tags; other nodes are refused");
  app.add_flag("--fast", s.fast, "a capture file as fast as possible (default: at its frames' own pace)");
  app.add_option("--clock", s.clock,
                 "host: map the module's time onto this host's clock (receive time, min-latency window); device: the "
                 "module's time is the bus clock (+ --clock-offset-us), as under a simulator")
      ->check(CLI::IsMember({"host", "device"}));
  app.add_option("--clock-offset-us", s.clock_offset_us, "with --clock device: bus time = module time + this")
      ->check(InRange(-4.1e15, 4.1e15));
  app.add_option("--own-tag", s.own_tag, "this aircraft's antenna id (initiator_tag), -1: none")
      ->check(InRange(-1, sanity::bounds::kTagIdMax));
  app.add_option("--silent-after", s.silent_after_s, "s without a good frame before 'radio lost'")
      ->check(InRange(0.05, 600.0));
}

UwbDriverConfig driverConfig(const UwbSettings& s, int own_id) {
  UwbDriverConfig c;
  c.node_map = parseNodeMap(s.node_map);
  c.own_aircraft_id = own_id;
  c.clock.mode = s.clock == "device" ? sanity::ClockMode::kDevice : sanity::ClockMode::kHost;
  c.clock.device_offset_us = s.clock_offset_us;
  c.silent_after_s = s.silent_after_s;
  return c;
}

UwbProcess::UwbProcess(runtime::Process& process, const UwbSettings& settings)
    : process_(process), settings_(settings), driver_(driverConfig(settings, process.id())) {
  if (process.id() < 0) throw std::invalid_argument("glint-uwb needs --id");
  auto& bus = process.bus();
  if (isCaptureFile(settings.device)) {
    capture_ = std::make_unique<CaptureFile>(settings.device, settings.fast);
    bus.addTimer(std::chrono::milliseconds(1), [this] { onCaptureTick(); });
  } else {
    fd_ = openRawSerial(settings.device, settings.baud);
    bus.addReadable(fd_, [this] { onReadable(); });
  }
  bus.addTimer(std::chrono::milliseconds(100), [this] { onTick(); });
  process.setBeforeHeartbeat([this] { updateStatus(); });
  spdlog::info("LinkTrack on {} ({}), clock {}, node map {}", settings.device,
               capture_ ? (settings.fast ? "capture, fast" : "capture, at its own pace") : std::to_string(settings.baud) + " baud",
               settings.clock, settings.node_map.empty() ? "node id = aircraft id" : settings.node_map);
  if (capture_) onCaptureTick();  // the first frame at once
}

UwbProcess::~UwbProcess() {
  if (fd_ >= 0) ::close(fd_);
  if (idle_write_fd_ >= 0) ::close(idle_write_fd_);
}

void UwbProcess::onReadable() {
  if (device_gone_) return;
  uint8_t buffer[4096];
  for (int k = 0; k < 64; ++k) {  // bounded: the bus is served between bursts
    const ssize_t n = ::read(fd_, buffer, sizeof(buffer));
    if (n < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) break;
      return deviceGone(std::strerror(errno));
    }
    if (n == 0) {
      pollfd p{fd_, POLLIN, 0};
      if (k == 0 && ::poll(&p, 1, 0) > 0 && (p.revents & (POLLHUP | POLLERR))) return deviceGone("hung up");
      break;
    }
    driver_.onBytes(buffer, static_cast<std::size_t>(n), runtime::wallClockMicros());
  }
  publishRanges();
}

void UwbProcess::deviceGone(const std::string& why) {
  // The watched descriptor number stays: a pipe that never becomes readable stands in for the
  // device until it can be opened again (onTick tries once a second).
  ++device_lost_;
  spdlog::error("device {} gone ({}): reopening once a second", settings_.device, why);
  int p[2];
  if (::pipe2(p, O_CLOEXEC | O_NONBLOCK) == 0) {
    ::dup2(p[0], fd_);
    ::close(p[0]);
    idle_write_fd_ = p[1];
  }
  device_gone_ = true;
  driver_.endOfInput(runtime::wallClockMicros());
  publishRanges();
}

void UwbProcess::tryReopen() {
  int fd = -1;
  try {
    fd = openRawSerial(settings_.device, settings_.baud);
  } catch (const std::exception&) {
    return;
  }
  ::dup2(fd, fd_);
  ::close(fd);
  if (idle_write_fd_ >= 0) ::close(idle_write_fd_);
  idle_write_fd_ = -1;
  device_gone_ = false;
  ++reopened_;
  spdlog::info("device {} open again", settings_.device);
}

void UwbProcess::onCaptureTick() {
  if (finished_) return;
  const std::size_t max_frames = settings_.fast ? 64 : 100000;
  capture_->release(steadyMicros(), max_frames, [this](const linktrack::LinkTrackFrame& frame) {
    driver_.onFrame(frame, runtime::wallClockMicros());
  });
  publishRanges();
  if (capture_->finished()) {
    finished_ = true;
    spdlog::info("end of {}: {} frames, {} ranges published", settings_.device, driver_.counts().frames, published_);
    process_.bus().requestStop();
  }
}

void UwbProcess::onTick() {
  const int64_t now = runtime::wallClockMicros();
  const RadioState before = driver_.radioState();
  const RadioState state = driver_.tick(now);
  if (state == RadioState::kLost && before != RadioState::kLost)
    spdlog::warn("radio lost: no LinkTrack frame for {} s", settings_.silent_after_s);
  else if (state == RadioState::kOk && before == RadioState::kLost)
    spdlog::info("radio back");
  if (device_gone_ && now >= next_reopen_us_) {
    next_reopen_us_ = now + 1'000'000;
    tryReopen();
  }
}

void UwbProcess::publishRanges() {
  for (const UwbRange& r : driver_.takeRanges()) {
    glint::uwb_range_t msg;
    msg.utime = r.utime;
    msg.sender_id = process_.id();
    msg.initiator_id = process_.id();
    msg.responder_id = r.responder_id;
    msg.range_m = r.range_m;
    msg.initiator_tag = settings_.own_tag;
    msg.responder_tag = r.responder_tag;
    if (const char* why = sanity::check(msg); *why) {
      ++publish_refused_;
      process_.bus().reject(range_channel_, why);
      continue;
    }
    process_.bus().publish(range_channel_, msg);
    ++published_;
  }
}

void UwbProcess::updateStatus() {
  const auto& p = capture_ ? capture_->counts() : driver_.parserCounts();
  const auto& c = driver_.counts();
  const RadioState radio = finished_ ? driver_.radioState() : driver_.tick(runtime::wallClockMicros());
  std::ostringstream d;
  d << "radio=" << radioStateName(radio) << " frames=" << p.frames << " nf2=" << p.node_frame2 << " nf3=" << p.node_frame3
    << " ranges=" << published_ << " checksum_failures=" << p.checksum_failures << " length_errors=" << p.length_errors
    << " cut_short=" << p.cut_short << " resyncs=" << p.resyncs << " bytes_skipped=" << p.bytes_skipped
    << " other_types=" << p.other_types << " refused=" << (c.refused + publish_refused_)
    << " out_of_bounds=" << (c.out_of_bounds + publish_refused_) << " unmapped=" << c.unmapped << " stale=" << c.stale
    << " clock=" << settings_.clock << " clock_resets=" << driver_.clock().resets();
  if (settings_.clock == "host") d << " clock_offset_us=" << driver_.clock().offsetUs();
  if (device_lost_ > 0) d << " device_lost=" << device_lost_ << " reopened=" << reopened_;
  if (capture_) d << " capture=" << (finished_ ? "done" : "playing");
  // Per node: ranges/hz/mean rx dBm/NLOS share (rx - fp > 6 dB), then refused and mean rx - fp.
  for (const auto& [id, n] : driver_.report(runtime::wallClockMicros())) {
    if (!n.mapped && n.ranges == 0) continue;  // an unmapped node: counted in unmapped=
    d << " n" << id << "=" << n.ranges << "/" << fixed(n.ranges_per_s, 1) << "/" << fixed(n.meanRxDbm(), 1) << "/"
      << fixed(n.nlosShare(), 2) << " n" << id << "_refused=" << n.refused << " n" << id
      << "_rx_fp_db=" << fixed(n.meanGapDb(), 1);
  }
  if (radio == RadioState::kLost) d << " | radio lost";
  if (device_gone_) d << " | device gone";
  process_.setDetail(d.str());
  process_.setDegraded(!finished_ && (radio != RadioState::kOk || device_gone_));
}

}  // namespace glint::uwb

#include "importers/mavlink_log.hpp"

#include <glint/odometry_t.hpp>

#include <fstream>
#include <memory>
#include <optional>
#include <stdexcept>

#include "autopilot/bridge.hpp"
#include "autopilot/bridge_messages.hpp"
#include "runtime/log_file.hpp"
#include "sanity/bounds.hpp"
#include "sanity/message_checks.hpp"

namespace glint::importers {

namespace {

constexpr int64_t kTlogMinUs = 946'684'800'000'000;  // 2000-01-01: a tlog stamp is Unix µs
constexpr std::size_t kChunk = 1 << 16;

// One autopilot's bridge, fed on the capture's clock.
struct Aircraft {
  int id = 0;
  std::unique_ptr<autopilot::AutopilotBridge> bridge;
  std::optional<int64_t> device_now_us;  // raw captures: the autopilot's latest own time
  std::vector<std::vector<uint8_t>> pending;  // raw: frames before its first time
};

std::optional<int64_t> deviceTimeUs(const mavlink::Frame& f) {
  switch (f.msgid) {
    case mavlink::Attitude::kId: return int64_t{f.as<mavlink::Attitude>().time_boot_ms} * 1000;
    case mavlink::LocalPositionNed::kId: return int64_t{f.as<mavlink::LocalPositionNed>().time_boot_ms} * 1000;
    case mavlink::DistanceSensor::kId: return int64_t{f.as<mavlink::DistanceSensor>().time_boot_ms} * 1000;
    case mavlink::Odometry::kId: {
      const uint64_t t = f.as<mavlink::Odometry>().time_usec;
      if (t > static_cast<uint64_t>(sanity::bounds::kUtimeMaxUs)) return std::nullopt;
      return static_cast<int64_t>(t);
    }
    default: return std::nullopt;
  }
}

class Importer {
 public:
  Importer(const MavlinkImportOptions& options, const std::string& out_log)
      : options_(options), writer_(out_log), parser_([this](const mavlink::Frame& f) { onFrame(f); }) {}

  void feedRecord(int64_t stamp_us, const uint8_t* data, std::size_t length) {
    now_us_ = stamp_us;
    parser_.feed(data, length);
    parser_.flush();  // a record is one packet: nothing carries over to the next
  }
  void feedRaw(const uint8_t* data, std::size_t length) { parser_.feed(data, length); }
  void finish() {
    parser_.flush();
    for (auto& [sysid, a] : aircraft_) {
      if (!a.pending.empty()) report_.notes.push_back("system " + std::to_string(sysid) + ": no timed telemetry");
      if (!a.bridge->autopilotHeard())
        report_.notes.push_back("system " + std::to_string(sysid) + ": no autopilot HEARTBEAT (not an aircraft)");
      report_.telemetry[a.id] = a.bridge->telemetryCounts();
      report_.autopilot_lost[a.id] = a.bridge->counts().autopilot_lost;
    }
    report_.parser = parser_.counts();
  }
  MavlinkImportReport& report() { return report_; }

 private:
  Aircraft& aircraftFor(uint8_t sysid) {
    auto it = aircraft_.find(sysid);
    if (it != aircraft_.end()) return it->second;
    Aircraft a;
    const auto mapped = options_.aircraft.find(sysid);
    a.id = mapped != options_.aircraft.end() ? mapped->second : static_cast<int>(sysid) - 1;
    autopilot::BridgeConfig c;
    c.target_sysid = sysid;
    c.request_mode = false;
    c.telemetry.clock.mode =
        options_.format == MavlinkCapture::kTlog ? autopilot::ClockMode::kHost : autopilot::ClockMode::kDevice;
    a.bridge = std::make_unique<autopilot::AutopilotBridge>(c);
    return aircraft_.emplace(sysid, std::move(a)).first->second;
  }

  void onFrame(const mavlink::Frame& f) {
    if (const auto* info = mavlink::findMessage(f.msgid)) ++report_.messages[info->name];
    if (f.sysid == 0) return;
    Aircraft& a = aircraftFor(f.sysid);
    if (a.id < 0 || a.id > sanity::bounds::kAgentIdMax) return;  // a ground station (sysid 0 or 255 unmapped)
    if (options_.format == MavlinkCapture::kTlog) return deliver(a, f.raw, f.raw_length, now_us_);
    // A raw capture's only clock is the autopilot's own: frames before its first time wait for it.
    if (const auto t = deviceTimeUs(f); t && (!a.device_now_us || *t > *a.device_now_us)) a.device_now_us = *t;
    if (!a.device_now_us) {
      if (a.pending.size() < 4096) a.pending.emplace_back(f.raw, f.raw + f.raw_length);
      return;
    }
    for (const auto& p : a.pending) deliver(a, p.data(), p.size(), *a.device_now_us);
    a.pending.clear();
    deliver(a, f.raw, f.raw_length, *a.device_now_us);
  }

  void deliver(Aircraft& a, const uint8_t* bytes, std::size_t length, int64_t now_us) {
    a.bridge->tick(now_us);  // the live bridge's timers: HEARTBEAT silence means no odometry
    a.bridge->onBytes(bytes, length, now_us, now_us);
    a.bridge->takeFrames();  // what the bridge would have sent goes nowhere
    for (const auto& s : a.bridge->takeOdometry()) {
      const glint::odometry_t msg = autopilot::toMessage(s, a.id);
      if (*sanity::check(msg)) continue;
      std::vector<uint8_t> buf(static_cast<std::size_t>(msg.getEncodedSize()));
      msg.encode(buf.data(), 0, static_cast<int>(buf.size()));
      writer_.write(msg.utime, "ODOM_" + std::to_string(a.id), buf.data(), static_cast<uint32_t>(buf.size()));
      ++report_.odometry[a.id];
    }
  }

  MavlinkImportOptions options_;
  runtime::LogWriter writer_;
  mavlink::Parser parser_;
  std::map<uint8_t, Aircraft> aircraft_;
  int64_t now_us_ = 0;
  MavlinkImportReport report_;
};

// The tlog's records: [u64 BE µs][one frame]; bytes that are not a record are skipped.
void readTlog(std::ifstream& in, Importer& importer) {
  std::vector<uint8_t> buf;
  std::size_t at = 0;
  bool eof = false;
  auto& report = importer.report();
  while (true) {
    if (!eof && buf.size() - at < 8 + mavlink::kMaxFrameLength) {
      buf.erase(buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(at));
      at = 0;
      const std::size_t old = buf.size();
      buf.resize(old + kChunk);
      in.read(reinterpret_cast<char*>(buf.data() + old), kChunk);
      buf.resize(old + static_cast<std::size_t>(in.gcount()));
      eof = in.gcount() == 0;
    }
    const std::size_t left = buf.size() - at;
    if (left < 8 + 3) break;
    const uint8_t* r = buf.data() + at;
    uint64_t stamp = 0;
    for (int k = 0; k < 8; ++k) stamp = (stamp << 8) | r[k];
    const uint8_t magic = r[8];
    const bool plausible = static_cast<int64_t>(stamp) >= kTlogMinUs && stamp <= uint64_t(sanity::bounds::kUtimeMaxUs) &&
                           (magic == mavlink::kMagicV2 || magic == mavlink::kMagicV1);
    std::size_t frame_length = 0;
    if (plausible) {
      frame_length = magic == mavlink::kMagicV1 ? mavlink::kHeaderLengthV1 + r[9] + 2
                                                : mavlink::kHeaderLengthV2 + r[9] + 2 +
                                                      ((r[10] & mavlink::kIncompatSigned) ? mavlink::kSignatureLength : 0);
    }
    if (!plausible || left < 8 + frame_length) {
      if (plausible && eof) {  // a last record cut short
        ++report.records_corrupt;
        break;
      }
      if (!plausible) {
        ++report.records_corrupt;
        ++at;
        continue;
      }
      continue;  // read more
    }
    ++report.records;
    importer.feedRecord(static_cast<int64_t>(stamp), r + 8, frame_length);
    at += 8 + frame_length;
  }
}

}  // namespace

std::map<int, int> parseAircraftMap(const std::string& text) {
  std::map<int, int> out;
  std::size_t begin = 0;
  while (begin < text.size()) {
    std::size_t end = text.find(',', begin);
    if (end == std::string::npos) end = text.size();
    const std::string item = text.substr(begin, end - begin);
    const auto colon = item.find(':');
    auto number = [&](const std::string& s, int lo, int hi) {
      if (s.empty() || s.size() > 4 || s.find_first_not_of("0123456789") != std::string::npos)
        throw std::invalid_argument("--aircraft: '" + item + "' is not SYSID:ID");
      const int v = std::stoi(s);
      if (v < lo || v > hi) throw std::invalid_argument("--aircraft: '" + item + "' is out of range");
      return v;
    };
    if (colon == std::string::npos) throw std::invalid_argument("--aircraft: '" + item + "' is not SYSID:ID");
    const int sysid = number(item.substr(0, colon), 1, 255);
    const int id = number(item.substr(colon + 1), 0, sanity::bounds::kAgentIdMax);
    if (!out.emplace(sysid, id).second) throw std::invalid_argument("--aircraft: system " + item + " given twice");
    begin = end + 1;
  }
  return out;
}

MavlinkImportReport importMavlinkLog(const std::string& path, const MavlinkImportOptions& options,
                                     const std::string& out_log) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path);
  Importer importer(options, out_log);
  if (options.format == MavlinkCapture::kTlog) {
    readTlog(in, importer);
  } else {
    std::vector<uint8_t> buf(kChunk);
    while (in.read(reinterpret_cast<char*>(buf.data()), kChunk) || in.gcount() > 0)
      importer.feedRaw(buf.data(), static_cast<std::size_t>(in.gcount()));
  }
  importer.finish();
  return importer.report();
}

}  // namespace glint::importers

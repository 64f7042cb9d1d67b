#include "uwb/uwb_driver.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "sanity/bounds.hpp"

namespace glint::uwb {

namespace {

int parseId(const std::string& text, int lo, int hi, const std::string& what, const std::string& item) {
  std::size_t used = 0;
  long value = -1;
  try {
    if (text.empty() || text.size() > 6 || text.find_first_not_of("0123456789") != std::string::npos)
      throw std::invalid_argument(text);
    value = std::stol(text, &used);
  } catch (const std::exception&) {
    throw std::invalid_argument("--node-map: " + item + ": " + what + " '" + text + "' is not a number");
  }
  if (value < lo || value > hi)
    throw std::invalid_argument("--node-map: " + item + ": " + what + " " + text + " not in " + std::to_string(lo) +
                                ".." + std::to_string(hi));
  return static_cast<int>(value);
}

}  // namespace

NodeMap parseNodeMap(const std::string& text) {
  NodeMap map;
  if (!text.empty() && text.back() == ',')
    throw std::invalid_argument("--node-map: a trailing ',' (expected NODE:AIRCRAFT[/TAG],...)");
  std::istringstream items(text);
  for (std::string item; std::getline(items, item, ',');) {
    if (item.empty()) throw std::invalid_argument("--node-map: an empty entry (expected NODE:AIRCRAFT[/TAG],...)");
    const auto colon = item.find(':');
    if (colon == std::string::npos) throw std::invalid_argument("--node-map: " + item + ": expected NODE:AIRCRAFT[/TAG]");
    const int node = parseId(item.substr(0, colon), 0, 255, "node", item);
    std::string rest = item.substr(colon + 1);
    NodeTarget t;
    if (const auto slash = rest.find('/'); slash != std::string::npos) {
      t.tag = parseId(rest.substr(slash + 1), 0, sanity::bounds::kTagIdMax, "tag", item);
      rest.resize(slash);
    }
    t.aircraft_id = parseId(rest, 0, sanity::bounds::kAgentIdMax, "aircraft", item);
    if (!map.emplace(node, t).second) throw std::invalid_argument("--node-map: node " + std::to_string(node) + " given twice");
  }
  return map;
}

const char* radioStateName(RadioState state) {
  switch (state) {
    case RadioState::kWaiting: return "waiting";
    case RadioState::kOk: return "ok";
    case RadioState::kLost: return "lost";
  }
  return "?";
}

UwbDriver::UwbDriver(UwbDriverConfig config)
    : config_(std::move(config)),
      parser_([this](const linktrack::LinkTrackFrame& frame) { onFrame(frame, receive_us_); }),
      clock_(config_.clock) {
  if (!(config_.silent_after_s > 0) || !std::isfinite(config_.silent_after_s))
    throw std::invalid_argument("--silent-after must be positive");
}

void UwbDriver::onBytes(const uint8_t* data, std::size_t length, int64_t receive_us) {
  receive_us_ = receive_us;
  parser_.feed(data, length);
}

void UwbDriver::endOfInput(int64_t receive_us) {
  receive_us_ = receive_us;
  parser_.flush();
}

bool UwbDriver::target(int node_id, NodeTarget* out) const {
  if (config_.node_map.empty()) {
    *out = NodeTarget{node_id, -1};
  } else {
    const auto it = config_.node_map.find(node_id);
    if (it == config_.node_map.end()) return false;
    *out = it->second;
  }
  return out->aircraft_id != config_.own_aircraft_id;
}

void UwbDriver::onFrame(const linktrack::LinkTrackFrame& frame, int64_t receive_us) {
  ++counts_.frames;
  heard_ = true;
  last_frame_us_ = receive_us;
  radio_ = RadioState::kOk;
  const int64_t device_us = static_cast<int64_t>(unwrap_.unwrap(frame.system_time_ms)) * 1000;
  const auto utime = clock_.map(device_us, receive_us);
  if (!utime) ++counts_.stale_frames;
  for (const auto& node : frame.nodes) {
    NodeStats& stats = nodes_[node.id];
    NodeTarget t;
    const bool mapped = target(node.id, &t);
    stats.mapped = mapped;
    const char* refusal = nullptr;
    if (!mapped) {
      ++counts_.unmapped;
      refusal = "unmapped";
    } else if (!utime) {
      ++counts_.stale;
      refusal = "stale";
    } else if (!linktrack::distanceWithinBounds(node.distance_m) || !sanity::utimeHolds(*utime)) {
      ++counts_.out_of_bounds;
      refusal = "bounds";
    }
    if (refusal) {
      ++counts_.refused;
      ++stats.refused;
      continue;
    }
    ++counts_.ranges;
    ++stats.ranges;
    const double gap = node.rx_rssi_dbm - node.fp_rssi_dbm;
    stats.rx_sum_dbm += node.rx_rssi_dbm;
    stats.gap_sum_db += gap;
    if (gap > config_.nlos_gap_db) ++stats.nlos;
    ranges_.push_back(UwbRange{*utime, t.aircraft_id, t.tag, node.distance_m, node.fp_rssi_dbm, node.rx_rssi_dbm, node.id});
  }
}

RadioState UwbDriver::tick(int64_t now_us) {
  if (!ticked_) {
    ticked_ = true;
    first_tick_us_ = now_us;
  }
  const auto silent_us = sanity::secondsToUs(config_.silent_after_s);
  const int64_t since = heard_ ? last_frame_us_ : first_tick_us_;
  if (now_us - since > silent_us && radio_ != RadioState::kLost) {
    radio_ = RadioState::kLost;
    ++counts_.radio_lost;
  }
  return radio_;
}

std::vector<UwbRange> UwbDriver::takeRanges() {
  std::vector<UwbRange> out;
  out.swap(ranges_);
  return out;
}

const std::map<int, NodeStats>& UwbDriver::report(int64_t now_us) {
  const double dt_s = reported_ ? 1e-6 * static_cast<double>(now_us - last_report_us_) : 0.0;
  for (auto& [id, stats] : nodes_) {
    int64_t& before = ranges_at_report_[id];
    stats.ranges_per_s = dt_s > 0 ? static_cast<double>(stats.ranges - before) / dt_s : 0.0;
    before = stats.ranges;
  }
  reported_ = true;
  last_report_us_ = now_us;
  return nodes_;
}

}  // namespace glint::uwb

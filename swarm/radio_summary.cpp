#include "swarm/radio_summary.hpp"

#include <algorithm>
#include <cstdlib>

#include "swarm/bridge_summary.hpp"  // detailPairs

namespace glint::swarm {

namespace {

// "12" -> 12; anything else (a hostile or foreign channel suffix) -> -1.
int aircraftIdOf(const std::string& digits) {
  if (digits.empty() || digits.size() > 4) return -1;
  for (char c : digits)
    if (c < '0' || c > '9') return -1;
  return std::atoi(digits.c_str());
}

int64_t numberOf(const std::string& text) {
  char* end = nullptr;
  const long long v = std::strtoll(text.c_str(), &end, 10);
  return end == text.c_str() || v < 0 ? 0 : v;
}

}  // namespace

void RadioSummary::addStatus(const std::string& channel, const glint::status_t& status) {
  static const std::string kDriver = "STATUS_UWB_";
  if (channel.rfind(kDriver, 0) == 0) {
    const int id = aircraftIdOf(channel.substr(kDriver.size()));
    if (id >= 0) drivers_[id] = detailPairs(status.detail);
    return;
  }
  if (channel != "STATUS_SIM_ALL") return;
  for (const auto& [key, value] : detailPairs(status.detail)) {
    if (key.rfind("uwb", 0) != 0) continue;
    const int id = aircraftIdOf(key.substr(3));
    if (id < 0) continue;
    Module& m = modules_[id];
    m.heard = true;
    // frames:F,written:W,dropped:D
    std::size_t start = 0;
    while (start < value.size()) {
      const std::size_t comma = value.find(',', start);
      const std::string field = value.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
      const std::size_t colon = field.find(':');
      if (colon != std::string::npos) {
        const std::string name = field.substr(0, colon);
        const int64_t n = numberOf(field.substr(colon + 1));
        if (name == "frames") m.frames = n;
        else if (name == "written") m.written = n;
        else if (name == "dropped") m.dropped = n;
      }
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
  }
}

void RadioSummary::addRange(const glint::uwb_range_t& range) {
  if (range.sender_id >= 0) ++ranges_[range.sender_id];
}

nlohmann::json RadioSummary::json() const {
  nlohmann::json per = nlohmann::json::object();
  int64_t checksum = 0, module_frames = 0, published = 0, in_log = 0, lost = 0, not_recorded = 0;
  bool every = !drivers_.empty();
  for (const auto& [id, pairs] : drivers_) {
    nlohmann::json j;
    auto number = [&](const char* key) -> int64_t {
      const auto it = pairs.find(key);
      return it == pairs.end() ? 0 : numberOf(it->second);
    };
    for (const char* key : {"frames", "ranges", "checksum_failures", "length_errors", "cut_short", "resyncs",
                            "bytes_skipped", "other_types", "refused", "out_of_bounds", "unmapped", "stale"})
      j[key] = number(key);
    j["radio"] = pairs.count("radio") ? pairs.at("radio") : "";
    const auto r = ranges_.find(id);
    const int64_t ranges_in_log = r == ranges_.end() ? 0 : r->second;
    const int64_t ranges_published = number("ranges");
    j["ranges_in_log"] = ranges_in_log;
    in_log += ranges_in_log;
    published += ranges_published;
    not_recorded += std::max<int64_t>(0, ranges_published - ranges_in_log);
    checksum += number("checksum_failures");
    const auto m = modules_.find(id);
    if (m != modules_.end() && m->second.heard) {
      j["module_frames"] = m->second.frames;
      j["module_written"] = m->second.written;
      j["module_dropped"] = m->second.dropped;
      module_frames += m->second.frames;
      const int64_t missing = m->second.frames - ranges_published;
      lost += std::max<int64_t>(0, missing);
      if (missing != 0) every = false;
    } else {
      every = false;  // no module counts: a real radio, nothing to compare with
    }
    per[std::to_string(id)] = j;
  }
  nlohmann::json out;
  out["radios"] = per;
  out["count"] = drivers_.size();
  out["checksum_failures"] = checksum;
  out["module_frames"] = module_frames;
  out["exchanges"] = module_frames / 2;
  out["ranges_published"] = published;
  out["lost"] = lost;
  out["every_range_reached"] = every;
  out["ranges_in_log"] = in_log;
  out["not_recorded"] = not_recorded;
  return out;
}

}  // namespace glint::swarm

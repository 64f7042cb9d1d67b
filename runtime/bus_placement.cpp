#include "runtime/bus_placement.hpp"

#include <cctype>
#include <sstream>
#include <stdexcept>

namespace glint::runtime {

const char* toString(BusPlace place) {
  switch (place) {
    case BusPlace::kSwarm: return "swarm";
    case BusPlace::kOnboard: return "onboard";
    case BusPlace::kSim: return "sim";
    case BusPlace::kLink: return "link";
    case BusPlace::kTelemetry: return "telemetry";
    case BusPlace::kCommand: return "command";
  }
  return "swarm";
}

BusPlace parseBusPlace(const std::string& text) {
  if (text == "swarm") return BusPlace::kSwarm;
  if (text == "onboard") return BusPlace::kOnboard;
  if (text == "sim") return BusPlace::kSim;
  if (text == "link") return BusPlace::kLink;
  if (text == "telemetry") return BusPlace::kTelemetry;
  if (text == "command") return BusPlace::kCommand;
  throw std::invalid_argument("unknown bus '" + text + "' (swarm, onboard, sim, link, telemetry or command)");
}

BusPlacement::BusPlacement() {
  for (const char* base : {"ODOM", "CMD_VEL", "BLOBS", "CAMERA", "REL_POSE", "UWB_RANGE"}) table_[base] = BusPlace::kOnboard;
  table_["TRUTH"] = BusPlace::kSim;
  table_["STATUS"] = BusPlace::kTelemetry;  // STATUS_<PROCESS>_<id>: a family, not one base
  table_["POSE_SUMMARY"] = BusPlace::kTelemetry;
  table_["FORMATION"] = BusPlace::kCommand;
}

std::string channelBase(const std::string& channel) {
  const std::size_t underscore = channel.rfind('_');
  if (underscore == std::string::npos || underscore + 1 == channel.size()) return channel;
  for (std::size_t k = underscore + 1; k < channel.size(); ++k)
    if (!std::isdigit(static_cast<unsigned char>(channel[k]))) return channel;
  return channel.substr(0, underscore);
}

int channelId(const std::string& channel) {
  const std::string base = channelBase(channel);
  if (base.size() == channel.size() || channel.size() - base.size() > 5) return -1;
  return std::stoi(channel.substr(base.size() + 1));
}

std::string literalHead(const std::string& channel_regex) {
  return channel_regex.substr(0, channel_regex.find_first_of(".[]()*+?{}|^$\\"));
}

const std::string* BusPlacement::entryFor(const std::string& base) const {
  const std::string* best = nullptr;
  for (const auto& [entry, place] : table_)
    if (base == entry || (base.size() > entry.size() && base.compare(0, entry.size(), entry) == 0 && base[entry.size()] == '_'))
      if (best == nullptr || entry.size() > best->size()) best = &entry;
  return best;
}

BusPlace BusPlacement::placeOfBase(const std::string& base) const {
  const std::string* entry = entryFor(base);
  return entry == nullptr ? BusPlace::kSwarm : table_.at(*entry);
}

BusPlace BusPlacement::placeOf(const std::string& channel) const { return placeOfBase(channelBase(channel)); }

std::vector<BusPlace> BusPlacement::placesFor(const std::string& channel_regex) const {
  const std::string head = literalHead(channel_regex);
  const bool whole = head.size() == channel_regex.size();
  if (whole) return {placeOf(head)};
  // "CMD_VEL_[0-9]+": the head ends at the id's underscore and names the base (or extends an
  // entry: "STATUS_ESTIMATOR_[0-9]+" is STATUS's).
  if (!head.empty() && head.back() == '_') {
    const std::string base = head.substr(0, head.size() - 1);
    if (entryFor(base) != nullptr) return {placeOfBase(base)};
  }
  // Could the regex match a table entry's channels? Then it must listen wherever those live.
  std::vector<BusPlace> places{BusPlace::kSwarm};
  for (const auto& [base, place] : table_) {
    if (base.rfind(head, 0) != 0 && (base + "_").rfind(head, 0) != 0) continue;
    bool seen = false;
    for (const BusPlace p : places) seen = seen || p == place;
    if (!seen) places.push_back(place);
  }
  return places;
}

BusPlacement BusPlacement::parse(const std::string& overrides) {
  BusPlacement placement;
  std::stringstream items(overrides);
  for (std::string item; std::getline(items, item, ',');) {
    const std::size_t eq = item.find('=');
    if (eq == std::string::npos || eq == 0)
      throw std::invalid_argument("bus placement item '" + item + "' is not BASE=swarm|onboard|sim|link|telemetry|command");
    const std::string base = item.substr(0, eq);
    for (const char c : base)
      if (!(std::isupper(static_cast<unsigned char>(c)) || std::isdigit(static_cast<unsigned char>(c)) || c == '_'))
        throw std::invalid_argument("bus placement item '" + item + "': a channel base is A-Z, 0-9 and _");
    placement.set(base, parseBusPlace(item.substr(eq + 1)));
  }
  return placement;
}

std::string BusPlacement::overrides() const {
  const BusPlacement defaults;
  std::string out;
  for (const auto& [base, place] : table_) {
    if (defaults.table_.count(base) && defaults.table_.at(base) == place) continue;
    if (!defaults.table_.count(base) && place == BusPlace::kSwarm) continue;
    out += (out.empty() ? "" : ",") + base + "=" + toString(place);
  }
  return out;
}

}  // namespace glint::runtime

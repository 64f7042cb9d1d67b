#include "swarm/kill_schedule.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "swarm/process_names.hpp"

namespace glint::swarm {

namespace {

[[noreturn]] void fail(const std::string& source, const YAML::Node& node, const std::string& what) {
  std::ostringstream os;
  os << source;
  if (node.IsDefined() && node.Mark().line >= 0) os << ":" << node.Mark().line + 1;
  os << ": kills: " << what;
  throw std::runtime_error(os.str());
}

const std::map<std::string, int>& signalsByName() {
  static const std::map<std::string, int> names{
      {"KILL", SIGKILL}, {"TERM", SIGTERM}, {"INT", SIGINT}, {"SEGV", SIGSEGV}, {"ABRT", SIGABRT}, {"STOP", SIGSTOP}};
  return names;
}

std::set<std::string> killableNames(const std::vector<int>& aircraft_ids, bool with_bridges, bool with_uwb) {
  std::set<std::string> names;
  for (const int id : aircraft_ids)
    for (const auto& kind : aircraftProcessKinds(with_bridges, with_uwb)) names.insert(processName(kind, id));
  return names;
}

ScheduledKill readKill(const std::string& source, const YAML::Node& e, const std::set<std::string>& names,
                       double duration_s) {
  if (!e.IsMap()) fail(source, e, "each entry must be a mapping {at_s, process, signal}");
  for (const auto& kv : e) {
    const std::string key = kv.first.as<std::string>();
    if (key != "at_s" && key != "process" && key != "signal") fail(source, kv.first, "unknown key '" + key + "'");
  }
  ScheduledKill k;
  const YAML::Node at = e["at_s"], process = e["process"], signal = e["signal"];
  if (!at || !at.IsScalar()) fail(source, e, "at_s (a number of seconds) is required");
  try {
    k.at_s = at.as<double>();
  } catch (const YAML::Exception&) {
    fail(source, at, "at_s: expected a number, got '" + at.Scalar() + "'");
  }
  if (!std::isfinite(k.at_s) || k.at_s <= 0 || k.at_s > duration_s)
    fail(source, at, "at_s: " + at.Scalar() + " is not in (0, " + std::to_string(duration_s) + "] s");
  if (!process || !process.IsScalar()) fail(source, e, "process (e.g. glint-estimator-2) is required");
  k.process = process.Scalar();
  if (!names.count(k.process))
    fail(source, process, "process '" + k.process + "' is not one of this swarm's (glint-agent-N, glint-estimator-N, "
                                                   "glint-controller-N, with an autopilot glint-mavlink-N, with emulated radios glint-uwb-N, "
                                                   "for its aircraft N)");
  if (signal) {
    if (!signal.IsScalar()) fail(source, signal, "signal: expected a name (KILL, TERM, INT, SEGV, ABRT, STOP)");
    std::string name = signal.Scalar();
    if (name.rfind("SIG", 0) == 0) name = name.substr(3);
    const auto it = signalsByName().find(name);
    if (it == signalsByName().end()) fail(source, signal, "signal '" + signal.Scalar() + "' is not KILL, TERM, INT, SEGV, ABRT or STOP");
    k.signal = it->second;
    k.signal_name = it->first;
  }
  return k;
}

}  // namespace

std::vector<ScheduledKill> parseKills(const std::string& yaml_text, const std::string& source,
                                      const std::vector<int>& aircraft_ids, double duration_s, bool with_bridges, bool with_uwb) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(source + ": " + e.what());
  }
  std::vector<ScheduledKill> kills;
  if (!root.IsMap() || !root["kills"] || root["kills"].IsNull()) return kills;
  const YAML::Node list = root["kills"];
  if (!list.IsSequence()) fail(source, list, "expected a list of {at_s, process, signal}");
  if (list.size() > static_cast<size_t>(kMaxKills)) fail(source, list, "more than " + std::to_string(kMaxKills) + " entries");
  const std::set<std::string> names = killableNames(aircraft_ids, with_bridges, with_uwb);
  for (const auto& e : list) kills.push_back(readKill(source, e, names, duration_s));
  std::stable_sort(kills.begin(), kills.end(), [](const ScheduledKill& a, const ScheduledKill& b) { return a.at_s < b.at_s; });
  return kills;
}

std::vector<ScheduledKill> loadKills(const std::string& path, const std::vector<int>& aircraft_ids, double duration_s,
                                     bool with_bridges, bool with_uwb) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open scenario file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parseKills(ss.str(), path, aircraft_ids, duration_s, with_bridges, with_uwb);
}

}  // namespace glint::swarm

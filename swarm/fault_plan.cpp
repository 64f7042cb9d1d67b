#include "swarm/fault_plan.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "geometry/rotation.hpp"  // splitmix64
#include "sim/scenario.hpp"
#include "swarm/process_names.hpp"

namespace glint::swarm {

namespace {

struct Reader {
  std::string source;

  [[noreturn]] void fail(const std::string& field, const std::string& what, const YAML::Node& node = YAML::Node()) const {
    std::ostringstream os;
    os << source;
    if (node.IsDefined() && node.Mark().line >= 0) os << ":" << node.Mark().line + 1;
    os << ": " << field << ": " << what;
    throw sim::ScenarioError(os.str());
  }
  double number(const YAML::Node& n, const std::string& field, double lo, double hi) const {
    if (!n.IsScalar()) fail(field, "expected a number", n);
    double v = 0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(field, "expected a number, got '" + n.Scalar() + "'", n);
    }
    if (!std::isfinite(v) || v < lo || v > hi) {
      std::ostringstream os;
      os << "expected a finite number in [" << lo << ", " << hi << "], got '" << n.Scalar() << "'";
      fail(field, os.str(), n);
    }
    return v;
  }
  std::vector<runtime::TimeWindow> windows(const YAML::Node& n, const std::string& field) const {
    if (!n.IsSequence()) fail(field, "expected a list of [from_s, to_s]", n);
    std::vector<runtime::TimeWindow> out;
    for (std::size_t k = 0; k < n.size(); ++k) {
      const std::string f = field + "[" + std::to_string(k) + "]";
      if (!n[k].IsSequence() || n[k].size() != 2) fail(f, "expected [from_s, to_s]", n[k]);
      const double a = number(n[k][0], f, 0, runtime::kMaxWindowS), b = number(n[k][1], f, 0, runtime::kMaxWindowS);
      if (b <= a) fail(f, "to_s must be after from_s", n[k]);
      out.push_back({a, b});
    }
    return out;
  }
};

FaultRule parseRule(const Reader& r, const YAML::Node& n, const std::string& f) {
  if (!n.IsMap()) r.fail(f, "expected a mapping", n);
  FaultRule rule;
  const double p = runtime::kMaxFaultProbability;
  for (const auto& kv : n) {
    const std::string key = kv.first.as<std::string>(), fk = f + "." + key;
    const YAML::Node& v = kv.second;
    if (key == "processes") {
      if (v.IsScalar() && v.Scalar() == "all") continue;
      if (!v.IsSequence()) r.fail(fk, "expected all or a list of sim, agent, estimator, controller, mavlink", v);
      for (const auto& k : v) {
        const std::string kind = k.IsScalar() ? k.Scalar() : "";
        if (processKinds().count(kind) == 0) r.fail(fk, "unknown process kind '" + kind + "'", k);
        rule.processes.insert(kind);
      }
    } else if (key == "aircraft") {
      if (v.IsScalar() && v.Scalar() == "all") continue;
      if (!v.IsSequence()) r.fail(fk, "expected all or a list of aircraft ids", v);
      rule.aircraft.emplace();
      for (const auto& k : v) rule.aircraft->insert(static_cast<int>(r.number(k, fk, 0, sim::kMaxAgents - 1)));
    } else if (key == "loss") {
      rule.loss = r.number(v, fk, 0, p);
    } else if (key == "burst_loss") {
      rule.burst_loss = r.number(v, fk, 0, p);
    } else if (key == "burst_length") {
      rule.burst_length = r.number(v, fk, 1, 1e4);
    } else if (key == "delay_ms") {
      rule.delay_ms = r.number(v, fk, 0, runtime::kMaxFaultDelayMs);
    } else if (key == "jitter_ms") {
      rule.jitter_ms = r.number(v, fk, 0, runtime::kMaxFaultDelayMs);
    } else if (key == "duplicate") {
      rule.duplicate = r.number(v, fk, 0, p);
    } else if (key == "reorder") {
      rule.reorder = r.number(v, fk, 0, p);
    } else if (key == "clock_offset_ms") {
      rule.clock_offset_ms = r.number(v, fk, -runtime::kMaxClockOffsetMs, runtime::kMaxClockOffsetMs);
    } else if (key == "clock_drift_ppm") {
      rule.clock_drift_ppm = r.number(v, fk, -runtime::kMaxClockDriftPpm, runtime::kMaxClockDriftPpm);
    } else if (key == "partition_s") {
      rule.partition = r.windows(v, fk);
    } else if (key == "mute_s") {
      rule.mute = r.windows(v, fk);
    } else {
      r.fail(fk, "unknown key", kv.first);
    }
  }
  return rule;
}


uint64_t fnv1a(const std::string& s) {
  uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : s) h = (h ^ c) * 0x100000001b3ull;
  return h;
}

}  // namespace

FaultPlan parseFaultPlan(const std::string& yaml_text, const std::string& source_name) {
  const Reader r{source_name};
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw sim::ScenarioError(source_name + ": not valid YAML: " + e.what());
  }
  FaultPlan plan;
  if (!root.IsMap()) return plan;  // the scenario parser says what is wrong with it
  if (const YAML::Node f = root["faults"]) {
    if (!f.IsMap()) r.fail("faults", "expected a mapping with seed and rules", f);
    for (const auto& kv : f) {
      const std::string key = kv.first.as<std::string>();
      if (key == "seed") {
        plan.seed = static_cast<uint64_t>(r.number(kv.second, "faults.seed", 0, 9.007199254740992e15));
      } else if (key == "rules") {
        if (!kv.second.IsSequence()) r.fail("faults.rules", "expected a list", kv.second);
        for (std::size_t k = 0; k < kv.second.size(); ++k)
          plan.rules.push_back(parseRule(r, kv.second[k], "faults.rules[" + std::to_string(k) + "]"));
      } else {
        r.fail("faults." + key, "unknown key", kv.first);
      }
    }
  }
  if (const YAML::Node ph = root["phases"]) {
    if (!ph.IsSequence()) r.fail("phases", "expected a list", ph);
    for (std::size_t k = 0; k < ph.size(); ++k) {
      const std::string f = "phases[" + std::to_string(k) + "]";
      const YAML::Node& n = ph[k];
      if (!n.IsMap() || !n["name"] || !n["name"].IsScalar() || !n["from_s"] || !n["to_s"] || n.size() != 3)
        r.fail(f, "expected {name, from_s, to_s}", n);
      Phase p{n["name"].Scalar(), r.number(n["from_s"], f + ".from_s", 0, sim::kMaxDurationS),
              r.number(n["to_s"], f + ".to_s", 0, sim::kMaxDurationS)};
      if (p.to_s <= p.from_s) r.fail(f, "to_s must be after from_s", n);
      if (p.name.empty() || p.name.size() > 64) r.fail(f + ".name", "expected 1 to 64 characters", n["name"]);
      plan.phases.push_back(p);
    }
  }
  return plan;
}

FaultPlan loadFaultPlan(const std::string& scenario_path) {
  std::ifstream in(scenario_path);
  if (!in) throw sim::ScenarioError(scenario_path + ": cannot be read");
  std::stringstream text;
  text << in.rdbuf();
  return parseFaultPlan(text.str(), scenario_path);
}

runtime::FaultSpec faultsFor(const FaultPlan& plan, const std::string& kind, int id, const runtime::FaultSpec& base) {
  runtime::FaultSpec s = base;
  bool from_plan = false;
  for (const auto& rule : plan.rules) {
    if (!rule.processes.empty() && rule.processes.count(kind) == 0) continue;
    if (rule.aircraft && (id < 0 || rule.aircraft->count(id) == 0)) continue;
    from_plan = true;
    const auto set = [](const std::optional<double>& v, double* out) {
      if (v) *out = *v;
    };
    set(rule.loss, &s.loss);
    set(rule.burst_loss, &s.burst_loss);
    set(rule.burst_length, &s.burst_length);
    set(rule.delay_ms, &s.delay_ms);
    set(rule.jitter_ms, &s.jitter_ms);
    set(rule.duplicate, &s.duplicate);
    set(rule.reorder, &s.reorder);
    set(rule.clock_offset_ms, &s.clock_offset_ms);
    set(rule.clock_drift_ppm, &s.clock_drift_ppm);
    s.partition.insert(s.partition.end(), rule.partition.begin(), rule.partition.end());
    s.mute.insert(s.mute.end(), rule.mute.begin(), rule.mute.end());
  }
  // Each process its own stream: the same plan gives every process the same draws, run after run.
  const uint64_t seed = from_plan ? plan.seed : base.seed;
  s.seed = geometry::splitmix64(seed ^ geometry::splitmix64(fnv1a(kind) ^ static_cast<uint64_t>(id + 1))) >> 11;  // < 2^53: exact in YAML/JSON
  if (const std::string why = runtime::checkFaultSpec(s); !why.empty())
    throw sim::ScenarioError("faults of " + kind + (id >= 0 ? " " + std::to_string(id) : "") + ": " + why);
  return s;
}

runtime::FaultSpec faultsForProcess(const FaultPlan& plan, const std::string& label, const runtime::FaultSpec& base) {
  if (label == kSimProcessName) return faultsFor(plan, "sim", -1, base);
  for (const auto& kind : processKinds()) {
    const std::string prefix = "glint-" + kind + "-";
    if (label.rfind(prefix, 0) != 0 || label.size() == prefix.size() || label.size() > prefix.size() + 4) continue;
    const std::string digits = label.substr(prefix.size());
    if (digits.find_first_not_of("0123456789") != std::string::npos) continue;
    return faultsFor(plan, kind, std::stoi(digits), base);
  }
  throw sim::ScenarioError("faults: no process kind in the name " + label);
}

}  // namespace glint::swarm

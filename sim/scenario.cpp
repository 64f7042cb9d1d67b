#include "sim/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <random>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "geometry/rotation.hpp"
namespace glint::sim {

namespace {

using geometry::kPi;
constexpr double kDegToRad = kPi / 180.0;

// Error reporting that always names the source and the field, plus the line when known.
struct Reader {
  std::string source;

  [[noreturn]] void fail(const std::string& field, const std::string& what,
                         const YAML::Node& node = YAML::Node()) const {
    std::ostringstream os;
    os << source;
    if (node.IsDefined() && node.Mark().line >= 0) os << ":" << node.Mark().line + 1;
    os << ": " << field << ": " << what;
    throw ScenarioError(os.str());
  }

  void checkKeys(const YAML::Node& map, const std::string& field,
                 std::initializer_list<const char*> allowed) const {
    if (!map.IsMap()) fail(field, "expected a mapping", map);
    for (const auto& kv : map) {
      const auto key = kv.first.as<std::string>();
      const bool ok = std::any_of(allowed.begin(), allowed.end(),
                                  [&](const char* a) { return key == a; });
      if (!ok) fail(field.empty() ? key : field + "." + key, "unknown key", kv.first);
    }
  }

  double number(const YAML::Node& node, const std::string& field) const {
    if (!node.IsScalar()) fail(field, "expected a number", node);
    try {
      const double v = node.as<double>();
      if (!std::isfinite(v)) fail(field, "expected a finite number", node);
      return v;
    } catch (const YAML::Exception&) {
      fail(field, "expected a number, got '" + node.Scalar() + "'", node);
    }
  }

  void optNumber(const YAML::Node& map, const char* key, const std::string& prefix,
                 double* out) const {
    const YAML::Node n = map[key];
    if (n) *out = number(n, prefix + key);
  }

  // Angle given either as <base>_rad or <base>_deg.
  bool optAngle(const YAML::Node& map, const std::string& base, const std::string& prefix,
                double* out_rad) const {
    const YAML::Node r = map[base + "_rad"];
    const YAML::Node d = map[base + "_deg"];
    if (r && d) fail(prefix + base, "give either _rad or _deg, not both", r);
    if (r) *out_rad = number(r, prefix + base + "_rad");
    if (d) *out_rad = number(d, prefix + base + "_deg") * kDegToRad;
    return r || d;
  }

  long long integer(const YAML::Node& node, const std::string& field) const {
    if (!node.IsScalar()) fail(field, "expected an integer", node);
    try {
      return node.as<long long>();
    } catch (const YAML::Exception&) {
      fail(field, "expected an integer, got '" + node.Scalar() + "'", node);
    }
  }

  bool boolean(const YAML::Node& node, const std::string& field) const {
    try {
      return node.as<bool>();
    } catch (const YAML::Exception&) {
      fail(field, "expected true or false", node);
    }
  }

  Eigen::Vector3d vec3(const YAML::Node& node, const std::string& field) const {
    if (!node.IsSequence() || node.size() != 3) {
      fail(field, "expected a sequence of 3 numbers [x, y, z]", node);
    }
    Eigen::Vector3d v;
    for (std::size_t k = 0; k < 3; ++k) v[k] = number(node[k], field + "[" + std::to_string(k) + "]");
    return v;
  }
};

// Half-integer lattice points (in units of spacing) nearest first: the first four are the
// square around the leader at the origin, then the next ring of eight, and so on.
std::vector<Eigen::Vector2d> latticeSlots(int count, double spacing_m) {
  std::vector<Eigen::Vector2d> pts;
  const int half = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(count)))) + 2;
  for (int i = -half; i < half; ++i) {
    for (int j = -half; j < half; ++j) pts.emplace_back((i + 0.5) * spacing_m, (j + 0.5) * spacing_m);
  }
  std::sort(pts.begin(), pts.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    const double na = a.squaredNorm(), nb = b.squaredNorm();
    if (std::abs(na - nb) > 1e-9) return na < nb;
    return std::atan2(a.y(), a.x()) < std::atan2(b.y(), b.x());  // stable order on a ring
  });
  pts.resize(static_cast<std::size_t>(std::max(count, 0)));
  return pts;
}

// Smallest horizontal distance between two agents moving straight from start to target at
// proportional speed (both leave and arrive together).
double pathClearance(const Eigen::Vector2d& s1, const Eigen::Vector2d& t1, const Eigen::Vector2d& s2,
                     const Eigen::Vector2d& t2) {
  double best = 1e300;
  for (int k = 0; k <= 40; ++k) {
    const double u = k / 40.0;
    best = std::min(best, ((s1 + u * (t1 - s1)) - (s2 + u * (t2 - s2))).norm());
  }
  return best;
}

template <typename Fail>
void validateRanging(const RangingParams& g, const Fail& fail) {
  if (g.policy != "auto" && g.policy != "round-robin" && g.policy != "priority")
    fail("ranging.policy", "one of auto, round-robin, priority");
  if (!(g.round_robin_min_pair_hz >= 0.0 && g.round_robin_min_pair_hz <= 1e5)) fail("ranging.round_robin_min_pair_hz", "must be in [0, 1e5]");
  if (g.neighbours < 0 || g.neighbours > kMaxAgents) fail("ranging.neighbours", "must be in 0..64");
  if (!(g.background_pair_hz >= 0.0 && g.background_pair_hz <= 1e5)) fail("ranging.background_pair_hz", "must be in [0, 1e5]");
  if (!(g.background_share >= 0.0 && g.background_share <= 1.0)) fail("ranging.background_share", "must be in [0, 1]");
  if (!(g.reserved_fraction >= 0.0 && g.reserved_fraction <= 0.5)) fail("ranging.reserved_fraction", "must be in [0, 0.5]");
  if (g.new_pair_ranges < 0 || g.new_pair_ranges > 1000) fail("ranging.new_pair_ranges", "must be in 0..1000");
  if (!(g.lost_after_s >= 0.0 && g.lost_after_s <= 3600.0)) fail("ranging.lost_after_s", "must be in [0, 3600]");
  if (!(g.lost_periods >= 0.0 && g.lost_periods <= 1000.0)) fail("ranging.lost_periods", "must be in [0, 1000]");
}

// A dotted IPv4 address (no names: the simulator binds it, every host's bridges send to it).
bool isIpv4(const std::string& a) {
  int parts = 0;
  std::size_t k = 0;
  while (k <= a.size()) {
    const std::size_t dot = std::min(a.find('.', k), a.size());
    const std::string p = a.substr(k, dot - k);
    if (p.empty() || p.size() > 3 || p.find_first_not_of("0123456789") != std::string::npos || std::stoi(p) > 255)
      return false;
    ++parts;
    k = dot + 1;
  }
  return parts == 4;
}

template <typename Fail>
void validateAutopilot(const AutopilotScenario& a, int num_agents, const Fail& fail) {
  if (!a.enabled) return;
  if (a.kind != "mavlink") fail("autopilot.kind", "mavlink (the only kind)");
  if (a.flavour != "px4" && a.flavour != "ardupilot") fail("autopilot.flavour", "px4 or ardupilot");
  if (a.base_port < 1024 || a.base_port + num_agents - 1 > 65535)
    fail("autopilot.base_port", "need 1024 <= base_port and base_port + " + std::to_string(num_agents - 1) +
                                    " <= 65535 (one port per aircraft)");
  if (!(a.offboard_loss_s > 0.0 && a.offboard_loss_s <= 60.0)) fail("autopilot.offboard_loss_s", "must be in (0, 60]");
  if (!isIpv4(a.address)) fail("autopilot.address", "expected a dotted IPv4 address such as 127.0.0.1");
}

}  // namespace

NoiseParams NoiseParams::none() {
  NoiseParams n;
  n.range_sigma_m = 0.0;
  n.range_bias_m = 0.0;
  n.range_pair_bias_sigma_m = 0.0;
  n.range_outlier_prob = 0.0;
  n.range_drop_prob = 0.0;
  n.odom_vel_sigma_mps = 0.0;
  n.odom_bias_sigma_mps = 0.0;
  n.height_sigma_m = 0.0;
  n.attitude_sigma_rad = 0.0;
  n.yaw_sigma_rad = 0.0;
  n.yaw_rate_sigma_radps = 0.0;
  n.heading_drift_max_rad = 0.0;
  n.gust_sigma_mps2 = 0.0;
  return n;
}

void validateScenario(const Scenario& s, const std::string& src) {
  auto fail = [&](const std::string& field, const std::string& what) {
    throw ScenarioError(src + ": " + field + ": " + what);
  };
  const int n = s.numAgents();
  if (n < 1) fail("agents", "need at least one agent");
  if (n > kMaxAgents) fail("agents", std::to_string(n) + " aircraft: at most " + std::to_string(kMaxAgents));
  for (int i = 0; i < n; ++i) {
    const auto& a = s.agents[static_cast<std::size_t>(i)];
    if (a.id != i) fail("agents", "ids must be 0..N-1 in order (found id " + std::to_string(a.id) +
                                      " at index " + std::to_string(i) + ")");
    if (!a.position_m.allFinite() || !std::isfinite(a.yaw_rad)) fail("agents", "non-finite value");
    if (a.position_m.z() < 0.0) fail("agents[" + std::to_string(i) + "].position_m", "below the floor");
    for (std::size_t k = 0; k < a.path.size(); ++k) {
      const auto& w = a.path[k];
      const std::string f = "agents[" + std::to_string(i) + "].path[" + std::to_string(k) + "]";
      if (!std::isfinite(w.t_s) || w.t_s < 0.0 || !w.position_m.allFinite()) fail(f, "need t_s >= 0 and a finite position");
      if (w.position_m.z() < 0.0) fail(f, "below the floor");
      if (k > 0 && !(w.t_s > a.path[k - 1].t_s)) fail(f, "t_s must increase along the path");
    }
  }
  const auto& c = s.camera;
  if (c.enabled) {
    for (int o : c.observers) {
      if (o < 0 || o >= n) fail("camera.observers", "not an agent id: " + std::to_string(o));
    }
    if (!(c.frame_rate_hz > 0.0 && c.frame_rate_hz <= 1000.0)) fail("camera.frame_rate_hz", "must be in (0, 1000]");
    if (!(c.exposure_ms > 0.0)) fail("camera.exposure_ms", "must be > 0");
    if (c.threshold < 0 || c.threshold > 254) fail("camera.threshold", "must be in 0..254");
    if (c.sigma < 0 || c.sigma > 254) fail("camera.sigma", "must be in 0..254");
    if (!(c.marker_spacing_m > 0.0)) fail("camera.marker_spacing_m", "must be > 0");
    if (!(c.led_intensity_scale > 0.0)) fail("camera.led_intensity_scale", "must be > 0");
    const auto one_of = [](const std::string& v, std::initializer_list<const char*> ok) {
      return std::any_of(ok.begin(), ok.end(), [&](const char* o) { return v == o; });
    };
    if (!one_of(c.surface, {"floor-pvc", "floor-tiles", "water-calm", "water-rough", "none"}))
      fail("camera.surface", "one of floor-pvc, floor-tiles, water-calm, water-rough, none");
    if (!one_of(c.markers, {"compact", "arms"})) fail("camera.markers", "compact or arms");
    if (!one_of(c.reflection, {"indoor", "outdoor"})) fail("camera.reflection", "indoor or outdoor");
  }
  if (static_cast<int>(s.formation_offsets_m.size()) != n) {
    fail("formation.offsets_m", "need one offset per agent (" + std::to_string(n) + "), got " +
                                    std::to_string(s.formation_offsets_m.size()));
  }
  if (s.leader_id < 0 || s.leader_id >= n) fail("leader_id", "not an agent id");
  if (static_cast<int>(s.uwb.tag_offsets_m.size()) > kMaxTags) fail("uwb.tag_offsets_m", "at most 16 tags");
  if (!s.uwb.device.empty() && s.uwb.device != "linktrack") fail("uwb.device", "linktrack (the only device), or absent");
  if (s.uwb.device == "linktrack" && s.uwb.tag_offsets_m.size() > 1)
    fail("uwb.tag_offsets_m", "with device linktrack: at most one tag (one module per aircraft)");
  for (const auto& l : s.uwb.tag_offsets_m)
    if (!l.allFinite() || l.cwiseAbs().maxCoeff() > kMaxTagOffsetM) fail("uwb.tag_offsets_m", "each |x| <= 5 m");
  if (!(s.duration_s > 0.0 && s.duration_s <= kMaxDurationS)) fail("duration_s", "must be in (0, 86400]");
  if (!(s.rates.ranging_hz > 0.0 && s.rates.ranging_hz <= 100000.0)) fail("rates.ranging_hz", "must be in (0, 1e5]");
  if (!(s.rates.odometry_hz > 0.0 && s.rates.odometry_hz <= 10000.0)) fail("rates.odometry_hz", "must be in (0, 1e4]");
  if (!(s.rates.truth_hz > 0.0 && s.rates.truth_hz <= 10000.0)) fail("rates.truth_hz", "must be in (0, 1e4]");
  validateRanging(s.ranging, fail);
  validateAutopilot(s.autopilot, n, fail);
  const auto& z = s.noise;
  for (auto [name, v] : {std::pair<const char*, double>{"range_sigma_m", z.range_sigma_m},
                         {"range_pair_bias_sigma_m", z.range_pair_bias_sigma_m},
                         {"odom_vel_sigma_mps", z.odom_vel_sigma_mps},
                         {"odom_bias_sigma_mps", z.odom_bias_sigma_mps},
                         {"height_sigma_m", z.height_sigma_m},
                         {"attitude_sigma_rad", z.attitude_sigma_rad},
                         {"yaw_sigma_rad", z.yaw_sigma_rad},
                         {"yaw_rate_sigma_radps", z.yaw_rate_sigma_radps},
                         {"heading_drift_max_rad", z.heading_drift_max_rad},
                         {"gust_sigma_mps2", z.gust_sigma_mps2}}) {
    if (!(v >= 0.0)) fail(std::string("noise.") + name, "must be >= 0");
  }
  if (!(z.range_outlier_prob >= 0.0 && z.range_outlier_prob <= 1.0)) fail("noise.range_outlier_prob", "must be in [0, 1]");
  if (!(z.range_drop_prob >= 0.0 && z.range_drop_prob < 1.0)) fail("noise.range_drop_prob", "must be in [0, 1)");
  if (!(z.range_outlier_min_m >= 0.0 && z.range_outlier_min_m <= z.range_outlier_max_m)) {
    fail("noise.range_outlier_min_m", "need 0 <= min <= max");
  }
  if (!(z.odom_bias_tau_s > 0.0)) fail("noise.odom_bias_tau_s", "must be > 0");
  if (!(z.gust_tau_s > 0.0)) fail("noise.gust_tau_s", "must be > 0");
  const auto& d = s.dynamics;
  if (!(d.tau_s > 0.0)) fail("dynamics.tau_s", "must be > 0");
  if (!(d.max_speed_xy_mps > 0.0)) fail("dynamics.max_speed_xy_mps", "must be > 0");
  if (!(d.max_speed_z_mps > 0.0)) fail("dynamics.max_speed_z_mps", "must be > 0");
  if (!(d.max_accel_mps2 > 0.0)) fail("dynamics.max_accel_mps2", "must be > 0");
  if (!(d.command_timeout_s > 0.0)) fail("dynamics.command_timeout_s", "must be > 0");
  if (s.takeoff_height_m < 0.0 || s.takeoff_duration_s < 0.0) fail("takeoff", "must be >= 0");
  if (s.takeoff_height_m > 0.0 && !(s.takeoff_duration_s > 0.0)) fail("takeoff.duration_s", "must be > 0");
}

Scenario makeScenario(int num_agents, const Layout& layout, uint64_t seed) {
  if (num_agents < 1) throw ScenarioError("makeScenario: need at least one agent");
  Scenario s;
  s.name = "generated-" + std::to_string(num_agents);
  s.seed = seed;
  s.leader_id = 0;
  s.layout = layout;
  s.formation_yaw_rad = layout.formation_yaw_rad;
  // Deterministic in seed; a stream of its own so it does not disturb the world's noise.
  std::seed_seq seq{static_cast<uint32_t>(seed), static_cast<uint32_t>(seed >> 32), 0x5ce7a710u};
  std::mt19937_64 rng(seq);
  std::uniform_real_distribution<double> uni(0.0, 1.0);

  const auto slots = latticeSlots(num_agents - 1, layout.spacing_m);
  const double c = std::cos(layout.formation_yaw_rad), sn = std::sin(layout.formation_yaw_rad);
  const double z0 = layout.takeoff ? 0.0 : layout.height_m;
  std::vector<Eigen::Vector2d> starts, targets;
  for (int i = 0; i < num_agents; ++i) {
    const Eigen::Vector2d f = i == 0 ? Eigen::Vector2d::Zero() : slots[static_cast<std::size_t>(i - 1)];
    s.formation_offsets_m.emplace_back(f.x(), f.y(), 0.0);
    const Eigen::Vector2d target(c * f.x() - sn * f.y(), sn * f.x() + c * f.y());  // world, leader at 0
    Eigen::Vector2d start = target;
    if (i != 0 && layout.start_offset_max_m > 0.0) {
      // Rejection sampling for a start whose straight path keeps clear of everyone placed so far.
      double best_clearance = -1.0;
      Eigen::Vector2d best = target;
      for (int attempt = 0; attempt < 400; ++attempt) {
        const double mag = layout.start_offset_min_m +
                           uni(rng) * (layout.start_offset_max_m - layout.start_offset_min_m);
        const double ang = 2.0 * kPi * uni(rng);
        const Eigen::Vector2d cand = target + mag * Eigen::Vector2d(std::cos(ang), std::sin(ang));
        double clearance = 1e300;
        for (std::size_t k = 0; k < starts.size(); ++k) {
          clearance = std::min(clearance, pathClearance(cand, target, starts[k], targets[k]));
        }
        if (clearance > best_clearance) {
          best_clearance = clearance;
          best = cand;
        }
        if (clearance >= layout.min_separation_m) break;
      }
      start = best;
    }
    starts.push_back(start);
    targets.push_back(target);
    AgentInit a;
    a.id = i;
    a.position_m = Eigen::Vector3d(start.x(), start.y(), z0);
    a.yaw_rad = kPi * (2.0 * uni(rng) - 1.0);
    s.agents.push_back(a);
  }
  if (layout.takeoff) {
    s.takeoff_height_m = layout.height_m;
    s.takeoff_duration_s = layout.takeoff_duration_s;
  }
  validateScenario(s, "makeScenario");
  return s;
}

Scenario resizeScenario(const Scenario& base, int num_agents) {
  if (num_agents == base.numAgents()) return base;
  Scenario g = makeScenario(num_agents, base.layout, base.seed);
  Scenario s = base;
  s.agents = g.agents;
  s.formation_offsets_m = g.formation_offsets_m;
  s.formation_yaw_rad = g.formation_yaw_rad;
  s.leader_id = g.leader_id;
  s.takeoff_height_m = g.takeoff_height_m;
  s.takeoff_duration_s = g.takeoff_duration_s;
  validateScenario(s, s.name);
  return s;
}

namespace {

// parseScenario's steps, in the order the fields are read: each reads one top-level section of
// the YAML into s (the later ones may rely on what the earlier ones read).

YAML::Node loadYaml(const std::string& yaml_text, const std::string& source_name) {
  try {
    return YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    std::ostringstream os;
    os << source_name;
    if (e.mark.line >= 0) os << ":" << e.mark.line + 1 << ":" << e.mark.column + 1;
    os << ": YAML syntax error: " << e.msg;
    throw ScenarioError(os.str());
  }
}

void readHeader(const Reader& r, YAML::Node& root, Scenario& s) {
  try {
    if (root["name"]) s.name = root["name"].as<std::string>();
    if (root["description"]) s.description = root["description"].as<std::string>();
  } catch (const YAML::Exception&) {
    r.fail("name", "expected a string", root["name"]);
  }
  if (root["seed"]) {
    const long long seed = r.integer(root["seed"], "seed");
    if (seed < 0) r.fail("seed", "must be >= 0", root["seed"]);
    s.seed = static_cast<uint64_t>(seed);
  }
  r.optNumber(root, "duration_s", "", &s.duration_s);
  if (const YAML::Node k = root["swarm_key"]) {
    if (!k.IsScalar() || k.Scalar().empty()) r.fail("swarm_key", "expected the path of a key file", k);
    s.swarm_key_path = k.Scalar();
  }
}

void readLayout(const Reader& r, const YAML::Node& n, Layout& l) {
  r.checkKeys(n, "layout", {"spacing_m", "height_m", "start_offset_min_m", "start_offset_max_m",
                            "formation_yaw_rad", "formation_yaw_deg", "takeoff",
                            "takeoff_duration_s", "min_separation_m"});
  r.optNumber(n, "spacing_m", "layout.", &l.spacing_m);
  r.optNumber(n, "height_m", "layout.", &l.height_m);
  r.optNumber(n, "start_offset_min_m", "layout.", &l.start_offset_min_m);
  r.optNumber(n, "start_offset_max_m", "layout.", &l.start_offset_max_m);
  r.optAngle(n, "formation_yaw", "layout.", &l.formation_yaw_rad);
  if (n["takeoff"]) l.takeoff = r.boolean(n["takeoff"], "layout.takeoff");
  r.optNumber(n, "takeoff_duration_s", "layout.", &l.takeoff_duration_s);
  r.optNumber(n, "min_separation_m", "layout.", &l.min_separation_m);
  if (!(l.spacing_m > 0.0)) r.fail("layout.spacing_m", "must be > 0", n);
  if (!(l.start_offset_min_m >= 0.0 && l.start_offset_min_m <= l.start_offset_max_m)) {
    r.fail("layout.start_offset_min_m", "need 0 <= min <= max", n);
  }
}

AgentInit readAgent(const Reader& r, const YAML::Node& a, std::size_t i) {
  const std::string f = "agents[" + std::to_string(i) + "]";
  r.checkKeys(a, f, {"id", "position_m", "yaw_rad", "yaw_deg", "frame_yaw_offset_rad",
                     "frame_yaw_offset_deg", "path"});
  AgentInit init;
  init.id = a["id"] ? static_cast<int>(r.integer(a["id"], f + ".id")) : static_cast<int>(i);
  if (!a["position_m"]) r.fail(f + ".position_m", "missing", a);
  init.position_m = r.vec3(a["position_m"], f + ".position_m");
  r.optAngle(a, "yaw", f + ".", &init.yaw_rad);
  double off = 0.0;
  if (r.optAngle(a, "frame_yaw_offset", f + ".", &off)) init.frame_yaw_offset_rad = off;
  if (const YAML::Node p = a["path"]) {
    if (!p.IsSequence()) r.fail(f + ".path", "expected a list of {t_s, position_m}", p);
    for (std::size_t k = 0; k < p.size(); ++k) {
      const std::string fk = f + ".path[" + std::to_string(k) + "]";
      r.checkKeys(p[k], fk, {"t_s", "position_m"});
      if (!p[k]["t_s"] || !p[k]["position_m"]) r.fail(fk, "needs t_s and position_m", p[k]);
      Waypoint w;
      w.t_s = r.number(p[k]["t_s"], fk + ".t_s");
      w.position_m = r.vec3(p[k]["position_m"], fk + ".position_m");
      init.path.push_back(w);
    }
  }
  return init;
}

// The agents: an explicit list, or num_agents generated from the layout (read before).
void readAgents(const Reader& r, YAML::Node& root, Scenario& s) {
  if (const YAML::Node agents = root["agents"]) {
    if (!agents.IsSequence() || agents.size() == 0) r.fail("agents", "expected a non-empty list", agents);
    for (std::size_t i = 0; i < agents.size(); ++i) s.agents.push_back(readAgent(r, agents[i], i));
    if (root["num_agents"] &&
        r.integer(root["num_agents"], "num_agents") != static_cast<long long>(agents.size())) {
      r.fail("num_agents", "disagrees with the length of agents", root["num_agents"]);
    }
    if (!root["formation"]) r.fail("formation", "missing (needed with an explicit agents list)", root);
  } else {
    // No explicit agents: generate num_agents from the layout.
    if (!root["num_agents"]) r.fail("agents", "give either an agents list or num_agents", root);
    const long long n = r.integer(root["num_agents"], "num_agents");
    if (n < 1 || n > 1000) r.fail("num_agents", "must be in 1..1000", root["num_agents"]);
    const Scenario g = makeScenario(static_cast<int>(n), s.layout, s.seed);
    s.agents = g.agents;
    s.formation_offsets_m = g.formation_offsets_m;
    s.formation_yaw_rad = g.formation_yaw_rad;
    s.takeoff_height_m = g.takeoff_height_m;
    s.takeoff_duration_s = g.takeoff_duration_s;
  }
  std::sort(s.agents.begin(), s.agents.end(),
            [](const AgentInit& a, const AgentInit& b) { return a.id < b.id; });
}

// formation, leader_id, takeoff and rates.
void readFormationAndTiming(const Reader& r, YAML::Node& root, Scenario& s) {
  if (const YAML::Node f = root["formation"]) {
    r.checkKeys(f, "formation", {"offsets_m", "yaw_rad", "yaw_deg"});
    const YAML::Node o = f["offsets_m"];
    if (!o || !o.IsSequence()) r.fail("formation.offsets_m", "expected a list of [x, y, z]", f);
    s.formation_offsets_m.clear();
    for (std::size_t i = 0; i < o.size(); ++i) {
      s.formation_offsets_m.push_back(r.vec3(o[i], "formation.offsets_m[" + std::to_string(i) + "]"));
    }
    r.optAngle(f, "yaw", "formation.", &s.formation_yaw_rad);
  }
  if (root["leader_id"]) s.leader_id = static_cast<int>(r.integer(root["leader_id"], "leader_id"));

  if (const YAML::Node t = root["takeoff"]) {
    r.checkKeys(t, "takeoff", {"height_m", "duration_s"});
    r.optNumber(t, "height_m", "takeoff.", &s.takeoff_height_m);
    r.optNumber(t, "duration_s", "takeoff.", &s.takeoff_duration_s);
  }
  if (const YAML::Node n = root["rates"]) {
    r.checkKeys(n, "rates", {"ranging_hz", "odometry_hz", "truth_hz"});
    r.optNumber(n, "ranging_hz", "rates.", &s.rates.ranging_hz);
    r.optNumber(n, "odometry_hz", "rates.", &s.rates.odometry_hz);
    r.optNumber(n, "truth_hz", "rates.", &s.rates.truth_hz);
  }
}

// noise: "none", or a map of NoiseParams fields.
void readNoise(const Reader& r, const YAML::Node& n, NoiseParams& z) {
  if (n.IsScalar() && n.Scalar() == "none") {
    z = NoiseParams::none();
    return;
  }
  r.checkKeys(n, "noise",
              {"range_sigma_m", "range_bias_m", "range_pair_bias_sigma_m", "range_outlier_prob",
               "range_outlier_min_m", "range_outlier_max_m", "range_drop_prob",
               "odom_vel_sigma_mps", "odom_bias_sigma_mps", "odom_bias_tau_s", "height_sigma_m",
               "attitude_sigma_rad", "yaw_sigma_rad", "yaw_rate_sigma_radps",
               "heading_drift_max_rad", "heading_drift_max_deg", "gust_sigma_mps2", "gust_tau_s",
               "gust_z_scale"});
  const std::string p = "noise.";
  r.optNumber(n, "range_sigma_m", p, &z.range_sigma_m);
  r.optNumber(n, "range_bias_m", p, &z.range_bias_m);
  r.optNumber(n, "range_pair_bias_sigma_m", p, &z.range_pair_bias_sigma_m);
  r.optNumber(n, "range_outlier_prob", p, &z.range_outlier_prob);
  r.optNumber(n, "range_outlier_min_m", p, &z.range_outlier_min_m);
  r.optNumber(n, "range_outlier_max_m", p, &z.range_outlier_max_m);
  r.optNumber(n, "range_drop_prob", p, &z.range_drop_prob);
  r.optNumber(n, "odom_vel_sigma_mps", p, &z.odom_vel_sigma_mps);
  r.optNumber(n, "odom_bias_sigma_mps", p, &z.odom_bias_sigma_mps);
  r.optNumber(n, "odom_bias_tau_s", p, &z.odom_bias_tau_s);
  r.optNumber(n, "height_sigma_m", p, &z.height_sigma_m);
  r.optNumber(n, "attitude_sigma_rad", p, &z.attitude_sigma_rad);
  r.optNumber(n, "yaw_sigma_rad", p, &z.yaw_sigma_rad);
  r.optNumber(n, "yaw_rate_sigma_radps", p, &z.yaw_rate_sigma_radps);
  r.optAngle(n, "heading_drift_max", p, &z.heading_drift_max_rad);
  r.optNumber(n, "gust_sigma_mps2", p, &z.gust_sigma_mps2);
  r.optNumber(n, "gust_tau_s", p, &z.gust_tau_s);
  r.optNumber(n, "gust_z_scale", p, &z.gust_z_scale);
}

// ranging: how the budget rates.ranging_hz is shared (sim/ranging_schedule.hpp).
void readRanging(const Reader& r, const YAML::Node& n, RangingParams& g) {
  r.checkKeys(n, "ranging", {"policy", "round_robin_min_pair_hz", "neighbours", "background_pair_hz",
                             "background_share", "reserved_fraction", "new_pair_ranges", "lost_after_s",
                             "lost_periods"});
  if (n["policy"]) g.policy = n["policy"].IsScalar() ? n["policy"].Scalar() : "";
  const std::string p = "ranging.";
  r.optNumber(n, "round_robin_min_pair_hz", p, &g.round_robin_min_pair_hz);
  if (n["neighbours"]) g.neighbours = static_cast<int>(r.integer(n["neighbours"], "ranging.neighbours"));
  r.optNumber(n, "background_pair_hz", p, &g.background_pair_hz);
  r.optNumber(n, "background_share", p, &g.background_share);
  r.optNumber(n, "reserved_fraction", p, &g.reserved_fraction);
  if (n["new_pair_ranges"]) g.new_pair_ranges = static_cast<int>(r.integer(n["new_pair_ranges"], "ranging.new_pair_ranges"));
  r.optNumber(n, "lost_after_s", p, &g.lost_after_s);
  r.optNumber(n, "lost_periods", p, &g.lost_periods);
}

void readDynamics(const Reader& r, const YAML::Node& n, DynamicsParams& d) {
  r.checkKeys(n, "dynamics", {"tau_s", "max_speed_xy_mps", "max_speed_z_mps", "max_accel_mps2",
                              "command_timeout_s", "takeoff_gain_1ps"});
  const std::string p = "dynamics.";
  r.optNumber(n, "tau_s", p, &d.tau_s);
  r.optNumber(n, "max_speed_xy_mps", p, &d.max_speed_xy_mps);
  r.optNumber(n, "max_speed_z_mps", p, &d.max_speed_z_mps);
  r.optNumber(n, "max_accel_mps2", p, &d.max_accel_mps2);
  r.optNumber(n, "command_timeout_s", p, &d.command_timeout_s);
  r.optNumber(n, "takeoff_gain_1ps", p, &d.takeoff_gain_1ps);
}

// camera: present means enabled unless it says enabled: false.
void readCamera(const Reader& r, const YAML::Node& n, CameraScenario& c) {
  r.checkKeys(n, "camera", {"enabled", "observers", "calibration", "frame_rate_hz", "mount_pitch_rad",
                            "mount_pitch_deg", "exposure_ms", "threshold", "sigma", "surface", "markers",
                            "marker_spacing_m", "led_intensity_scale", "reflection"});
  c.enabled = true;
  if (n["enabled"]) c.enabled = r.boolean(n["enabled"], "camera.enabled");
  if (const YAML::Node o = n["observers"]) {
    if (!o.IsSequence()) r.fail("camera.observers", "expected a list of agent ids", o);
    for (std::size_t k = 0; k < o.size(); ++k)
      c.observers.push_back(static_cast<int>(r.integer(o[k], "camera.observers[" + std::to_string(k) + "]")));
  }
  const auto str = [&](const char* key, std::string* out) {
    if (const YAML::Node v = n[key]) {
      if (!v.IsScalar()) r.fail(std::string("camera.") + key, "expected a string", v);
      *out = v.Scalar();
    }
  };
  str("calibration", &c.calibration);
  str("surface", &c.surface);
  str("markers", &c.markers);
  str("reflection", &c.reflection);
  r.optNumber(n, "frame_rate_hz", "camera.", &c.frame_rate_hz);
  r.optAngle(n, "mount_pitch", "camera.", &c.mount_pitch_rad);
  r.optNumber(n, "exposure_ms", "camera.", &c.exposure_ms);
  r.optNumber(n, "marker_spacing_m", "camera.", &c.marker_spacing_m);
  r.optNumber(n, "led_intensity_scale", "camera.", &c.led_intensity_scale);
  if (n["threshold"]) c.threshold = static_cast<int>(r.integer(n["threshold"], "camera.threshold"));
  if (n["sigma"]) c.sigma = static_cast<int>(r.integer(n["sigma"], "camera.sigma"));
}

// uwb: tag_offsets_m: [[x, y, z], ...] (body frame, m), the same on every aircraft; device:
// linktrack (absent: glint-sim publishes UWB_RANGE).
void readUwbTags(const Reader& r, const YAML::Node& n, UwbTags& u) {
  r.checkKeys(n, "uwb", {"tag_offsets_m", "device"});
  if (const YAML::Node d = n["device"]) {
    if (!d.IsScalar()) r.fail("uwb.device", "expected a string", d);
    u.device = d.Scalar();
  }
  const YAML::Node t = n["tag_offsets_m"];
  if (!t) return;
  if (!t.IsSequence()) r.fail("uwb.tag_offsets_m", "expected a list of [x, y, z]", t);
  for (std::size_t k = 0; k < t.size(); ++k)
    u.tag_offsets_m.push_back(r.vec3(t[k], "uwb.tag_offsets_m[" + std::to_string(k) + "]"));
}

// autopilot: {kind: mavlink, flavour: px4|ardupilot, base_port, offboard_loss_s, address}.
void readAutopilot(const Reader& r, const YAML::Node& n, AutopilotScenario& a) {
  r.checkKeys(n, "autopilot", {"kind", "flavour", "base_port", "offboard_loss_s", "address"});
  a.enabled = true;
  const auto str = [&](const char* key, std::string* out) {
    if (const YAML::Node v = n[key]) {
      if (!v.IsScalar()) r.fail(std::string("autopilot.") + key, "expected a string", v);
      *out = v.Scalar();
    }
  };
  str("kind", &a.kind);
  str("flavour", &a.flavour);
  str("address", &a.address);
  if (const YAML::Node p = n["base_port"]) {
    const long long port = r.integer(p, "autopilot.base_port");
    if (port < 1024 || port > 65535) r.fail("autopilot.base_port", "must be in 1024..65535", p);
    a.base_port = static_cast<int>(port);
  }
  r.optNumber(n, "offboard_loss_s", "autopilot.", &a.offboard_loss_s);
}

}  // namespace

Scenario parseScenario(const std::string& yaml_text, const std::string& source_name) {
  const Reader r{source_name};
  YAML::Node root = loadYaml(yaml_text, source_name);
  if (!root || root.IsNull()) r.fail("(file)", "empty scenario");
  r.checkKeys(root, "", {"name", "description", "seed", "duration_s", "leader_id", "num_agents",
                         "formation", "agents", "takeoff", "rates", "noise", "dynamics", "layout",
                         "camera", "uwb", "swarm_key", "ranging", "kills",  // kills: glint-launch's (swarm/kill_schedule.hpp)
                         "faults", "phases", "autopilot"});  // testing: read by swarm/fault_plan.hpp
  Scenario s;
  readHeader(r, root, s);
  if (const YAML::Node n = root["layout"]) readLayout(r, n, s.layout);
  readAgents(r, root, s);
  readFormationAndTiming(r, root, s);
  if (const YAML::Node n = root["noise"]) readNoise(r, n, s.noise);
  if (const YAML::Node n = root["dynamics"]) readDynamics(r, n, s.dynamics);
  if (const YAML::Node n = root["ranging"]) readRanging(r, n, s.ranging);
  if (const YAML::Node n = root["camera"]) readCamera(r, n, s.camera);
  if (const YAML::Node n = root["uwb"]) readUwbTags(r, n, s.uwb);
  if (const YAML::Node n = root["autopilot"]) readAutopilot(r, n, s.autopilot);
  validateScenario(s, source_name);
  return s;
}

Eigen::Vector3d pathPosition(const std::vector<Waypoint>& path, double t_s, Eigen::Vector3d* vel_mps) {
  if (vel_mps) vel_mps->setZero();
  if (path.empty()) return Eigen::Vector3d::Zero();
  if (t_s <= path.front().t_s) return path.front().position_m;
  for (std::size_t k = 1; k < path.size(); ++k) {
    if (t_s <= path[k].t_s) {
      const double dt = path[k].t_s - path[k - 1].t_s;
      const Eigen::Vector3d v = (path[k].position_m - path[k - 1].position_m) / dt;
      if (vel_mps) *vel_mps = v;
      return path[k - 1].position_m + v * (t_s - path[k - 1].t_s);
    }
  }
  return path.back().position_m;
}

Scenario loadScenario(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ScenarioError(path + ": cannot open scenario file");
  std::stringstream ss;
  ss << in.rdbuf();
  Scenario s = parseScenario(ss.str(), path);
  // The key file is named relative to the scenario file, wherever the reader runs.
  if (!s.swarm_key_path.empty() && std::filesystem::path(s.swarm_key_path).is_relative())
    s.swarm_key_path = (std::filesystem::absolute(path).parent_path() / s.swarm_key_path).lexically_normal().string();
  return s;
}

}  // namespace glint::sim

#include "export/foxglove_scene.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "export/json_out.hpp"

namespace glint::exporter {

namespace {

void number(std::string& out, double v) { json::writeValue(out, v); }

void time(std::string& out, int64_t utime) {
  const int64_t us = std::max<int64_t>(0, utime);
  out += "{\"sec\":" + std::to_string(us / 1'000'000) + ",\"nsec\":" + std::to_string((us % 1'000'000) * 1000) + "}";
}

void vector3(std::string& out, double x, double y, double z) {
  out += "{\"x\":", number(out, x), out += ",\"y\":", number(out, y), out += ",\"z\":", number(out, z), out += '}';
}

// A rotation about z as a quaternion.
void yawQuaternion(std::string& out, double yaw_rad) {
  out += "{\"x\":0,\"y\":0,\"z\":", number(out, std::sin(yaw_rad / 2)), out += ",\"w\":";
  number(out, std::cos(yaw_rad / 2));
  out += '}';
}

void transform(std::string& out, int64_t utime, const std::string& child, const std::vector<double>& p, double yaw_rad) {
  out += "{\"timestamp\":", time(out, utime);
  out += ",\"parent_frame_id\":\"world\",\"child_frame_id\":\"" + child + "\",\"translation\":";
  vector3(out, p[0], p[1], p[2]);
  out += ",\"rotation\":", yawQuaternion(out, yaw_rad), out += '}';
}

// JSON Schema pieces of the shapes written here.
const char* kTime = R"({"type":"object","properties":{"sec":{"type":"integer","minimum":0},"nsec":{"type":"integer","minimum":0,"maximum":999999999}}})";
const char* kVector3 = R"({"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"}}})";
const char* kQuaternion = R"({"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"},"w":{"type":"number"}}})";
const char* kColor = R"({"type":"object","properties":{"r":{"type":"number"},"g":{"type":"number"},"b":{"type":"number"},"a":{"type":"number"}}})";

std::string fill(std::string text) {
  const std::pair<const char*, const char*> parts[] = {{"$TIME", kTime}, {"$VECTOR3", kVector3}, {"$QUATERNION", kQuaternion}, {"$COLOR", kColor}};
  for (const auto& [key, value] : parts)
    for (std::size_t at; (at = text.find(key)) != std::string::npos;) text.replace(at, std::string(key).size(), value);
  return text;
}

}  // namespace

const char* frameTransformsSchema() {
  static const std::string schema = fill(
      R"({"title":"foxglove.FrameTransforms","type":"object","properties":{"transforms":{"type":"array","items":{"title":"foxglove.FrameTransform","type":"object","properties":{"timestamp":$TIME,"parent_frame_id":{"type":"string"},"child_frame_id":{"type":"string"},"translation":$VECTOR3,"rotation":$QUATERNION}}}}})");
  return schema.c_str();
}

const char* sceneUpdateSchema() {
  static const std::string schema = fill(
      R"({"title":"foxglove.SceneUpdate","type":"object","properties":{"deletions":{"type":"array","items":{"type":"object","properties":{"timestamp":$TIME,"type":{"type":"integer"},"id":{"type":"string"}}}},"entities":{"type":"array","items":{"title":"foxglove.SceneEntity","type":"object","properties":{"timestamp":$TIME,"frame_id":{"type":"string"},"id":{"type":"string"},"lifetime":$TIME,"frame_locked":{"type":"boolean"},"metadata":{"type":"array","items":{"type":"object","properties":{"key":{"type":"string"},"value":{"type":"string"}}}},"arrows":{"type":"array"},"cubes":{"type":"array"},"spheres":{"type":"array","items":{"title":"foxglove.SpherePrimitive","type":"object","properties":{"pose":{"type":"object","properties":{"position":$VECTOR3,"orientation":$QUATERNION}},"size":$VECTOR3,"color":$COLOR}}},"cylinders":{"type":"array"},"lines":{"type":"array"},"triangles":{"type":"array"},"texts":{"type":"array","items":{"title":"foxglove.TextPrimitive","type":"object","properties":{"pose":{"type":"object","properties":{"position":$VECTOR3,"orientation":$QUATERNION}},"billboard":{"type":"boolean"},"font_size":{"type":"number"},"scale_invariant":{"type":"boolean"},"color":$COLOR,"text":{"type":"string"}}}},"models":{"type":"array"}}}}}})");
  return schema.c_str();
}

Ellipse covarianceEllipse(double a, double b, double c, double k_sigma) {
  // Eigenvalues of [a b; b c]; the major axis at 0.5 atan2(2b, a - c).
  const double mean = 0.5 * (a + c), radius = std::hypot(0.5 * (a - c), b);
  Ellipse e;
  e.major_m = k_sigma * std::sqrt(std::max(0.0, mean + radius));
  e.minor_m = k_sigma * std::sqrt(std::max(0.0, mean - radius));
  e.angle_rad = 0.5 * std::atan2(2 * b, a - c);
  return e;
}

std::string frameTransformsJson(const glint::truth_t& t) {
  const auto n = static_cast<std::size_t>(std::max(0, t.num_agents));
  if (t.agent_id.size() < n || t.position_m.size() < n || t.yaw_rad.size() < n || t.frame_yaw_rad.size() < n) return "";
  std::string out = "{\"transforms\":[";
  for (std::size_t k = 0; k < n; ++k) {
    if (k > 0) out += ',';
    const std::string id = std::to_string(t.agent_id[k]);
    transform(out, t.utime, "aircraft_" + id, t.position_m[k], t.yaw_rad[k]);
    out += ',';
    transform(out, t.utime, "observer_" + id, t.position_m[k], t.frame_yaw_rad[k]);
  }
  out += "]}";
  return out;
}

std::string sceneUpdateJson(const glint::relative_poses_t& m) {
  const std::string id = std::to_string(m.sender_id);
  std::string spheres, texts;
  for (const auto& p : m.poses) {
    if (!p.valid) continue;
    const Ellipse e = covarianceEllipse(p.covariance[0], p.covariance[1], p.covariance[5], 2.0);
    const double sigma_z_m = std::sqrt(std::max(0.0, p.covariance[10]));
    const char* color = p.stale ? R"({"r":1,"g":0.55,"b":0,"a":0.5})" : R"({"r":0.1,"g":0.8,"b":0.2,"a":0.5})";
    if (!spheres.empty()) spheres += ',', texts += ',';
    spheres += "{\"pose\":{\"position\":";
    vector3(spheres, p.position_m[0], p.position_m[1], p.position_m[2]);
    spheres += ",\"orientation\":", yawQuaternion(spheres, e.angle_rad), spheres += "},\"size\":";
    // Diameters: twice the 2-sigma semi-axes (at least 5 cm, to be seen).
    vector3(spheres, std::max(0.05, 2 * e.major_m), std::max(0.05, 2 * e.minor_m), std::max(0.05, 4 * sigma_z_m));
    spheres += ",\"color\":", spheres += color, spheres += '}';
    texts += "{\"pose\":{\"position\":";
    vector3(texts, p.position_m[0], p.position_m[1], p.position_m[2] + 0.3);
    texts += R"(,"orientation":{"x":0,"y":0,"z":0,"w":1}},"billboard":true,"font_size":14,"scale_invariant":true,"color":)";
    texts += color;
    texts += ",\"text\":\"" + id + "\\u2192" + std::to_string(p.target_id) + (p.stale ? " stale" : "") + "\"}";
  }
  std::string out = "{\"deletions\":[],\"entities\":[{\"timestamp\":";
  time(out, m.utime);
  out += ",\"frame_id\":\"observer_" + id + "\",\"id\":\"estimates_" + id +
         "\",\"lifetime\":{\"sec\":0,\"nsec\":0},\"frame_locked\":true,\"metadata\":[],\"arrows\":[],\"cubes\":[],"
         "\"spheres\":[" + spheres + "],\"cylinders\":[],\"lines\":[],\"triangles\":[],\"texts\":[" + texts +
         "],\"models\":[]}]}";
  return out;
}

double fitFormationYaw(const std::vector<Eigen::Vector2d>& offsets_m, const std::vector<Eigen::Vector2d>& relative_m) {
  double cross = 0, dot = 0;
  for (std::size_t k = 0; k < offsets_m.size() && k < relative_m.size(); ++k) {
    cross += offsets_m[k].x() * relative_m[k].y() - offsets_m[k].y() * relative_m[k].x();
    dot += offsets_m[k].dot(relative_m[k]);
  }
  return std::atan2(cross, dot);
}

std::string formationSceneJson(const glint::formation_t& f, const glint::truth_t& t) {
  const auto n_truth = static_cast<std::size_t>(std::max(0, t.num_agents));
  const auto n_shape = static_cast<std::size_t>(std::max(0, f.num_agents));
  if (t.agent_id.size() < n_truth || t.position_m.size() < n_truth || f.agent_id.size() < n_shape ||
      f.offset_m.size() < n_shape)
    return "";
  std::map<int, std::vector<double>> truth;
  for (std::size_t k = 0; k < n_truth; ++k)
    if (t.position_m[k].size() >= 3) truth[t.agent_id[k]] = t.position_m[k];
  const auto leader = truth.find(f.leader_id);
  if (leader == truth.end()) return "";
  std::vector<Eigen::Vector2d> offsets, relative;
  for (std::size_t k = 0; k < n_shape; ++k) {
    const auto it = truth.find(f.agent_id[k]);
    if (it == truth.end() || it == leader || f.offset_m[k].size() < 3) continue;
    offsets.emplace_back(f.offset_m[k][0], f.offset_m[k][1]);
    relative.emplace_back(it->second[0] - leader->second[0], it->second[1] - leader->second[1]);
  }
  const double yaw = fitFormationYaw(offsets, relative);
  const double c = std::cos(yaw), s = std::sin(yaw);
  std::string spheres, texts;
  for (std::size_t k = 0; k < n_shape; ++k) {
    if (f.offset_m[k].size() < 3) continue;
    const double x = leader->second[0] + c * f.offset_m[k][0] - s * f.offset_m[k][1];
    const double y = leader->second[1] + s * f.offset_m[k][0] + c * f.offset_m[k][1];
    const double z = leader->second[2] + f.offset_m[k][2];
    if (!spheres.empty()) spheres += ',', texts += ',';
    spheres += "{\"pose\":{\"position\":";
    vector3(spheres, x, y, z);
    spheres += R"(,"orientation":{"x":0,"y":0,"z":0,"w":1}},"size":{"x":0.3,"y":0.3,"z":0.05},"color":{"r":0.2,"g":0.4,"b":1,"a":0.35}})";
    texts += "{\"pose\":{\"position\":";
    vector3(texts, x, y, z - 0.2);
    texts += R"(,"orientation":{"x":0,"y":0,"z":0,"w":1}},"billboard":true,"font_size":12,"scale_invariant":true,"color":{"r":0.2,"g":0.4,"b":1,"a":1},"text":"target )" +
             std::to_string(f.agent_id[k]) + "\"}";
  }
  std::string out = "{\"deletions\":[],\"entities\":[{\"timestamp\":";
  time(out, t.utime);
  out += ",\"frame_id\":\"world\",\"id\":\"formation\",\"lifetime\":{\"sec\":0,\"nsec\":0},\"frame_locked\":false,"
         "\"metadata\":[{\"key\":\"leader\",\"value\":\"" + std::to_string(f.leader_id) +
         "\"}],\"arrows\":[],\"cubes\":[],\"spheres\":[" + spheres +
         "],\"cylinders\":[],\"lines\":[],\"triangles\":[],\"texts\":[" + texts + "],\"models\":[]}]}";
  return out;
}

}  // namespace glint::exporter

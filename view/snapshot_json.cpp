#include "view/snapshot_json.hpp"

#include <nlohmann/json.hpp>

#include <cmath>

namespace glint::view {

namespace {
using nlohmann::json;

// Rounded so the page gets short numbers (1 mm, 1 mrad); NaN/inf as null.
json num(double v, double quantum = 1e-3) {
  if (!std::isfinite(v)) return nullptr;
  const double per_unit = std::round(1.0 / quantum);  // 1000: the nearest double to the decimal
  return std::round(v * per_unit) / per_unit;
}
json vec(const Vec3& v) { return json::array({num(v[0]), num(v[1]), num(v[2])}); }
json ellipse(const Ellipse& e) {
  if (!e.ok) return nullptr;
  return {{"a", num(e.semi_major_m)}, {"b", num(e.semi_minor_m)}, {"angle", num(e.angle_rad)}};
}
template <class T, class F>
json opt(const std::optional<T>& o, F f) {
  return o ? f(*o) : json(nullptr);
}

json estimateJson(const EstimateView& e) {
  return {{"target", e.target_id},
          {"source", e.source},
          {"sources", e.sources},
          {"valid", e.valid},
          {"stale", e.stale},
          {"p_L", vec(e.p_L)},
          {"yaw_L", num(e.yaw_L_rad)},
          {"sigma_z", num(e.sigma_z_m)},
          {"ellipse_L", ellipse(e.ellipse_L)},
          {"p_W", opt(e.p_W, vec)},
          {"ellipse_W", opt(e.ellipse_W, ellipse)},
          {"ellipse_xz_W", opt(e.ellipse_xz_W, ellipse)},
          {"error_m", opt(e.error_m, [](double v) { return num(v); })},
          {"yaw_error", opt(e.yaw_error_rad, [](double v) { return num(v); })},
          {"measurements", e.num_measurements},
          {"primary", e.primary},
          {"age_s", num(e.age_s)}};
}
}  // namespace

std::string snapshotJson(const Snapshot& s, const std::string& extra_json, int observer) {
  json j;
  // An update (full false) carries the trails', series' and heartbeat table's news only, under
  // other names (trail_new, series_new, health_changed): the page merges them into what it kept.
  j["full"] = s.full;
  j["epoch"] = s.epoch;
  j["trail_points"] = s.trail_points;
  j["series_points"] = s.series_points;
  j["health_newest_wall_utime"] = s.newest_status_wall_utime;
  j["heartbeat_silent_s"] = s.heartbeat_silent_s;
  j["revision"] = s.revision;
  j["now_utime"] = s.now_utime;
  j["has_truth"] = s.has_truth;
  j["leader_id"] = s.leader_id;
  j["formation_error_m"] = opt(s.formation_error_m, [](double v) { return num(v); });
  j["ignored"] = s.ignored;
  j["time_rebases"] = s.time_rebases;
  json aircraft = json::array();
  for (const auto& a : s.aircraft) {
    json trail = json::array();
    for (const auto& p : a.trail_m) trail.push_back(json::array({num(p[0], 1e-2), num(p[1], 1e-2), num(p[2], 1e-2)}));
    aircraft.push_back({{"id", a.id},
                        {"p", vec(a.truth.position_m)},
                        {"v", vec(a.truth.vel_mps)},
                        {"yaw", num(a.truth.yaw_rad)},
                        {"frame_yaw", num(a.truth.frame_yaw_rad)},
                        {s.full ? "trail" : "trail_new", trail},
                        {"target", opt(a.target_m, vec)},
                        {"formation_error_m", opt(a.formation_error_m, [](double v) { return num(v); })},
                        {"stale_by", a.stale_by},
                        {"lost", a.lost}});
  }
  j["aircraft"] = aircraft;
  json observers = json::array();
  for (const auto& o : s.observers) {
    json est = json::array();
    if (observer < 0 || o.id == observer)
      for (const auto& e : o.estimates) est.push_back(estimateJson(e));
    observers.push_back({{"id", o.id},
                         {"utime", o.utime},
                         {"age_s", num(o.age_s)},
                         {"silent", o.silent},
                         {"mean_error_m", opt(o.mean_error_m, [](double v) { return num(v); })},
                         {"estimates", est}});
  }
  j["observers"] = observers;
  json health = json::array();
  for (const auto& h : s.health)
    health.push_back({{"channel", h.channel},
                      {"process", h.process},
                      {"id", h.sender_id},
                      {"state", h.state},
                      {"uptime_s", num(h.uptime_s, 0.1)},
                      {"rx_hz", num(h.receive_rate_hz, 0.1)},
                      {"tx_hz", num(h.publish_rate_hz, 0.1)},
                      {"received", h.received},
                      {"published", h.published},
                      {"decode_errors", h.decode_errors},
                      {"rejected", h.rejected},
                      {"dropped", h.dropped},
                      {"age_s", num(h.age_s, 0.1)},
                      {"wall_utime", h.wall_utime},
                      {"silent", h.silent},
                      {"lost", h.lost},
                      {"detail", h.detail}});
  j[s.full ? "health" : "health_changed"] = health;
  json rates = json::array();
  for (const auto& r : s.rates)
    rates.push_back({{"channel", r.channel}, {"hz", num(r.rate_hz, 0.1)}, {"nominal_hz", num(r.nominal_hz, 0.1)}});
  j["rates"] = rates;
  json t = json::array(), fe = json::array(), rel = json::object();
  for (std::size_t k = 0; k < s.series.size(); ++k) {
    const auto& p = s.series[k];
    t.push_back(num(p.t_s, 1e-2));
    fe.push_back(opt(p.formation_error_m, [](double v) { return num(v); }));
    for (const auto& [id, err] : p.rel_error_m) {
      auto& column = rel[std::to_string(id)];
      if (column.is_null()) column = json::array();
      while (column.size() < k) column.push_back(nullptr);  // an observer that joined late
      column.push_back(num(err));
    }
  }
  for (auto& [id, column] : rel.items())
    while (column.size() < s.series.size()) column.push_back(nullptr);
  j[s.full ? "series" : "series_new"] = {{"t_s", t}, {"formation_error_m", fe}, {"rel_error_m", rel}};
  if (!extra_json.empty()) {
    const json extra = json::parse(extra_json, nullptr, /*allow_exceptions=*/false);
    if (extra.is_object())
      for (auto& [k, v] : extra.items()) j[k] = v;
  }
  // Strings from the bus (process names, details) may hold invalid UTF-8: replace, never throw.
  return j.dump(-1, ' ', false, json::error_handler_t::replace);
}

}  // namespace glint::view

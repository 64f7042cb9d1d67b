// glint-eval's per-phase section: the phases read from a run's faults.json (written by
// glint-launch from the scenario's `phases:`), and the figures as summary.json's "phases" and as
// lines of the printed summary. Header-only, for eval_main.cpp.
#pragma once

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "swarm/phase_eval.hpp"

namespace glint::eval {

// The phases of path (a faults.json: {"phases": [{"name", "from_s", "to_s"}, ...]}), in seconds of
// message time, shifted to the run's origin t0. Throws std::runtime_error naming what is wrong.
inline std::vector<PhaseSpan> readPhases(const std::string& path, int64_t t0_utime) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read the phases file " + path);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const std::exception& e) {
    throw std::runtime_error(path + ": not JSON: " + e.what());
  }
  std::vector<PhaseSpan> out;
  if (!j.is_object() || !j.contains("phases")) return out;
  if (!j["phases"].is_array() || j["phases"].size() > 1000) throw std::runtime_error(path + ": phases: expected a list");
  for (const auto& p : j["phases"]) {
    if (!p.is_object() || !p.contains("name") || !p["name"].is_string() || !p.contains("from_s") ||
        !p["from_s"].is_number() || !p.contains("to_s") || !p["to_s"].is_number())
      throw std::runtime_error(path + ": phases: expected {name, from_s, to_s}");
    const double a = p["from_s"].get<double>(), b = p["to_s"].get<double>();
    if (!std::isfinite(a) || !std::isfinite(b) || a < 0 || b <= a || b > 86400)
      throw std::runtime_error(path + ": phase " + p["name"].get<std::string>() + ": needs 0 <= from_s < to_s <= 86400");
    out.push_back({p["name"].get<std::string>(), a - t0_utime * 1e-6, b - t0_utime * 1e-6});
  }
  return out;
}

inline nlohmann::json phasesJson(const std::vector<PhaseFigures>& figures) {
  const auto opt = [](const std::optional<double>& v) {
    return v && std::isfinite(*v) ? nlohmann::json(*v) : nlohmann::json(nullptr);
  };
  nlohmann::json out = nlohmann::json::array();
  for (const auto& f : figures)
    out.push_back({{"name", f.span.name},
                   {"from_s", f.span.from_s},
                   {"to_s", f.span.to_s},
                   {"relative_error_m", opt(f.rel_err_mean_m)},
                   {"heading_error_deg", opt(f.heading_err_mean_deg)},
                   {"formation_error_m", {{"mean", opt(f.formation_err_mean_m)}, {"max", opt(f.formation_err_max_m)},
                                          {"last_second", opt(f.formation_err_end_m)}, {"before", opt(f.formation_err_before_m)}}},
                   {"follower_hover_fraction", f.hover_fraction},
                   {"all_followers_hovering_after_s", opt(f.all_hovering_after_s)},
                   {"followers_following_after_end_s", opt(f.following_after_s)},
                   {"formation_resumed_after_end_s", opt(f.formation_resumed_after_s)}});
  return out;
}

inline void printPhases(const std::vector<PhaseFigures>& figures) {
  const auto show = [](const std::optional<double>& v, const char* fmt) {
    char b[32];
    if (!v) return std::string("-");
    std::snprintf(b, sizeof(b), fmt, *v);
    return std::string(b);
  };
  for (const auto& f : figures)
    std::printf("  phase %-14s %5.1f-%5.1f s: relative %s m, formation %s m (max %s), hovering %.0f%%%s%s%s\n",
                f.span.name.c_str(), f.span.from_s, f.span.to_s, show(f.rel_err_mean_m, "%.3f").c_str(),
                show(f.formation_err_mean_m, "%.3f").c_str(), show(f.formation_err_max_m, "%.3f").c_str(),
                100.0 * f.hover_fraction,
                f.all_hovering_after_s ? (", all hovering after " + show(f.all_hovering_after_s, "%.1f") + " s").c_str() : "",
                f.following_after_s ? (", following " + show(f.following_after_s, "%.1f") + " s after").c_str() : "",
                f.formation_resumed_after_s ? (", formation back " + show(f.formation_resumed_after_s, "%.1f") + " s after").c_str() : "");
}

}  // namespace glint::eval

// glint-eval's files (swarm/eval_main.cpp): the CSV tables, summary.json, and the PNG plots made
// by scripts/plot_run.py through runtime::ChildProcess.
#pragma once

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "swarm/eval.hpp"

namespace glint::eval {

// Numbers for JSON (null when missing or not finite) and for text (empty when not finite).
inline 
// Output helpers

nlohmann::json opt(const std::optional<double>& v) { return v && std::isfinite(*v) ? nlohmann::json(*v) : nlohmann::json(nullptr); }
inline nlohmann::json vec3(const Eigen::Vector3d& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); }

inline std::string num(double v, int decimals = 4) {
  if (!std::isfinite(v)) return "";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

void writeJson(const std::filesystem::path& path, const nlohmann::json& j);
void writeRelativeErrorCsv(const RunReport& report, const std::filesystem::path& out_dir);
void writeConsistencyCsv(const RunReport& report, const std::filesystem::path& out_dir);
void writeErrorsOverTimeCsv(const RunReport& report, const EvalParams& params, const std::filesystem::path& out_dir);
void writeFormationAndTrajectoryCsv(const RunReport& report, const TruthTrack& truth, int64_t t0_utime,
                                    const std::filesystem::path& out_dir);
// PNG plots; the ones made are listed in summary.json (written again). Warnings, never an error.
void writePlots(const std::filesystem::path& out_dir, nlohmann::json& summary);

}  // namespace glint::eval

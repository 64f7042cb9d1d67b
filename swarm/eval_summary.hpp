// glint-eval's summary.json (swarm/eval_main.cpp): the figures of the run report, what the log
// held besides (counts, decode errors, heartbeats, the devices), the launcher's files
// (processes.json, restarts.json, recorder.json) and, for a run with faults, the phases.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "swarm/eval.hpp"
#include "swarm/eval_log.hpp"
#include "swarm/phase_report.hpp"

namespace glint::eval {

// Where summary.json's facts about the run come from besides the log's messages.
struct SummarySources {
  std::string log_path;        // the log (recorder.json is read beside it)
  std::string processes_path;  // glint-launch's processes.json ("" none)
  std::string restarts_path;   // glint-launch's restarts.json ("" or missing: none)
  std::string scenario_name;
};


// The headline figures of the primary source (fused if present, else uwb).
struct Headline {
  std::optional<double> rel_mean, rel_after, heading_mean, heading_after;
};
Headline headline(const RunReport& report);

nlohmann::json summaryJson(const RunReport& report, const TruthTrack& truth, const LogContents& log,
                           const EvalParams& params, const SummarySources& options);
// summary.json's "phases": the figures per phase of the run's faults.json.
std::vector<PhaseFigures> addPhases(const RunReport& report, LogContents& log, int64_t t0_utime,
                                    const std::string& phases_path, nlohmann::json& summary);

}  // namespace glint::eval

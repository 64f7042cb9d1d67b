// glint-eval LOG [--out DIR] [--processes FILE] [--scenario-name NAME] [--swarm-key FILE] [--no-plots] [--tolerate-corrupt]
//
// The offline evaluation of a recorded run (paper 001, Sec. IV): reads an lcm-logger log
// (TRUTH, REL_POSE_<i>, FORMATION, STATUS_*), computes the relative localization error (Eq. 33),
// the relative heading error, the formation control error (Eq. 34), the convergence time and the
// per-source, per-axis mean absolute errors (swarm/eval.hpp), and writes into DIR (default: the
// log's folder) summary.json, relative_error.csv, errors_over_time.csv, formation_error.csv,
// trajectories.csv and, unless --no-plots, PNG plots made by scripts/plot_run.py.
//
// Message time only: t_s = utime * 1e-6 - the first TRUTH utime. A message that fails to decode
// is counted (per channel, in summary.json) and skipped. With --swarm-key only signed messages
// count (runtime/signing.hpp): what a process without the key put on the bus is refused.
//
// Exit codes: 0 written (plots may have been skipped with a warning), 1 the log cannot be
// evaluated (unreadable, no TRUTH), 2 bad usage or an output that cannot be written, 3 written,
// but corrupt records or undecodable messages had to be skipped (a damaged or tampered log
// scores only what is left; --tolerate-corrupt accepts that with exit 0). A last record cut off (a
// logger stopped mid-write) is a truncated tail, not corruption: a warning, summary.json's
// truncated_tail_bytes, exit 0.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "runtime/cli_checks.hpp"
#include "swarm/eval.hpp"
#include "swarm/eval_log.hpp"
#include "swarm/eval_output.hpp"
#include "swarm/eval_summary.hpp"
#include "swarm/phase_report.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
namespace ev = glint::eval;

namespace {

using ev::Headline;
using ev::LogContents;
using ev::num;
using ev::writeJson;
using ev::writePlots;


struct Options {
  std::string log_path;
  std::string out_dir;
  std::string processes_path;
  std::string scenario_name;
  bool no_plots = false;
  bool tolerate_corrupt = false;
  std::string swarm_key_path;  // empty: every message counts
  std::string permissions_path;  // identities: count only what permitted identities signed
  std::string phases_path;     // a run's faults.json: figures per phase
  std::string restarts_path;   // glint-launch's restarts.json (default: beside --processes)
};

// ---------------------------------------------------------------------------------------------

// glint-launch's restarts.json: --restarts, else beside --processes ("" if neither).
std::string restartsPath(const Options& options) {
  if (!options.restarts_path.empty() || options.processes_path.empty()) return options.restarts_path;
  return (fs::path(options.processes_path).parent_path() / "restarts.json").string();
}

std::string showOpt(const std::optional<double>& v, const char* unit, int decimals = 3) {
  return v ? num(*v, decimals) + " " + unit : std::string("-");
}

void printSummary(const ev::RunReport& report, const json& summary, const fs::path& out_dir) {
  const Headline h = headline(report);
  std::printf("glint-eval: %s, %zu agents, %.1f s, %zu estimates (%s)\n", summary["scenario"].get<std::string>().c_str(),
              summary["agent_ids"].size(), summary["duration_s"].get<double>(), report.errors.size(),
              report.has_primary ? ev::sourceName(report.primary) : "no estimates");
  std::printf("  convergence time   %s\n", showOpt(report.convergence_time_s, "s", 1).c_str());
  std::printf("  relative error     mean %s, after convergence %s\n", showOpt(h.rel_mean, "m").c_str(),
              showOpt(h.rel_after, "m").c_str());
  std::printf("  heading error      mean %s, after convergence %s\n", showOpt(h.heading_mean, "deg", 1).c_str(),
              showOpt(h.heading_after, "deg", 1).c_str());
  std::printf("  formation error    mean %s, after convergence %s\n", showOpt(report.formation_err_mean_m, "m").c_str(),
              showOpt(report.formation_err_after_m, "m").c_str());
  if (const json& r = summary["estimator_rates"]; !r["min"].is_null())
    std::printf("  estimator rates    min %.1f %%, mean %.1f %% of one estimate per own broadcast\n",
                100 * r["min"].get<double>(), 100 * r["mean"].get<double>());
  if (const json& d = summary["dataset"]; !d.is_null())
    std::printf("  dataset            %s, %s, heights %s\n", d["format"].get<std::string>().c_str(),
                d["odometry"].get<std::string>().c_str(), d["heights"].get<std::string>().c_str());
  for (const json& p : summary["per_pair"]["pairs"]) {
    const auto show = [](const json& v) { return v.is_null() ? std::string("-") : num(v.get<double>(), 3); };
    std::printf("  pair %d->%d          median %s m, second half %s m, heading median %s deg (%d estimates)\n",
                p["observer"].get<int>(), p["target"].get<int>(), show(p["relative_error_median_m"]).c_str(),
                show(p["relative_error_median_second_half_m"]).c_str(), show(p["heading_error_median_deg"]).c_str(),
                p["estimates"].get<int>());
  }
  const json& rr = summary["robust_ranges"];
  if (rr["joint_ranges"].get<long long>() + rr["pairwise_ranges"].get<long long>() > 0)
    std::printf("  outlier ranges     %lld/%lld down-weighted (joint), %lld/%lld gated (pairwise)\n",
                rr["joint_downweighted"].get<long long>(), rr["joint_ranges"].get<long long>(),
                rr["pairwise_gated"].get<long long>(), rr["pairwise_ranges"].get<long long>());
  const int64_t decode_total = summary["decode_errors"]["total"].get<int64_t>();
  if (decode_total > 0) std::printf("  decode errors      %lld (skipped)\n", static_cast<long long>(decode_total));
  std::printf("  written to %s\n", out_dir.c_str());
}

int run(const Options& options) {
  LogContents log;
  std::string error;
  if (!readLog(options.log_path, log, error, options.swarm_key_path, options.permissions_path, fs::exists(restartsPath(options)))) {
    std::fprintf(stderr, "glint-eval: %s\n", error.c_str());
    return 1;
  }
  int64_t undecodable = 0;
  for (const auto& [channel, n] : log.decode_errors) undecodable += n;
  const bool skipped = log.corrupt_records > 0 || undecodable > 0;
  // A last record cut off (a logger stopped mid-write) loses only that record: a warning, exit 0.
  if (log.truncated_tail_bytes > 0)
    std::fprintf(stderr, "glint-eval: warning: %s ends with a truncated record (%lld bytes, ignored)\n",
                 options.log_path.c_str(), static_cast<long long>(log.truncated_tail_bytes));
  if (skipped)
    std::fprintf(stderr, "glint-eval: %s: skipped %lld corrupt records and %lld undecodable messages%s\n",
                 options.log_path.c_str(), static_cast<long long>(log.corrupt_records),
                 static_cast<long long>(undecodable),
                 options.tolerate_corrupt ? " (tolerated)" : "; the figures cover only the rest (exit 3; --tolerate-corrupt accepts it)");
  if (log.truth.empty()) {
    std::fprintf(stderr, "glint-eval: %s holds no decodable TRUTH message (%lld events): nothing to evaluate against\n",
                 options.log_path.c_str(), static_cast<long long>(log.events));
    return 1;
  }
  const ev::TruthTrack truth(std::move(log.truth));
  const int64_t t0_utime = truth.firstUtime();
  const ev::EvalParams params;
  const ev::RunReport report = ev::evaluateRun(truth, log.estimates, log.shapes, t0_utime, params);

  fs::path out_dir = options.out_dir.empty() ? fs::path(options.log_path).parent_path() : fs::path(options.out_dir);
  if (out_dir.empty()) out_dir = ".";
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) {
    std::fprintf(stderr, "glint-eval: cannot create %s: %s\n", out_dir.c_str(), ec.message().c_str());
    return 2;
  }
  json summary;
  std::vector<ev::PhaseFigures> phases;
  try {
    writeRelativeErrorCsv(report, out_dir);
    writeConsistencyCsv(report, out_dir);
    writeErrorsOverTimeCsv(report, params, out_dir);
    writeFormationAndTrajectoryCsv(report, truth, t0_utime, out_dir);
    summary = ev::summaryJson(report, truth, log, params, ev::SummarySources{options.log_path, options.processes_path, restartsPath(options), options.scenario_name});
    if (!options.phases_path.empty()) phases = addPhases(report, log, t0_utime, options.phases_path, summary);
    writeJson(out_dir / "summary.json", summary);
    if (!options.no_plots) writePlots(out_dir, summary);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "glint-eval: %s\n", e.what());
    return 2;
  }
  printSummary(report, summary, out_dir);
  ev::printPhases(phases);
  return skipped && !options.tolerate_corrupt ? 3 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  CLI::App app{"glint-eval: relative localization, heading and formation errors of a recorded run"};
  app.add_option("LOG", options.log_path, "LCM log written by lcm-logger")->required();
  app.add_option("--out", options.out_dir, "output folder (default: the log's folder)");
  app.add_option("--processes", options.processes_path,
                 "JSON {\"started\": N, \"crashed\": M, \"names\": [...]} from the launcher");
  app.add_option("--scenario-name", options.scenario_name, "scenario name for summary.json");
  app.add_option("--restarts", options.restarts_path, "glint-launch's restarts.json (default: beside --processes)");
  auto* key = app.add_option("--swarm-key", options.swarm_key_path, "the swarm key: count only messages signed with it");
  app.add_option("--permissions", options.permissions_path,
                 "a glint-keys permissions file: count only messages its identities signed on channels they may publish")
      ->excludes(key);
  app.add_option("--phases", options.phases_path, "a run's faults.json (glint-launch): figures per phase");
  app.add_flag("--no-plots", options.no_plots, "write JSON and CSV only");
  app.add_flag("--tolerate-corrupt", options.tolerate_corrupt,
               "exit 0 even when corrupt records or undecodable messages were skipped (default: exit 3)");
  if (const int code = glint::runtime::cli::parse(app, argc, argv); code >= 0) return code;
  try {
    return run(options);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "glint-eval: %s\n", e.what());
    return 2;
  }
}

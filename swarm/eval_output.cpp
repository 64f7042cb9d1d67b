#include "swarm/eval_output.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>
#include <nlohmann/json.hpp>

#include "geometry/line_of_sight.hpp"
#include "runtime/child_process.hpp"
#include "runtime/data_dir.hpp"
#include "swarm/consistency.hpp"
#include "swarm/eval.hpp"

#ifndef GLINT_SCRIPTS_DIR
#define GLINT_SCRIPTS_DIR "scripts"
#endif

namespace fs = std::filesystem;
using nlohmann::json;
namespace ev = glint::eval;

namespace glint::eval {

namespace {


class CsvFile {
 public:
  CsvFile(const fs::path& path, const std::string& header) : path_(path), out_(path) {
    if (!out_) throw std::runtime_error("cannot write " + path.string());
    out_ << header << '\n';
  }
  std::ofstream& out() { return out_; }
  void close() {
    out_.close();
    if (!out_) throw std::runtime_error("error writing " + path_.string());
  }

 private:
  fs::path path_;
  std::ofstream out_;
};

// Runs argv (searched on PATH) and waits (at most 10 minutes); the exit code (127: it could not
// start), or -1 if it was killed or timed out. quiet: its output to /dev/null, else to ours.
int runProgram(const std::vector<std::string>& args, bool quiet) {
  try {
    glint::runtime::ChildProcess child(args, quiet ? "/dev/null" : "");
    const int code = child.waitExit(std::chrono::minutes(10));
    return code < 0 ? -1 : code;
  } catch (const std::exception&) {
    return -1;
  }
}

// A Python 3 with matplotlib and numpy: $GLINT_PYTHON, else python3 on PATH, else /usr/bin/python3
// (a pyenv or venv python3 on PATH often lacks Debian's python3-matplotlib).
std::optional<std::string> findPython() {
  std::vector<std::string> candidates;
  if (const char* env = std::getenv("GLINT_PYTHON"); env && *env) candidates.emplace_back(env);
  candidates.emplace_back("python3");
  candidates.emplace_back("/usr/bin/python3");
  for (const auto& py : candidates) {
    if (runProgram({py, "-c", "import matplotlib, numpy"}, true) == 0) return py;
  }
  return std::nullopt;
}

fs::path scriptsDir() {
  return glint::runtime::dataDir("GLINT_SCRIPTS_DIR", "scripts", GLINT_SCRIPTS_DIR);
}

}  // namespace


void writeJson(const fs::path& path, const json& j) {
  std::ofstream out(path);
  out << j.dump(2) << '\n';
  out.close();
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

// --- relative_error.csv: every evaluated estimate, long format (errors in W, Eq. 33).
void writeRelativeErrorCsv(const ev::RunReport& report, const fs::path& out_dir) {
  std::vector<const ev::EstimateError*> rows;
  for (const auto& e : report.errors) rows.push_back(&e);
  std::stable_sort(rows.begin(), rows.end(), [](const auto* a, const auto* b) {
    return std::tie(a->t_s, a->observer, a->target) < std::tie(b->t_s, b->observer, b->target);
  });
  CsvFile csv(out_dir / "relative_error.csv", "t_s,observer,target,source,err_x,err_y,err_z,err_norm_m,heading_err_deg");
  for (const auto* e : rows) {
    csv.out() << num(e->t_s, 3) << ',' << e->observer << ',' << e->target << ',' << ev::sourceName(e->source) << ','
              << num(e->err_world_m.x()) << ',' << num(e->err_world_m.y()) << ',' << num(e->err_world_m.z()) << ','
              << num(e->err_norm_m) << ',' << num(e->heading_err_deg, 3) << '\n';
  }
  csv.close();
}

// --- consistency.csv: every estimate with a covariance, its error and standard deviations in the
// line-of-sight frame (depth, lateral, up; swarm/camera_match.hpp) and its NEES.
void writeConsistencyCsv(const ev::RunReport& report, const fs::path& out_dir) {
  CsvFile csv(out_dir / "consistency.csv",
              "t_s,observer,target,source,range_m,e_depth,e_lat,e_up,sd_depth,sd_lat,sd_up,nees");
  for (const auto& e : report.errors) {
    if (!e.has_cov) continue;
    const auto eps = ev::positionNees(e.err_local_m, e.cov_m2);
    const Eigen::Matrix3d F = glint::geometry::lineOfSightBasis(e.true_local_m);
    const Eigen::Vector3d el = F.transpose() * e.err_local_m;
    const Eigen::Vector3d sd = (F.transpose() * e.cov_m2 * F).diagonal().cwiseMax(0.0).cwiseSqrt();
    csv.out() << num(e.t_s, 3) << ',' << e.observer << ',' << e.target << ',' << ev::sourceName(e.source) << ','
              << num(e.true_local_m.norm()) << ',' << num(el.x()) << ',' << num(el.y()) << ',' << num(el.z()) << ','
              << num(sd.x()) << ',' << num(sd.y()) << ',' << num(sd.z()) << ',' << (eps ? num(*eps) : "") << '\n';
  }
  csv.close();
}

// --- errors_over_time.csv: the primary source's per-time means on the 0.1 s grid, with the
// formation error of the TRUTH samples in each bin.
void writeErrorsOverTimeCsv(const ev::RunReport& report, const ev::EvalParams& params, const fs::path& out_dir) {
  struct Row {
    std::optional<double> rel, ma, heading;
    int pairs = 0, formation_n = 0;
    double formation_sum = 0.0;
  };
  std::map<long long, Row> grid;
  if (report.has_primary) {
    const auto& src = report.sources.at(report.primary);
    for (std::size_t k = 0; k < src.bins.size(); ++k) {
      Row& row = grid[std::llround(src.bins[k].t_s / params.bin_s)];
      row.rel = src.bins[k].rel_err_m;
      row.ma = src.rel_err_ma_m[k];
      row.heading = src.bins[k].heading_err_deg;
      row.pairs = src.bins[k].num_pairs;
    }
  }
  for (std::size_t k = 0; k < report.formation.t_s.size(); ++k) {
    Row& row = grid[std::llround(report.formation.t_s[k] / params.bin_s)];
    row.formation_sum += report.formation.mean_err_m[k];
    ++row.formation_n;
  }
  CsvFile csv(out_dir / "errors_over_time.csv",
              "t_s,rel_err_mean_m,rel_err_ma2s_m,heading_err_mean_deg,formation_err_m,num_pairs");
  for (const auto& [key, row] : grid) {
    csv.out() << num(static_cast<double>(key) * params.bin_s, 1) << ',' << (row.rel ? num(*row.rel) : "") << ','
              << (row.ma ? num(*row.ma) : "") << ',' << (row.heading ? num(*row.heading, 3) : "") << ','
              << (row.formation_n ? num(row.formation_sum / row.formation_n) : "") << ',' << row.pairs << '\n';
  }
  csv.close();
}

// --- formation_error.csv (Eq. 34 per follower at every TRUTH sample) and trajectories.csv
// (TRUTH positions in W).
void writeFormationAndTrajectoryCsv(const ev::RunReport& report, const ev::TruthTrack& truth, int64_t t0_utime,
                                    const fs::path& out_dir) {
  CsvFile formation(out_dir / "formation_error.csv", "t_s,id,err_m");
  for (std::size_t k = 0; k < report.formation.t_s.size(); ++k) {
    for (const auto& [id, err_m] : report.formation.err_m[k])
      formation.out() << num(report.formation.t_s[k], 3) << ',' << id << ',' << num(err_m) << '\n';
  }
  formation.close();
  CsvFile csv(out_dir / "trajectories.csv", "t_s,id,x,y,z,yaw_rad");
  for (const auto& sample : truth.samples()) {
    const std::string t = num(static_cast<double>(sample.utime - t0_utime) / 1e6, 3);
    for (const auto& [id, a] : sample.agents) {
      csv.out() << t << ',' << id << ',' << num(a.position_m.x()) << ',' << num(a.position_m.y()) << ','
                << num(a.position_m.z()) << ',' << num(a.yaw_rad) << '\n';
    }
  }
  csv.close();
}

// PNG plots by scripts/plot_run.py; the ones made are listed in summary.json (written again).
void writePlots(const fs::path& out_dir, json& summary) {
  static const char* const kPlots[] = {"trajectories.png", "relative_error.png", "formation_error.png",
                                       "errors_over_time.png"};
  std::error_code ec;
  for (const char* png : kPlots) fs::remove(out_dir / png, ec);  // no stale plots of an earlier run
  const fs::path script = scriptsDir() / "plot_run.py";
  const auto python = fs::exists(script) ? findPython() : std::nullopt;
  if (!fs::exists(script)) {
    std::fprintf(stderr, "glint-eval: warning: %s not found (set GLINT_SCRIPTS_DIR): no plots\n", script.c_str());
    return;
  }
  if (!python) {
    std::fprintf(stderr,
                 "glint-eval: warning: no python3 with matplotlib and numpy (apt-get install python3-matplotlib "
                 "python3-numpy, or set GLINT_PYTHON): no plots; JSON and CSV written\n");
    return;
  }
  const int rc = runProgram({*python, script.string(), out_dir.string()}, false);
  if (rc != 0) std::fprintf(stderr, "glint-eval: warning: %s exited with %d: plots may be missing\n", script.c_str(), rc);
  json plots = json::array();
  for (const char* png : kPlots) {
    if (fs::exists(out_dir / png)) plots.push_back(png);
  }
  summary["plots"] = plots;
  writeJson(out_dir / "summary.json", summary);
}

}  // namespace glint::eval

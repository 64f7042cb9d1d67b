// glint (BSD-3-Clause): CSV front ends of the estimator tools.
#include "estimator/csv_io.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <istream>
#include <map>
#include <ostream>

#include "sanity/bounds.hpp"
#include "sanity/time_gate.hpp"

namespace glint::estimator {

std::vector<std::string> splitCsvLine(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  auto push = [&]() {
    size_t b = cur.find_first_not_of(" \t\r");
    size_t e = cur.find_last_not_of(" \t\r");
    out.push_back(b == std::string::npos ? std::string() : cur.substr(b, e - b + 1));
    cur.clear();
  };
  for (char ch : line) {
    if (ch == ',') push(); else cur.push_back(ch);
  }
  push();
  return out;
}

std::optional<double> parseNumber(const std::string& field) {
  if (field.empty()) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(field.c_str(), &end);
  if (end == field.c_str() || *end != '\0') return std::nullopt;
  return v;
}

namespace {

std::string fmt(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

}  // namespace

int runTrilaterateCsv(std::istream& in, std::ostream& out, std::ostream& err,
                      const TrilaterationOptions& options, int* without_position) {
  if (without_position) *without_position = 0;
  out << "case,x,y,z,status\n";
  struct Case {
    std::string name;
    std::vector<Eigen::Vector3d> anchors;
    std::vector<double> ranges;
    bool bad = false;
  };
  int written = 0;
  std::optional<Case> cur;
  auto flush = [&]() {
    if (!cur) return;
    TrilaterationResult r;
    bool inconsistent = false;
    if (cur->bad) {
      r.status = TrilaterationStatus::kInvalid;
    } else {
      r = trilaterate(cur->anchors, cur->ranges, options);
      if (r.status != TrilaterationStatus::kOk) err << "case " << cur->name << ": " << toString(r.status)
                                                   << ": " << r.reason << "\n";
    }
    // The solver itself flags ranges no point fits (RMS residual, kInconsistent); on top, the tool's
    // gate on the largest single residual.
    const bool solved = r.status == TrilaterationStatus::kOk || r.status == TrilaterationStatus::kAmbiguous ||
                        r.status == TrilaterationStatus::kInconsistent;
    inconsistent = r.status == TrilaterationStatus::kInconsistent;
    if (solved && !inconsistent) {
      double worst = 0.0;
      for (std::size_t k = 0; k < cur->anchors.size(); ++k)
        worst = std::max(worst, std::abs((r.p_m - cur->anchors[k]).norm() - cur->ranges[k]));
      if (!(worst <= options.residual_gate_sigmas * options.range_sigma_m)) {
        inconsistent = true;
        err << "case " << cur->name << ": inconsistent: a range residual of " << worst << " m exceeds "
            << options.residual_gate_sigmas << " sigma (" << options.residual_gate_sigmas * options.range_sigma_m
            << " m)\n";
      }
    }
    out << cur->name << ",";
    if (solved)
      out << fmt(r.p_m.x()) << "," << fmt(r.p_m.y()) << "," << fmt(r.p_m.z());
    else
      out << ",,";
    out << "," << (inconsistent ? "inconsistent" : toString(r.status)) << "\n";
    if (without_position && (!solved || inconsistent)) ++*without_position;
    ++written;
    cur.reset();
  };
  std::string line;
  long lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    const auto f = splitCsvLine(line);
    if (f.size() == 1 && f[0].empty()) continue;
    if (lineno == 1 && !f.empty() && f[0] == "case") continue;  // header
    const std::string name = f[0];
    if (!cur || cur->name != name) {
      flush();
      cur = Case{name, {}, {}, false};
    }
    if (f.size() != 5) {
      err << "case " << name << ": line " << lineno << ": expected 5 fields, got " << f.size() << "\n";
      cur->bad = true;
      continue;
    }
    double v[4];
    bool ok = true;
    for (int k = 0; k < 4; ++k) {
      const auto x = parseNumber(f[k + 1]);
      if (!x) ok = false; else v[k] = *x;
    }
    if (!ok) {
      err << "case " << name << ": line " << lineno << ": unparsable number\n";
      cur->bad = true;
      continue;
    }
    cur->anchors.emplace_back(v[0], v[1], v[2]);
    cur->ranges.push_back(v[3]);
  }
  flush();
  return written;
}

namespace {

struct PoseColumns {
  std::map<std::string, size_t> idx;
  bool has(const std::string& k) const { return idx.count(k) > 0; }
};

// Parses one data row; false with a reason when a required field is not a number.
bool parsePoseRow(const std::vector<std::string>& f, const PoseColumns& cols, RangeStep* s,
                  std::string* reason) {
  auto get = [&](const char* k, double* v) {
    const size_t i = cols.idx.at(k);
    if (i >= f.size()) return false;
    const auto x = parseNumber(f[i]);
    if (!x) return false;
    *v = *x;
    return true;
  };
  const char* req[] = {"t", "vix", "viy", "viz", "vjx", "vjy", "vjz", "range"};
  double v[8];
  for (int k = 0; k < 8; ++k)
    if (!get(req[k], &v[k])) {
      *reason = std::string("field '") + req[k] + "' missing or not a number";
      return false;
    }
  s->t_s = v[0];
  s->v_i_mps = Eigen::Vector3d(v[1], v[2], v[3]);
  s->v_j_mps = Eigen::Vector3d(v[4], v[5], v[6]);
  s->range_m = v[7];
  s->z_i_m.reset();
  s->z_j_m.reset();
  double z;
  if (cols.has("zi") && get("zi", &z)) s->z_i_m = z;
  if (cols.has("zj") && get("zj", &z)) s->z_j_m = z;
  return true;
}

// Why a row's finite values are beyond what two aircraft can do (sanity/bounds.hpp), or "".
// Non-finite and non-positive values are the estimators' own checks (checkRangeStep).
const char* implausibleRow(const RangeStep& s) {
  auto beyond = [](double v, const sanity::Bound& b) { return std::isfinite(v) && !b.holds(v); };
  for (int a = 0; a < 3; ++a)
    if (beyond(s.v_i_mps[a], sanity::bounds::kSpeedMps) || beyond(s.v_j_mps[a], sanity::bounds::kSpeedMps))
      return "velocity beyond 50 m/s";
  if (beyond(s.range_m, sanity::bounds::kRangeM) && s.range_m > 0) return "range beyond 1000 m";
  if ((s.z_i_m && beyond(*s.z_i_m, sanity::bounds::kHeightM)) || (s.z_j_m && beyond(*s.z_j_m, sanity::bounds::kHeightM)))
    return "height out of [-10, 1000] m";
  return "";
}

bool readPoseHeader(std::istream& in, PoseColumns* cols, std::ostream* err) {
  std::string line;
  if (!std::getline(in, line)) {
    if (err) *err << "empty input: expected a header with t,vix,viy,viz,vjx,vjy,vjz,range\n";
    return false;
  }
  const auto f = splitCsvLine(line);
  for (size_t i = 0; i < f.size(); ++i) cols->idx[f[i]] = i;
  for (const char* k : {"t", "vix", "viy", "viz", "vjx", "vjy", "vjz", "range"})
    if (!cols->has(k)) {
      if (err) *err << "header lacks column '" << k << "'\n";
      return false;
    }
  return true;
}

}  // namespace

std::vector<RangeStep> readPoseCsv(std::istream& in) {
  std::vector<RangeStep> out;
  PoseColumns cols;
  if (!readPoseHeader(in, &cols, nullptr)) return out;
  std::string line, reason;
  while (std::getline(in, line)) {
    const auto f = splitCsvLine(line);
    if (f.size() == 1 && f[0].empty()) continue;
    RangeStep s;
    if (parsePoseRow(f, cols, &s, &reason)) out.push_back(s);
  }
  return out;
}

int runPoseCsv(std::istream& in, std::ostream& out, std::ostream& err, const std::string& kind,
               const PairwiseParams& params, int every) {
  const std::optional<EstimatorKind> known_kind = parseEstimatorKind(kind);
  std::unique_ptr<PairwiseEstimator> est = known_kind ? makePairwiseEstimator(*known_kind, params) : nullptr;
  if (!est) {
    err << "unknown estimator '" << kind << "' (aml|ekf)\n";
    return 2;
  }
  PoseColumns cols;
  if (!readPoseHeader(in, &cols, &err)) return 2;
  every = std::max(every, 1);
  out << "t,px,py,pz,yaw_deg,cost\n";
  auto emit = [&](const std::string& t) {
    const PoseEstimate e = est->estimate();
    out << t << ",";
    // An estimate beyond plausibility (sanity/bounds.hpp) is not printed as one.
    if (e.valid && e.p_m.allFinite() && std::isfinite(e.yaw_rad) && e.p_m.norm() <= sanity::bounds::kEstimateMaxM) {
      double yaw_deg = e.yaw_rad * 180.0 / M_PI;
      if (yaw_deg >= 360.0) yaw_deg -= 360.0;
      out << fmt(e.p_m.x()) << "," << fmt(e.p_m.y()) << "," << fmt(e.p_m.z()) << "," << fmt(yaw_deg)
          << "," << fmt(e.cost);
    } else {
      out << ",,,,";
    }
    out << "\n";
  };
  // One row with a wild time must not freeze the rest (the estimator wants increasing times):
  // the gate refuses it without taking its time; a real jump is taken after a few rows.
  sanity::TimeGate<int> gate;
  std::optional<double> last_t_s;  // of the last row the estimator took
  std::string line, pending_line, reason;
  std::vector<std::string> prev;
  long row = -1;  // data row index
  long lineno = 1;
  bool last_emitted = false;
  std::string last_t;
  long rejected = 0;
  while (std::getline(in, line)) {
    ++lineno;
    const auto f = splitCsvLine(line);
    if (f.size() == 1 && f[0].empty()) continue;
    ++row;
    const size_t ti = cols.idx.at("t");
    const std::string t_text = ti < f.size() ? f[ti] : std::string();
    last_t = t_text;
    RangeStep s;
    sanity::TimeCheck tc;
    if (!parsePoseRow(f, cols, &s, &reason)) {
      err << "row " << row + 1 << " (line " << lineno << "): " << reason << "\n";
      ++rejected;
    } else if (const char* why = implausibleRow(s); *why) {
      err << "row " << row + 1 << " (line " << lineno << ", t=" << t_text << "): rejected: " << why << "\n";
      ++rejected;
    } else if (!(tc = gate.checkSeconds(0, s.t_s)).ok()) {
      err << "row " << row + 1 << " (line " << lineno << ", t=" << t_text << "): rejected: " << tc.reason << "\n";
      ++rejected;
    } else if (tc.rebased() && last_t_s && !(s.t_s > *last_t_s)) {
      err << "row " << row + 1 << " (line " << lineno << ", t=" << t_text << "): time jumped back and stayed: "
          << "the estimator starts over\n";
      est = makePairwiseEstimator(*known_kind, params);
      if (!est->update(s, &reason)) {
        err << "row " << row + 1 << ": rejected: " << reason << "\n";
        ++rejected;
      } else {
        last_t_s = s.t_s;
      }
    } else if (!est->update(s, &reason)) {
      err << "row " << row + 1 << " (line " << lineno << ", t=" << t_text << "): rejected: " << reason << "\n";
      ++rejected;
    } else {
      last_t_s = s.t_s;
      if (!reason.empty()) err << "row " << row + 1 << " (line " << lineno << ", t=" << t_text << "): " << reason << "\n";
    }
    last_emitted = false;
    if (row >= 1 && row % every == 0) {
      emit(t_text);
      last_emitted = true;
    }
  }
  if (row >= 0 && !last_emitted) emit(last_t);
  if (rejected > 0) err << rejected << " row(s) rejected\n";
  return rejected > 0 ? 3 : 0;
}

}  // namespace glint::estimator

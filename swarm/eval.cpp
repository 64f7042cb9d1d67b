#include "swarm/eval.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <tuple>
#include <utility>

#include "controller/formation_controller.hpp"

namespace glint::eval {

namespace {

constexpr double kRadToDeg = 180.0 / geometry::kPi;

bool finite(const AgentTruth& a) {
  return a.position_m.allFinite() && std::isfinite(a.yaw_rad) && std::isfinite(a.frame_yaw_rad);
}

// Continues an unwrapped angle series: the representative of raw nearest to prev.
double unwrapNext(double prev_unwrapped_rad, double raw_rad) {
  return prev_unwrapped_rad + wrapAngle(raw_rad - prev_unwrapped_rad);
}

}  // namespace

// ---------------------------------------------------------------------------------------------

TruthTrack::TruthTrack(std::vector<TruthSample> samples, double max_gap_s)
    : samples_(std::move(samples)), max_gap_us_(static_cast<int64_t>(std::llround(max_gap_s * 1e6))) {
  std::stable_sort(samples_.begin(), samples_.end(),
                   [](const TruthSample& a, const TruthSample& b) { return a.utime < b.utime; });
  samples_.erase(std::unique(samples_.begin(), samples_.end(),
                             [](const TruthSample& a, const TruthSample& b) { return a.utime == b.utime; }),
                 samples_.end());
  for (auto& sample : samples_) {
    for (auto it = sample.agents.begin(); it != sample.agents.end();) {
      if (!finite(it->second)) {
        it = sample.agents.erase(it);
        continue;
      }
      Track& track = tracks_[it->first];
      AgentTruth a = it->second;
      if (!track.truth.empty()) {
        a.yaw_rad = unwrapNext(track.truth.back().yaw_rad, a.yaw_rad);
        a.frame_yaw_rad = unwrapNext(track.truth.back().frame_yaw_rad, a.frame_yaw_rad);
      }
      track.utime.push_back(sample.utime);
      track.truth.push_back(a);
      ++it;
    }
  }
}

std::optional<AgentTruth> TruthTrack::at(int id, int64_t utime) const {
  const auto found = tracks_.find(id);
  if (found == tracks_.end()) return std::nullopt;
  const Track& track = found->second;
  const auto it = std::lower_bound(track.utime.begin(), track.utime.end(), utime);
  if (it == track.utime.end()) return std::nullopt;
  const auto k1 = static_cast<std::size_t>(it - track.utime.begin());
  if (*it == utime) return track.truth[k1];
  if (k1 == 0) return std::nullopt;
  const std::size_t k0 = k1 - 1;
  const int64_t gap_us = track.utime[k1] - track.utime[k0];
  if (gap_us > max_gap_us_) return std::nullopt;
  const double alpha = static_cast<double>(utime - track.utime[k0]) / static_cast<double>(gap_us);
  const AgentTruth& a = track.truth[k0];
  const AgentTruth& b = track.truth[k1];
  AgentTruth out;
  out.position_m = a.position_m + alpha * (b.position_m - a.position_m);
  out.yaw_rad = a.yaw_rad + alpha * (b.yaw_rad - a.yaw_rad);
  out.frame_yaw_rad = a.frame_yaw_rad + alpha * (b.frame_yaw_rad - a.frame_yaw_rad);
  return out;
}

std::vector<int> TruthTrack::ids() const {
  std::vector<int> out;
  for (const auto& [id, track] : tracks_) out.push_back(id);
  return out;
}

// ---------------------------------------------------------------------------------------------

Source sourceFromCode(int code) {
  switch (code) {
    case 1: return Source::kUwb;
    case 2: return Source::kReflection;
    case 3: return Source::kMarkerBaseline;
    case 4: return Source::kFused;
    default: return Source::kOther;
  }
}

const char* sourceName(Source source) {
  switch (source) {
    case Source::kUwb: return "uwb";
    case Source::kReflection: return "reflection";
    case Source::kMarkerBaseline: return "marker_baseline";
    case Source::kFused: return "fused";
    case Source::kOther: return "other";
  }
  return "other";
}

std::optional<EstimateError> estimateError(const Estimate& est, const TruthTrack& truth, int64_t t0_utime) {
  if (!est.position_m.allFinite() || !std::isfinite(est.yaw_rad)) return std::nullopt;
  const auto ti = truth.at(est.observer, est.utime);
  const auto tj = truth.at(est.target, est.utime);
  if (!ti || !tj) return std::nullopt;
  const Eigen::Vector3d d_true_world_m = tj->position_m - ti->position_m;  // frame W
  EstimateError e;
  e.t_s = static_cast<double>(est.utime - t0_utime) / 1e6;
  e.msg_utime = est.msg_utime;
  e.observer = est.observer;
  e.target = est.target;
  e.source = est.source;
  // Eq. 33: the estimate rotated from L_i into W, minus the true relative position.
  e.err_world_m = rotZ(ti->frame_yaw_rad, est.position_m) - d_true_world_m;
  // The same residual in L_i (for the per-axis MAE).
  e.true_local_m = rotZ(-ti->frame_yaw_rad, d_true_world_m);
  e.err_local_m = est.position_m - e.true_local_m;
  e.err_norm_m = e.err_world_m.norm();
  // The true heading of L_j in L_i is fy_j - fy_i.
  const double yaw_true_rad = tj->frame_yaw_rad - ti->frame_yaw_rad;
  e.heading_err_deg = std::abs(wrapAngle(est.yaw_rad - yaw_true_rad)) * kRadToDeg;
  e.has_cov = est.has_cov;
  e.cov_m2 = est.cov_m2;
  return e;
}

// ---------------------------------------------------------------------------------------------

std::vector<TimeBin> binByTime(const std::vector<EstimateError>& errors, double bin_s) {
  struct Acc {
    double err = 0.0, heading = 0.0;
    int n = 0;
  };
  std::map<long long, std::map<std::pair<int, int>, Acc>> bins;
  for (const auto& e : errors) {
    if (!std::isfinite(e.t_s) || !std::isfinite(e.err_norm_m)) continue;
    Acc& acc = bins[std::llround(e.t_s / bin_s)][{e.observer, e.target}];
    acc.err += e.err_norm_m;
    acc.heading += e.heading_err_deg;
    ++acc.n;
  }
  std::vector<TimeBin> out;
  out.reserve(bins.size());
  for (const auto& [key, pairs] : bins) {
    TimeBin bin;
    bin.t_s = std::round(static_cast<double>(key) * bin_s * 1e9) * 1e-9;  // 6.8, not 6.800000000000001
    for (const auto& [pair, acc] : pairs) {
      bin.rel_err_m += acc.err / acc.n;
      bin.heading_err_deg += acc.heading / acc.n;
      ++bin.num_pairs;
    }
    bin.rel_err_m /= bin.num_pairs;
    bin.heading_err_deg /= bin.num_pairs;
    out.push_back(bin);
  }
  return out;
}

std::vector<double> movingAverage(const std::vector<double>& t_s, const std::vector<double>& values,
                                  double window_s) {
  const std::size_t n = std::min(t_s.size(), values.size());
  std::vector<double> prefix(n + 1, 0.0);
  for (std::size_t k = 0; k < n; ++k) prefix[k + 1] = prefix[k] + values[k];
  std::vector<double> out(n, 0.0);
  std::size_t lo = 0;
  const double eps_s = 1e-9 * std::max(1.0, std::abs(window_s));
  for (std::size_t k = 0; k < n; ++k) {
    // Window (t_k - window, t_k]: drop samples at or before its open left end.
    while (lo < k && t_s[lo] <= t_s[k] - window_s + eps_s) ++lo;
    out[k] = (prefix[k + 1] - prefix[lo]) / static_cast<double>(k + 1 - lo);
  }
  return out;
}

std::optional<double> convergenceTime(const std::vector<double>& t_s, const std::vector<double>& values,
                                      double threshold) {
  const std::size_t n = std::min(t_s.size(), values.size());
  std::size_t k = n;
  while (k > 0 && values[k - 1] < threshold) --k;  // NaN is never below
  if (k == n) return std::nullopt;
  return t_s[k];
}

std::optional<double> meanFrom(const std::vector<double>& t_s, const std::vector<double>& values,
                               std::optional<double> from_s) {
  double sum = 0.0;
  std::size_t count = 0;
  for (std::size_t k = 0; k < t_s.size() && k < values.size(); ++k) {
    if (from_s && t_s[k] < *from_s) continue;
    if (!std::isfinite(values[k])) continue;
    sum += values[k];
    ++count;
  }
  if (count == 0) return std::nullopt;
  return sum / static_cast<double>(count);
}

// ---------------------------------------------------------------------------------------------

std::optional<FormationError> formationError(const std::map<int, Eigen::Vector3d>& positions_world_m,
                                             const FormationShape& shape) {
  const auto leader = positions_world_m.find(shape.leader_id);
  if (leader == positions_world_m.end()) return std::nullopt;
  const auto leader_offset = shape.offsets_m.find(shape.leader_id);
  const Eigen::Vector3d f_leader_m =
      leader_offset == shape.offsets_m.end() ? Eigen::Vector3d::Zero() : leader_offset->second;

  std::vector<int> ids;
  std::vector<Eigen::Vector3d> rel_world_m, rel_formation_m;  // leader-relative, frames W and F
  for (const auto& [id, offset_m] : shape.offsets_m) {
    if (id == shape.leader_id) continue;
    const auto p = positions_world_m.find(id);
    if (p == positions_world_m.end()) continue;
    ids.push_back(id);
    rel_world_m.push_back(p->second - leader->second);
    rel_formation_m.push_back(offset_m - f_leader_m);
  }
  if (ids.empty()) return std::nullopt;

  // The yaw of F about the leader: fitFormationYaw centres both sets; adding every point's mirror
  // image about the leader makes both means zero, so its closed form then minimises the
  // leader-anchored cost sum_i |d_i - Rz(yaw) f_i|^2 (horizontal), which is the cost doubled.
  std::vector<Eigen::Vector3d> points = rel_world_m, targets = rel_formation_m;
  for (std::size_t k = 0; k < ids.size(); ++k) {
    points.push_back(-rel_world_m[k]);
    targets.push_back(-rel_formation_m[k]);
  }
  const controller::YawFit fit = controller::fitFormationYaw(points, targets);

  FormationError out;
  out.yaw_rad = fit.yaw_rad;
  double sum_m = 0.0;
  for (std::size_t k = 0; k < ids.size(); ++k) {
    const double err_m = (rel_world_m[k] - rotZ(fit.yaw_rad, rel_formation_m[k])).norm();
    out.err_m[ids[k]] = err_m;
    sum_m += err_m;
  }
  out.mean_err_m = sum_m / static_cast<double>(ids.size());
  for (const auto& [id, offset_m] : shape.offsets_m) {
    out.target_world_m[id] = leader->second + rotZ(fit.yaw_rad, offset_m - f_leader_m);
  }
  return out;
}

std::optional<FormationError> FormationErrorMean::add(const std::map<int, Eigen::Vector3d>& positions_world_m,
                                                      const FormationShape& shape) {
  auto fe = formationError(positions_world_m, shape);
  if (fe && std::isfinite(fe->mean_err_m)) {
    sum_m_ += fe->mean_err_m;
    ++count_;
    last_ = fe->mean_err_m;
  }
  return fe;
}

std::optional<double> FormationErrorMean::mean() const {
  if (count_ == 0) return std::nullopt;
  return sum_m_ / static_cast<double>(count_);
}

const FormationShape* shapeAt(const std::vector<FormationShape>& shapes, int64_t utime) {
  if (shapes.empty()) return nullptr;
  const auto it = std::upper_bound(shapes.begin(), shapes.end(), utime,
                                   [](int64_t u, const FormationShape& s) { return u < s.utime; });
  if (it == shapes.begin()) return &shapes.front();
  return &*std::prev(it);
}

// ---------------------------------------------------------------------------------------------

namespace {

SourceReport reportSource(Source source, const std::vector<EstimateError>& errors, const EvalParams& params) {
  SourceReport r;
  r.source = source;
  r.num_estimates = static_cast<int>(errors.size());
  r.bins = binByTime(errors, params.bin_s);
  std::vector<double> t_s, err_m, heading_deg;
  for (const auto& b : r.bins) {
    t_s.push_back(b.t_s);
    err_m.push_back(b.rel_err_m);
    heading_deg.push_back(b.heading_err_deg);
  }
  r.rel_err_ma_m = movingAverage(t_s, err_m, params.moving_average_window_s);
  r.convergence_time_s = convergenceTime(t_s, r.rel_err_ma_m, params.convergence_threshold_m);
  r.rel_err_mean_m = meanFrom(t_s, err_m);
  r.heading_err_mean_deg = meanFrom(t_s, heading_deg);
  if (r.convergence_time_s) {
    r.rel_err_after_m = meanFrom(t_s, err_m, r.convergence_time_s);
    r.heading_err_after_deg = meanFrom(t_s, heading_deg, r.convergence_time_s);
  }

  Eigen::Vector3d abs_sum = Eigen::Vector3d::Zero(), abs_after_sum = Eigen::Vector3d::Zero();
  int after_count = 0;
  std::map<std::pair<int, int>, std::pair<double, int>> pairs;
  for (const auto& e : errors) {
    const Eigen::Vector3d a = e.err_local_m.cwiseAbs();
    abs_sum += a;
    // Same time base as the bins: an estimate counts from the bin it falls in.
    if (r.convergence_time_s &&
        static_cast<double>(std::llround(e.t_s / params.bin_s)) * params.bin_s >= *r.convergence_time_s - 1e-9) {
      abs_after_sum += a;
      ++after_count;
    }
    auto& p = pairs[{e.observer, e.target}];
    p.first += e.err_norm_m;
    ++p.second;
  }
  if (!errors.empty()) r.mae_m = abs_sum / static_cast<double>(errors.size());
  if (after_count > 0) r.mae_after_m = Eigen::Vector3d(abs_after_sum / static_cast<double>(after_count));
  for (const auto& [pair, acc] : pairs) r.pair_mean_err_m[pair] = acc.first / acc.second;
  return r;
}

}  // namespace

RunReport evaluateRun(const TruthTrack& truth, const std::vector<Estimate>& estimates,
                      const std::vector<FormationShape>& shapes_in, int64_t t0_utime, const EvalParams& params) {
  RunReport run;
  std::map<Source, std::vector<EstimateError>> by_source;
  for (const auto& est : estimates) {
    if (est.observer == est.target) continue;
    const auto e = estimateError(est, truth, t0_utime);
    if (!e) {
      ++run.estimates_without_truth;
      continue;
    }
    run.errors.push_back(*e);
    by_source[e->source].push_back(*e);
  }
  for (const auto& [source, errors] : by_source) run.sources[source] = reportSource(source, errors, params);

  // The source that drives convergence: the fused output if there is one (what the swarm acts
  // on), else UWB, else whichever source has the most estimates.
  if (run.sources.count(Source::kFused)) {
    run.primary = Source::kFused;
    run.has_primary = true;
  } else if (run.sources.count(Source::kUwb)) {
    run.primary = Source::kUwb;
    run.has_primary = true;
  } else {
    int best = -1;
    for (const auto& [source, report] : run.sources) {
      if (report.num_estimates > best) {
        best = report.num_estimates;
        run.primary = source;
        run.has_primary = true;
      }
    }
  }
  if (run.has_primary) run.convergence_time_s = run.sources.at(run.primary).convergence_time_s;

  // Eq. 34 at every TRUTH sample, against the shape in force then.
  std::vector<FormationShape> shapes = shapes_in;
  std::stable_sort(shapes.begin(), shapes.end(),
                   [](const FormationShape& a, const FormationShape& b) { return a.utime < b.utime; });
  FormationErrorMean formation_mean;
  for (const auto& sample : truth.samples()) {
    const FormationShape* shape = shapeAt(shapes, sample.utime);
    if (!shape) break;
    std::map<int, Eigen::Vector3d> positions_m;
    for (const auto& [id, a] : sample.agents) positions_m[id] = a.position_m;
    auto fe = formation_mean.add(positions_m, *shape);
    if (!fe) continue;
    run.formation.t_s.push_back(static_cast<double>(sample.utime - t0_utime) / 1e6);
    run.formation.mean_err_m.push_back(fe->mean_err_m);
    run.formation.err_m.push_back(fe->err_m);
    run.formation.last = std::move(fe);
  }
  run.formation_err_mean_m = formation_mean.mean();
  run.formation_err_samples = formation_mean.count();
  if (run.convergence_time_s) {
    run.formation_err_after_m = meanFrom(run.formation.t_s, run.formation.mean_err_m, run.convergence_time_s);
  }
  return run;
}

// ---------------------------------------------------------------------------------------------
// Reflection vs marker baseline
// ---------------------------------------------------------------------------------------------

SignedRankTest wilcoxonSignedRank(const std::vector<double>& differences) {
  SignedRankTest t;
  std::vector<double> d;
  for (double x : differences) {
    if (!std::isfinite(x)) continue;
    if (x == 0.0) ++t.zeros;
    else d.push_back(x);
  }
  t.n = static_cast<int>(d.size());
  if (t.n == 0) return t;
  std::vector<std::size_t> order(d.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::sort(order.begin(), order.end(), [&](std::size_t i, std::size_t j) { return std::abs(d[i]) < std::abs(d[j]); });
  double tie_term = 0.0;  // sum of (t^3 - t) over tie groups
  for (std::size_t k = 0; k < order.size();) {
    std::size_t e = k;
    while (e + 1 < order.size() && std::abs(d[order[e + 1]]) == std::abs(d[order[k]])) ++e;
    const double rank = 0.5 * static_cast<double>(k + e) + 1.0;  // mid-rank, 1-based
    const double g = static_cast<double>(e - k + 1);
    tie_term += g * g * g - g;
    for (std::size_t q = k; q <= e; ++q) (d[order[q]] > 0 ? t.w_plus : t.w_minus) += rank;
    k = e + 1;
  }
  const double n = t.n;
  const double mean = n * (n + 1.0) / 4.0;
  const double var = n * (n + 1.0) * (2.0 * n + 1.0) / 24.0 - tie_term / 48.0;
  if (!(var > 0.0)) return t;
  const double sigma = std::sqrt(var);
  const double diff = t.w_plus - mean;
  const double cc = diff > 0 ? -0.5 : (diff < 0 ? 0.5 : 0.0);  // continuity correction towards 0
  t.z = (diff + cc) / sigma;
  const auto phi = [](double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); };  // standard normal CDF
  t.p_two_sided = std::min(1.0, 2.0 * phi(-std::abs(t.z)));
  t.p_less = phi((diff + 0.5) / sigma);  // P(W+ <= observed) under H0, continuity-corrected
  return t;
}

PairedSources compareSources(const std::vector<EstimateError>& errors, Source a, Source b, double max_dt_s) {
  PairedSources out;
  out.a = a;
  out.b = b;
  std::map<std::pair<int, int>, std::vector<const EstimateError*>> bs;
  for (const auto& e : errors)
    if (e.source == b) bs[{e.observer, e.target}].push_back(&e);
  for (auto& [key, v] : bs)
    std::sort(v.begin(), v.end(), [](const EstimateError* x, const EstimateError* y) { return x->t_s < y->t_s; });
  std::map<const EstimateError*, bool> used;
  std::vector<double> diffs[3];
  for (const auto& e : errors) {
    if (e.source != a) continue;
    const auto it = bs.find({e.observer, e.target});
    if (it == bs.end()) continue;
    const EstimateError* best = nullptr;
    for (const auto* c : it->second) {
      if (used[c] || std::abs(c->t_s - e.t_s) > max_dt_s) continue;
      if (!best || std::abs(c->t_s - e.t_s) < std::abs(best->t_s - e.t_s)) best = c;
    }
    if (!best) continue;
    used[best] = true;
    ++out.pairs;
    const Eigen::Vector3d ea = e.err_local_m.cwiseAbs(), eb = best->err_local_m.cwiseAbs();
    out.mae_a_m += ea;
    out.mae_b_m += eb;
    for (int k = 0; k < 3; ++k) diffs[k].push_back(ea[k] - eb[k]);
  }
  if (out.pairs > 0) {
    out.mae_a_m /= out.pairs;
    out.mae_b_m /= out.pairs;
  }
  for (int k = 0; k < 3; ++k) out.axis[k] = wilcoxonSignedRank(diffs[k]);
  return out;
}

double maxTrackedRange(const TruthTrack& truth, const std::vector<Estimate>& estimates, Source source) {
  double best = 0.0;
  for (const auto& e : estimates) {
    if (e.source != source || e.observer == e.target) continue;
    const auto o = truth.at(e.observer, e.utime);
    const auto t = truth.at(e.target, e.utime);
    if (o && t) best = std::max(best, (t->position_m - o->position_m).norm());
  }
  return best;
}

}  // namespace glint::eval

#include "view/swarm_view.hpp"

#include <algorithm>
#include <cmath>

#include "sanity/bounds.hpp"

namespace glint::view {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr int kSourceFused = 4;  // relative_pose_t::SOURCE_FUSED

bool finite3(const Vec3& v) { return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]); }
double norm3(const Vec3& a) { return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }

// "REL_POSE_12" -> "REL_POSE"; a channel without a numeric suffix is its own base.
std::string channelBase(const std::string& channel) {
  const auto cut = channel.find_last_of('_');
  if (cut == std::string::npos || cut + 1 >= channel.size()) return channel;
  for (std::size_t k = cut + 1; k < channel.size(); ++k)
    if (channel[k] < '0' || channel[k] > '9') return channel;
  return channel.substr(0, cut);
}

const char* stateName(int state) {
  switch (state) {
    case 0: return "starting";
    case 1: return "running";
    case 2: return "degraded";
    case 3: return "stopping";
    default: return "unknown";
  }
}
}  // namespace

double wrapPi(double a) {
  if (!std::isfinite(a)) return a;
  a = std::fmod(a + kPi, 2 * kPi);
  if (a <= 0) a += 2 * kPi;
  return a - kPi;
}

Ellipse ellipse2Sigma(double cxx, double cxy, double cyy) {
  Ellipse e;
  if (!std::isfinite(cxx) || !std::isfinite(cxy) || !std::isfinite(cyy)) return e;
  // Eigenvalues of the symmetric 2x2 block, closed form.
  const double mean = 0.5 * (cxx + cyy), half_diff = 0.5 * (cxx - cyy);
  const double radius = std::hypot(half_diff, cxy);
  double l_major = mean + radius, l_minor = mean - radius;
  // Rounding may leave a PSD matrix's small eigenvalue a hair below 0; a clearly negative one is
  // not a covariance.
  const double tolerance = 1e-9 * std::max(1.0, std::abs(l_major));
  if (l_minor < -tolerance || l_major < -tolerance) return e;
  l_major = std::max(l_major, 0.0);
  l_minor = std::max(l_minor, 0.0);
  e.semi_major_m = 2.0 * std::sqrt(l_major);
  e.semi_minor_m = 2.0 * std::sqrt(l_minor);
  // The major axis's direction: 0.5 atan2(2 cxy, cxx - cyy), in (-pi/2, pi/2].
  e.angle_rad = (radius > 0) ? 0.5 * std::atan2(2.0 * cxy, cxx - cyy) : 0.0;
  if (e.angle_rad <= -kPi / 2) e.angle_rad += kPi;
  e.ok = e.semi_major_m <= kMaxEllipseAxisM;
  return e;
}

Vec3 observerToWorld(const AgentTruth& o, const Vec3& p_L) {
  const double c = std::cos(o.frame_yaw_rad), s = std::sin(o.frame_yaw_rad);
  return {o.position_m[0] + c * p_L[0] - s * p_L[1], o.position_m[1] + s * p_L[0] + c * p_L[1],
          o.position_m[2] + p_L[2]};
}

Vec3 worldToObserver(const AgentTruth& o, const Vec3& p_W) {
  const double c = std::cos(o.frame_yaw_rad), s = std::sin(o.frame_yaw_rad);
  const double dx = p_W[0] - o.position_m[0], dy = p_W[1] - o.position_m[1];
  return {c * dx + s * dy, -s * dx + c * dy, p_W[2] - o.position_m[2]};
}

std::array<double, 3> rotateCovarianceXY(double yaw, double cxx, double cxy, double cyy) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  // R Σ R^T with R = [[c, -s], [s, c]].
  return {c * c * cxx - 2 * c * s * cxy + s * s * cyy, c * s * (cxx - cyy) + (c * c - s * s) * cxy,
          s * s * cxx + 2 * c * s * cxy + c * c * cyy};
}

double fitFormationYaw(const std::vector<std::pair<Vec3, Vec3>>& pairs) {
  // min over ψ of Σ |d - R(ψ) o|²: ψ = atan2(Σ o × d, Σ o · d) (xy only).
  double cross = 0, dot = 0;
  for (const auto& [o, d] : pairs) {
    cross += o[0] * d[1] - o[1] * d[0];
    dot += o[0] * d[0] + o[1] * d[1];
  }
  if (cross == 0 && dot == 0) return 0;
  return std::atan2(cross, dot);
}

double nominalRateHz(const std::string& channel) {
  const std::string base = channelBase(channel);
  // The rates the simulated swarm runs at (config/scenarios/*.yaml, the .lcm files).
  if (base == "TRUTH") return 50;
  if (base == "ODOM") return 50;
  if (base == "AGENT_STATE") return 10;
  if (base == "REL_POSE") return 10;
  if (base == "POSE_SUMMARY") return 2;  // estimator/pose_summary.hpp
  if (base == "CMD_VEL") return 10;  // the controller runs on each estimate
  return 0;
}

SwarmView::SwarmView(ViewParams params) : params_(params) {}

void SwarmView::reset() {
  const int64_t keep_ignored = ignored_, keep_rebases = rebases_, keep_revision = revision_, keep_epoch = epoch_;
  *this = SwarmView(params_);
  ignored_ = keep_ignored;
  rebases_ = keep_rebases;
  revision_ = keep_revision + 1;
  epoch_ = keep_epoch + 1;
}

bool SwarmView::acceptTime(int64_t utime) {
  if (utime < sanity::bounds::kUtimeMinUs || utime > sanity::bounds::kUtimeMaxUs) {
    ++ignored_;
    return false;
  }
  const sanity::TimeCheck check = clock_.check(utime, params_.time_gate);
  if (!check.ok()) {
    ++ignored_;
    return false;
  }
  if (check.rebased()) {
    // A new run (the simulator restarted, a new log): what was kept belongs to the old one.
    const sanity::SourceClock clock = clock_;
    const int64_t rebases = rebases_ + 1;
    reset();
    clock_ = clock;
    rebases_ = rebases;
  }
  now_utime_ = std::max(now_utime_, utime);
  ++revision_;
  return true;
}

void SwarmView::noteRate(const std::string& channel, int64_t utime) {
  auto it = rate_times_.find(channel);
  if (it == rate_times_.end()) {
    if (static_cast<int>(rate_times_.size()) >= kMaxRateChannels) return;
    it = rate_times_.emplace(channel, std::deque<int64_t>{}).first;
  }
  auto& times = it->second;
  times.push_back(utime);
  const auto window_us = static_cast<int64_t>(params_.rate_window_s * 1e6);
  while (!times.empty() && times.front() < now_utime_ - window_us) times.pop_front();
  // A channel far faster than any glint channel would grow this without bound: cap it.
  while (times.size() > 20000) times.pop_front();
}

void SwarmView::onTruth(const TruthInput& m) {
  for (const auto& a : m.agents)
    if (a.id < 0 || !finite3(a.position_m)) {
      ++ignored_;
      return;
    }
  if (!acceptTime(m.utime)) return;
  if (m.utime < truth_utime_) return;  // late truth: keep the newer picture
  truth_utime_ = m.utime;
  noteRate("TRUTH", m.utime);
  for (const auto& a : m.agents) {
    if (!truth_.count(a.id) && static_cast<int>(truth_.size()) >= kMaxAircraft) {
      ++ignored_;
      continue;
    }
    truth_[a.id] = a;
    auto& last = trail_last_utime_[a.id];
    auto& trail = trails_[a.id];
    if (trail.empty() || m.utime - last >= static_cast<int64_t>(params_.trail_step_s * 1e6)) {
      trail.push_back({a.position_m, revision_});
      last = m.utime;
      const auto max_points = static_cast<std::size_t>(params_.trail_s / params_.trail_step_s) + 1;
      while (trail.size() > max_points) trail.pop_front();
    }
  }
  truth_history_.push_back(m);
  if (truth_history_.back().agents.size() > static_cast<std::size_t>(kMaxAircraft))
    truth_history_.back().agents.resize(kMaxAircraft);
  while (truth_history_.front().utime < m.utime - static_cast<int64_t>(params_.truth_history_s * 1e6))
    truth_history_.pop_front();
  updateFormationFit();
  sampleSeries();
}

const TruthInput* SwarmView::truthNear(int64_t utime) const {
  if (truth_history_.empty()) return nullptr;
  const auto later = std::lower_bound(truth_history_.begin(), truth_history_.end(), utime,
                                      [](const TruthInput& t, int64_t u) { return t.utime < u; });
  if (later == truth_history_.begin()) return &*later;
  if (later == truth_history_.end()) return &truth_history_.back();
  const auto earlier = std::prev(later);
  return (utime - earlier->utime <= later->utime - utime) ? &*earlier : &*later;
}

bool SwarmView::admitObserver(const EstimatesInput& m) {
  if (m.observer_id < 0 || (!estimates_.count(m.observer_id) && static_cast<int>(estimates_.size()) >= kMaxAircraft)) {
    ++ignored_;
    return false;
  }
  return acceptTime(m.utime);
}

void SwarmView::onEstimates(const EstimatesInput& m) {
  if (!admitObserver(m)) return;
  noteRate("REL_POSE_" + std::to_string(m.observer_id), m.utime);
  auto& kept = estimates_[m.observer_id];
  if (m.utime < kept.utime) return;  // out of order: keep the newer
  kept = m;
  if (kept.poses.size() > static_cast<std::size_t>(kMaxAircraft)) kept.poses.resize(kMaxAircraft);
  full_estimates_utime_[m.observer_id] = m.utime;
}

void SwarmView::onSummary(const EstimatesInput& m) {
  if (!admitObserver(m)) return;
  noteRate("POSE_SUMMARY_" + std::to_string(m.observer_id), m.utime);
  const auto full = full_estimates_utime_.find(m.observer_id);
  if (full != full_estimates_utime_.end() && m.utime - full->second < 2'000'000 && m.utime >= full->second) return;
  auto& kept = estimates_[m.observer_id];
  if (m.utime < kept.utime) return;
  kept.utime = m.utime;
  kept.observer_id = m.observer_id;
  for (const auto& e : m.poses) {
    auto it = std::find_if(kept.poses.begin(), kept.poses.end(), [&](const EstimateInput& k) { return k.target_id == e.target_id; });
    if (it != kept.poses.end()) *it = e;
    else if (kept.poses.size() < static_cast<std::size_t>(kMaxAircraft)) kept.poses.push_back(e);
  }
}

void SwarmView::onFormation(const FormationInput& m) {
  if (!acceptTime(m.utime)) return;
  noteRate("FORMATION", m.utime);
  formation_ = m;
  if (formation_->offsets_m.size() > static_cast<std::size_t>(kMaxAircraft)) formation_->offsets_m.resize(kMaxAircraft);
  updateFormationFit();
}

void SwarmView::onStatus(const StatusInput& m) {
  // Heartbeats are on the wall clock: never the model's time; kept per channel.
  if (!status_.count(m.channel) && static_cast<int>(status_.size()) >= kMaxHealthRows) {
    ++ignored_;
    return;
  }
  StatusInput& row = status_[m.channel];
  row = m;
  if (row.detail.size() > 200) row.detail.resize(200);  // the table shows a line, not a page
  newest_status_wall_ = std::max(newest_status_wall_, m.wall_utime);
  ++revision_;
  status_revision_[m.channel] = revision_;
}

void SwarmView::onMessage(const std::string& channel, int64_t utime) {
  if (!acceptTime(utime)) return;
  noteRate(channel, utime);
}

void SwarmView::updateFormationFit() {
  if (!formation_) return;
  const auto leader = truth_.find(formation_->leader_id);
  if (leader == truth_.end()) return;
  std::vector<std::pair<Vec3, Vec3>> pairs;
  for (const auto& [id, offset] : formation_->offsets_m) {
    const auto t = truth_.find(id);
    if (t == truth_.end() || id == formation_->leader_id) continue;
    const Vec3 d{t->second.position_m[0] - leader->second.position_m[0],
                 t->second.position_m[1] - leader->second.position_m[1], 0};
    pairs.push_back({offset, d});
  }
  formation_yaw_rad_ = fitFormationYaw(pairs);
}

std::optional<Vec3> SwarmView::targetOf(int id) const {
  if (!formation_) return std::nullopt;
  const auto leader = truth_.find(formation_->leader_id);
  if (leader == truth_.end()) return std::nullopt;
  for (const auto& [aid, o] : formation_->offsets_m) {
    if (aid != id) continue;
    const double c = std::cos(formation_yaw_rad_), s = std::sin(formation_yaw_rad_);
    const Vec3& p = leader->second.position_m;
    return Vec3{p[0] + c * o[0] - s * o[1], p[1] + s * o[0] + c * o[1], p[2] + o[2]};
  }
  return std::nullopt;
}

EstimateView SwarmView::viewOf(const EstimateInput& e, const AgentTruth* observer, const TruthInput* truth,
                              bool with_ellipses) const {
  EstimateView v;
  v.target_id = e.target_id;
  v.source = e.source;
  v.sources = e.sources;
  v.valid = e.valid;
  v.stale = e.stale;
  v.p_L = e.position_m;
  v.yaw_L_rad = e.yaw_rad;
  v.num_measurements = e.num_measurements;
  v.age_s = e.age_s;
  const auto& C = e.covariance;  // row-major 4x4 over (x, y, z, yaw)
  v.sigma_z_m = (std::isfinite(C[10]) && C[10] > 0) ? std::min(std::sqrt(C[10]), kMaxEllipseAxisM) : 0.0;
  if (with_ellipses) v.ellipse_L = ellipse2Sigma(C[0], 0.5 * (C[1] + C[4]), C[5]);
  if (!v.valid || observer == nullptr) return v;
  v.p_W = observerToWorld(*observer, e.position_m);
  if (with_ellipses) {
    const auto W = rotateCovarianceXY(observer->frame_yaw_rad, C[0], 0.5 * (C[1] + C[4]), C[5]);
    v.ellipse_W = ellipse2Sigma(W[0], W[1], W[2]);
    // Side view: x_W = c x_L - s y_L, so var(x_W) is W[0] and cov(x_W, z) = c σxz - s σyz.
    const double c = std::cos(observer->frame_yaw_rad), s = std::sin(observer->frame_yaw_rad);
    const double cxz = c * 0.5 * (C[2] + C[8]) - s * 0.5 * (C[6] + C[9]);
    v.ellipse_xz_W = ellipse2Sigma(W[0], cxz, C[10]);
  }
  const auto target = std::find_if(truth->agents.begin(), truth->agents.end(),
                                   [&](const AgentTruth& a) { return a.id == e.target_id; });
  if (target != truth->agents.end()) {
    const Vec3 truth_L = worldToObserver(*observer, target->position_m);
    const Vec3 d{e.position_m[0] - truth_L[0], e.position_m[1] - truth_L[1], e.position_m[2] - truth_L[2]};
    v.error_m = norm3(d);
    v.yaw_error_rad = wrapPi(e.yaw_rad - (target->frame_yaw_rad - observer->frame_yaw_rad));
  }
  return v;
}

void SwarmView::sampleSeries() {
  if (series_last_utime_ >= 0 && truth_utime_ - series_last_utime_ < static_cast<int64_t>(params_.series_step_s * 1e6))
    return;
  series_last_utime_ = truth_utime_;
  SeriesPoint p;
  p.revision = revision_;
  p.t_s = truth_utime_ * 1e-6;
  double sq = 0;
  int followers = 0;
  if (formation_)
    for (const auto& [id, truth] : truth_) {
      const auto target = targetOf(id);
      if (!target || id == formation_->leader_id) continue;
      const Vec3 d{truth.position_m[0] - (*target)[0], truth.position_m[1] - (*target)[1], truth.position_m[2] - (*target)[2]};
      sq += d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
      ++followers;
    }
  if (followers > 0) p.formation_error_m = std::sqrt(sq / followers);
  for (const auto& o : observerViews(-2))
    if (o.mean_error_m && !o.silent) p.rel_error_m[o.id] = *o.mean_error_m;
  series_.push_back(std::move(p));
  const auto max_points = static_cast<std::size_t>(params_.series_s / params_.series_step_s) + 1;
  while (series_.size() > max_points) series_.pop_front();
}

std::vector<ObserverView> SwarmView::observerViews(int ellipses_of) const {
  std::vector<ObserverView> views;
  for (const auto& [id, obs] : estimates_) {
    ObserverView o;
    o.id = id;
    o.utime = obs.utime;
    o.age_s = std::max<int64_t>(0, now_utime_ - obs.utime) * 1e-6;
    o.silent = o.age_s > params_.silent_after_s;
    // The observer's truth at its estimates' time: what they are drawn and judged against.
    const TruthInput* truth = truthNear(obs.utime);
    const AgentTruth* observer = nullptr;
    if (truth != nullptr)
      for (const auto& a : truth->agents)
        if (a.id == id) observer = &a;
    o.estimates.reserve(obs.poses.size());
    const bool with_ellipses = ellipses_of == -1 || ellipses_of == id;
    for (const auto& e : obs.poses) o.estimates.push_back(viewOf(e, observer, truth, with_ellipses));
    std::map<int, std::size_t> primary;  // target -> index of its primary estimate
    for (std::size_t k = 0; k < o.estimates.size(); ++k) {
      const EstimateView& e = o.estimates[k];
      if (!e.valid) continue;
      const auto it = primary.find(e.target_id);
      if (it == primary.end()) primary[e.target_id] = k;
      else if (e.source == kSourceFused && o.estimates[it->second].source != kSourceFused) it->second = k;
    }
    double sum = 0;
    int n = 0;
    for (const auto& [target, k] : primary) {
      o.estimates[k].primary = true;
      if (o.estimates[k].error_m) {
        sum += *o.estimates[k].error_m;
        ++n;
      }
    }
    if (n > 0) o.mean_error_m = sum / n;
    views.push_back(std::move(o));
  }
  return views;
}

Snapshot SwarmView::snapshot(int64_t since_revision, int estimates_of) const {
  Snapshot s;
  s.revision = revision_;
  s.epoch = epoch_;
  s.full = since_revision < 0;
  s.since_revision = since_revision;
  s.trail_points = static_cast<std::size_t>(params_.trail_s / params_.trail_step_s) + 1;
  s.series_points = static_cast<std::size_t>(params_.series_s / params_.series_step_s) + 1;
  s.newest_status_wall_utime = newest_status_wall_;
  s.heartbeat_silent_s = params_.heartbeat_silent_s;
  s.now_utime = now_utime_;
  s.has_truth = !truth_.empty();
  s.ignored = ignored_;
  s.time_rebases = rebases_;
  if (formation_) s.leader_id = formation_->leader_id;
  s.observers = observerViews(estimates_of < 0 ? -1 : estimates_of);

  // Which aircraft the heartbeats call lost (the bridge and the radio driver say so in detail).
  std::map<int, std::vector<std::string>> lost;
  for (const auto& [channel, st] : status_) {
    if (st.sender_id < 0) continue;
    for (const char* what : {"autopilot lost", "radio lost"})
      if (st.detail.find(what) != std::string::npos) lost[st.sender_id].push_back(what);
  }

  double sq = 0;
  int followers = 0;
  for (const auto& [id, truth] : truth_) {
    AircraftView a;
    a.id = id;
    a.truth = truth;
    if (const auto trail = trails_.find(id); trail != trails_.end())
      for (const auto& point : trail->second)
        if (point.revision > since_revision) a.trail_m.push_back(point.position_m);
    a.target_m = targetOf(id);
    if (a.target_m) {
      const Vec3 d{truth.position_m[0] - (*a.target_m)[0], truth.position_m[1] - (*a.target_m)[1],
                   truth.position_m[2] - (*a.target_m)[2]};
      a.formation_error_m = norm3(d);
      if (formation_ && id != formation_->leader_id) {
        sq += *a.formation_error_m * *a.formation_error_m;
        ++followers;
      }
    }
    for (const auto& o : s.observers)
      for (const auto& e : o.estimates)
        if (e.target_id == id && e.stale) ++a.stale_by;
    a.lost = lost[id];
    for (const auto& o : s.observers)
      if (o.id == id && o.silent) a.lost.emplace_back("estimates silent");
    s.aircraft.push_back(std::move(a));
  }
  if (followers > 0) s.formation_error_m = std::sqrt(sq / followers);

  for (const auto& [channel, st] : status_) {
    if (!s.full && status_revision_.at(channel) <= since_revision) continue;
    HealthRow h;
    h.channel = channel;
    h.process = st.process.size() > 64 ? st.process.substr(0, 64) : st.process;
    h.state = stateName(st.state);
    h.detail = st.detail;
    h.sender_id = st.sender_id;
    h.wall_utime = st.wall_utime;
    h.uptime_s = st.uptime_s;
    h.receive_rate_hz = st.receive_rate_hz;
    h.publish_rate_hz = st.publish_rate_hz;
    h.received = st.received;
    h.published = st.published;
    h.decode_errors = st.decode_errors;
    h.rejected = st.rejected;
    h.dropped = st.dropped;
    h.age_s = std::max<int64_t>(0, newest_status_wall_ - st.wall_utime) * 1e-6;
    h.silent = h.age_s > params_.heartbeat_silent_s;
    for (const char* what : {"autopilot lost", "radio lost"})
      if (st.detail.find(what) != std::string::npos) h.lost = what;
    s.health.push_back(std::move(h));
  }

  const auto window_us = static_cast<int64_t>(params_.rate_window_s * 1e6);
  for (const auto& [channel, times] : rate_times_) {
    RateRow r;
    r.channel = channel;
    // Counted over the window ending at the model's now (a channel gone quiet drops to 0).
    const auto n = std::count_if(times.begin(), times.end(), [&](int64_t t) { return t > now_utime_ - window_us; });
    r.rate_hz = n / params_.rate_window_s;
    r.nominal_hz = nominalRateHz(channel);
    s.rates.push_back(std::move(r));
  }
  for (const auto& p : series_)
    if (p.revision > since_revision) s.series.push_back(p);
  return s;
}

}  // namespace glint::view

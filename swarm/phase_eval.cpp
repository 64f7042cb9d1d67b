#include "swarm/phase_eval.hpp"

#include <algorithm>
#include <map>

namespace glint::eval {

namespace {

std::optional<double> meanIn(const std::vector<double>& t_s, const std::vector<double>& v, double from_s, double to_s,
                             double* max_out = nullptr) {
  double sum = 0, mx = -1;
  int n = 0;
  for (size_t k = 0; k < t_s.size() && k < v.size(); ++k) {
    if (t_s[k] < from_s || t_s[k] >= to_s) continue;
    sum += v[k];
    mx = std::max(mx, v[k]);
    ++n;
  }
  if (n == 0) return std::nullopt;
  if (max_out != nullptr) *max_out = mx;
  return sum / n;
}

std::optional<double> allHoveringAfter(const std::vector<CommandSample>& cmds, const PhaseSpan& p,
                                       const std::set<int>& followers) {
  double latest = p.from_s;
  for (int id : followers) {
    std::optional<double> last_moving, last_seen;
    std::optional<double> first_after_moving;
    for (const auto& c : cmds) {
      if (c.id != id || c.t_s < p.from_s || c.t_s >= p.to_s) continue;
      last_seen = c.t_s;
      if (c.speed_mps > kHoverSpeedMps) {
        last_moving = c.t_s;
        first_after_moving.reset();
      } else if (last_moving && !first_after_moving) {
        first_after_moving = c.t_s;
      }
    }
    if (!last_seen || (last_moving && !first_after_moving)) return std::nullopt;  // silent, or still moving at the end
    latest = std::max(latest, first_after_moving ? *first_after_moving : p.from_s);
  }
  return latest - p.from_s;
}

std::optional<double> resumedAfter(const FormationSeries& f, const std::vector<CommandSample>& cmds, const PhaseSpan& p,
                                   const std::set<int>& followers, std::optional<double> before_m) {
  if (!before_m) return std::nullopt;
  std::map<int, bool> following;  // per follower: its latest command is MODE_VELOCITY
  size_t c = 0;
  std::vector<size_t> order(cmds.size());
  for (size_t k = 0; k < cmds.size(); ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return cmds[a].t_s < cmds[b].t_s; });
  for (size_t k = 0; k < f.t_s.size(); ++k) {
    const double t = f.t_s[k];
    while (c < order.size() && cmds[order[c]].t_s <= t) {
      following[cmds[order[c]].id] = !cmds[order[c]].hover;
      ++c;
    }
    if (t < p.to_s) continue;
    const auto trailing = meanIn(f.t_s, f.mean_err_m, t - 1.0, t + 1e-9);
    const bool all_follow = std::all_of(followers.begin(), followers.end(), [&](int id) {
      const auto it = following.find(id);
      return it != following.end() && it->second;
    });
    if (trailing && *trailing <= *before_m + 0.05 && all_follow) return t - p.to_s;
  }
  return std::nullopt;
}

std::optional<double> followingAfter(const std::vector<CommandSample>& cmds, const PhaseSpan& p,
                                     const std::set<int>& followers) {
  std::vector<CommandSample> sorted(cmds);
  std::stable_sort(sorted.begin(), sorted.end(), [](const CommandSample& a, const CommandSample& b) { return a.t_s < b.t_s; });
  std::map<int, bool> following;
  for (const auto& c : sorted) {
    following[c.id] = !c.hover;
    if (c.t_s < p.to_s || followers.count(c.id) == 0) continue;
    const bool all = std::all_of(followers.begin(), followers.end(), [&](int id) {
      const auto it = following.find(id);
      return it != following.end() && it->second;
    });
    if (all) return c.t_s - p.to_s;
  }
  return std::nullopt;
}

}  // namespace

std::vector<PhaseFigures> evaluatePhases(const RunReport& report, const std::vector<CommandSample>& commands,
                                         const std::vector<PhaseSpan>& phases, const std::set<int>& followers) {
  std::vector<PhaseFigures> out;
  for (const auto& p : phases) {
    PhaseFigures f;
    f.span = p;
    if (report.has_primary) {
      const auto& bins = report.sources.at(report.primary).bins;
      std::vector<double> t, rel, head;
      for (const auto& b : bins) {
        t.push_back(b.t_s);
        rel.push_back(b.rel_err_m);
        head.push_back(b.heading_err_deg);
      }
      f.rel_err_mean_m = meanIn(t, rel, p.from_s, p.to_s);
      f.heading_err_mean_deg = meanIn(t, head, p.from_s, p.to_s);
    }
    double mx = 0;
    f.formation_err_mean_m = meanIn(report.formation.t_s, report.formation.mean_err_m, p.from_s, p.to_s, &mx);
    if (f.formation_err_mean_m) f.formation_err_max_m = mx;
    f.formation_err_end_m = meanIn(report.formation.t_s, report.formation.mean_err_m, p.to_s - 1.0, p.to_s);
    int inside = 0, hovering = 0;
    for (const auto& c : commands) {
      if (followers.count(c.id) == 0 || c.t_s < p.from_s || c.t_s >= p.to_s) continue;
      ++inside;
      hovering += c.speed_mps <= kHoverSpeedMps;
    }
    f.hover_fraction = inside > 0 ? static_cast<double>(hovering) / inside : 0.0;
    f.all_hovering_after_s = followers.empty() ? std::nullopt : allHoveringAfter(commands, p, followers);
    f.formation_err_before_m = meanIn(report.formation.t_s, report.formation.mean_err_m, p.from_s - 5.0, p.from_s);
    f.formation_resumed_after_s = resumedAfter(report.formation, commands, p, followers, f.formation_err_before_m);
    if (!followers.empty()) f.following_after_s = followingAfter(commands, p, followers);
    out.push_back(f);
  }
  return out;
}

}  // namespace glint::eval

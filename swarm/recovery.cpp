#include "swarm/recovery.hpp"

#include <algorithm>
#include <cmath>

namespace glint::eval {

namespace {

constexpr double kBinS = 0.1;

struct Side {
  std::map<long, std::pair<double, int>> bins;  // bin index -> (sum, count)
  void add(double t_s, double v) {
    auto& b = bins[std::lround(t_s / kBinS)];
    b.first += v;
    ++b.second;
  }
  // Mean over the bins in (t − window, t]; nullopt when none.
  std::optional<double> trailing(long bin, long window_bins) const {
    double sum = 0;
    int n = 0;
    for (auto it = bins.lower_bound(bin - window_bins + 1); it != bins.end() && it->first <= bin; ++it) {
      sum += it->second.first / it->second.second;
      ++n;
    }
    if (n == 0) return std::nullopt;
    return sum / n;
  }
};

std::optional<double> firstAfter(const std::vector<double>& times_s, double t_s) {
  std::optional<double> best;
  for (const double t : times_s)
    if (t > t_s && (!best || t < *best)) best = t;
  return best;
}

struct Comparison {
  std::string what;
  Side subject, others;
};

// The comparisons of a kill (recovery.hpp: "its error" by kind).
std::vector<Comparison> split(const std::string& kind, int id, const std::vector<EstimateError>& errors,
                              const FormationSeries& formation) {
  if (kind == "controller") {
    std::vector<Comparison> c(1);
    c[0].what = "its formation error";
    for (size_t k = 0; k < formation.t_s.size() && k < formation.err_m.size(); ++k)
      for (const auto& [agent, e] : formation.err_m[k]) (agent == id ? c[0].subject : c[0].others).add(formation.t_s[k], e);
    return c;
  }
  if (kind == "estimator") {
    std::vector<Comparison> c(1);
    c[0].what = "its estimates";
    for (const auto& e : errors) (e.observer == id ? c[0].subject : c[0].others).add(e.t_s, e.err_norm_m);
    return c;
  }
  std::vector<Comparison> c(2);  // agent
  c[0].what = "about it";
  c[1].what = "its observer";
  for (const auto& e : errors) {
    if (e.observer != id && e.target != id) {
      c[0].others.add(e.t_s, e.err_norm_m);
      c[1].others.add(e.t_s, e.err_norm_m);
    } else {
      (e.observer == id ? c[1] : c[0]).subject.add(e.t_s, e.err_norm_m);
    }
  }
  return c;
}

std::optional<double> ratioOver(const Side& subject, const Side& others, long from_bin, long to_bin, long window) {
  double sum = 0;
  int n = 0;
  for (long b = from_bin; b <= to_bin; ++b) {
    const auto s = subject.trailing(b, window), o = others.trailing(b, window);
    if (!s || !o || !(*o > 0)) continue;
    sum += *s / *o;
    ++n;
  }
  if (n == 0) return std::nullopt;
  return sum / n;
}

ErrorRecovery errorRecovery(const Comparison& c, double kill_s, double next_kill_s, const RecoveryParams& p) {
  ErrorRecovery r;
  r.what = c.what;
  const Side &subject = c.subject, &others = c.others;
  const long window = std::max(1L, std::lround(p.window_s / kBinS));
  const long kill_bin = std::lround(kill_s / kBinS);
  long last_bin = kill_bin;
  for (const Side* s : {&subject, &others})
    if (!s->bins.empty()) last_bin = std::max(last_bin, s->bins.rbegin()->first);
  last_bin = std::min(last_bin, std::lround(next_kill_s / kBinS) - 1);
  const long hold = std::lround(p.hold_s / kBinS), wait = std::lround(p.max_wait_s / kBinS);
  r.ratio_before = ratioOver(subject, others, kill_bin - std::lround(p.before_s / kBinS), kill_bin - 1, window);
  r.ratio_first_2s = ratioOver(subject, others, kill_bin + 1, std::min(last_bin, kill_bin + std::lround(2.0 / kBinS)), window);
  // The first bin from which every bin to the end of its hold passes.
  const auto backFrom = [&](double scale) -> std::optional<long> {
    const auto ok = [&](long b) {
      const auto s = subject.trailing(b, window), o = others.trailing(b, window);
      return s && o && *s <= scale * (1.0 + p.tolerance) * *o;
    };
    for (long start = kill_bin + 1; start <= std::min(last_bin, kill_bin + wait); ++start) {
      if (!ok(start)) continue;
      const long end = std::min(start + hold, last_bin);
      bool held = true;
      for (long b = start + 1; b <= end && held; ++b) held = ok(b);
      if (held) return start;
    }
    return std::nullopt;
  };
  if (const auto b = backFrom(1.0)) r.back_after_s = *b * kBinS - kill_s;
  if (!r.ratio_before) return r;
  if (const auto b = backFrom(*r.ratio_before)) {
    r.back_vs_before_after_s = *b * kBinS - kill_s;
    r.ratio_5s_after_back = ratioOver(subject, others, *b, std::min(last_bin, *b + std::lround(5.0 / kBinS)), window);
  }
  return r;
}

// The latest of the comparisons' times; nullopt when any is.
std::optional<double> latest(const std::vector<ErrorRecovery>& errors, std::optional<double> ErrorRecovery::*field) {
  std::optional<double> out;
  for (const auto& e : errors) {
    if (!(e.*field)) return std::nullopt;
    out = std::max(out.value_or(*(e.*field)), *(e.*field));
  }
  return out;
}

}  // namespace

std::vector<Recovery> recoveries(const std::vector<KillRecord>& kills,
                                 const std::map<std::string, std::vector<double>>& restart_times_s,
                                 const std::map<std::string, std::vector<double>>& output_times_s,
                                 const std::vector<EstimateError>& errors, const FormationSeries& formation,
                                 const RecoveryParams& params) {
  std::vector<Recovery> out;
  for (size_t k = 0; k < kills.size(); ++k) {
    const KillRecord& kill = kills[k];
    Recovery r;
    r.process = kill.process;
    r.killed_at_s = kill.at_s;
    const size_t dash = kill.process.rfind('-');
    if (dash == std::string::npos || kill.process.rfind("glint-", 0) != 0) continue;
    r.kind = kill.process.substr(6, dash - 6);
    try {
      r.id = std::stoi(kill.process.substr(dash + 1));
    } catch (const std::exception&) {
      continue;
    }
    if (r.kind != "estimator" && r.kind != "agent" && r.kind != "controller") continue;
    if (const auto it = restart_times_s.find(kill.process); it != restart_times_s.end())
      if (const auto t = firstAfter(it->second, kill.at_s)) r.restarted_after_s = *t - kill.at_s;
    const std::string channel = (r.kind == "estimator" ? "REL_POSE_" : r.kind == "agent" ? "AGENT_STATE_" : "CMD_VEL_") +
                                std::to_string(r.id);
    if (const auto it = output_times_s.find(channel); it != output_times_s.end())
      if (const auto t = firstAfter(it->second, kill.at_s)) r.output_back_after_s = *t - kill.at_s;
    if (r.kind == "estimator") {
      std::optional<double> first;
      for (const auto& e : errors)
        if (e.observer == r.id && e.t_s > kill.at_s && (!first || e.t_s < *first)) first = e.t_s;
      if (first) r.valid_back_after_s = *first - kill.at_s;
    }
    // The comparison stops at the next kill, whatever it hits.
    const double next_kill_s = k + 1 < kills.size() ? kills[k + 1].at_s : 1e8;  // bins stay far from overflow
    for (const Comparison& c : split(r.kind, r.id, errors, formation))
      r.errors.push_back(errorRecovery(c, kill.at_s, std::max(next_kill_s, kill.at_s), params));
    r.error_back_after_s = latest(r.errors, &ErrorRecovery::back_after_s);
    r.error_back_vs_before_after_s = latest(r.errors, &ErrorRecovery::back_vs_before_after_s);
    if (!r.errors.empty()) {
      r.ratio_before = r.errors[0].ratio_before;
      r.ratio_first_2s = r.errors[0].ratio_first_2s;
    }
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace glint::eval

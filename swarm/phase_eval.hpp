// Figures per phase of a run (glint-eval, with the phases of a scenario with faults): the
// relative, heading and formation errors inside each named time span, whether every follower
// hovered (and from when), and how long the formation took to resume after the span. Plain C++
// over the evaluation's structs; no LCM.
//
// Times are seconds from the run's time origin t0 (the first TRUTH sample), like every series of
// the RunReport.
#pragma once

#include <optional>
#include <set>
#include <string>
#include <vector>

#include "swarm/eval.hpp"

namespace glint::eval {

// One velocity command a controller sent (CMD_VEL_<id>).
struct CommandSample {
  double t_s = 0.0;
  int id = -1;
  double speed_mps = 0.0;  // norm of the commanded velocity
  bool hover = false;      // MODE_HOVER
};

struct PhaseSpan {
  std::string name;
  double from_s = 0.0, to_s = 0.0;
};

// A follower counts as hovering while it commands at most this speed (and says so or not).
inline constexpr double kHoverSpeedMps = 0.05;

struct PhaseFigures {
  PhaseSpan span;
  std::optional<double> rel_err_mean_m, heading_err_mean_deg;  // the primary source's bins inside
  std::optional<double> formation_err_mean_m, formation_err_max_m;
  std::optional<double> formation_err_end_m;  // mean over the phase's last second
  double hover_fraction = 0.0;                // follower commands at <= kHoverSpeedMps, of all inside
  // From the phase's start: every follower commands <= kHoverSpeedMps from then to the phase's end
  // (unset: some follower did not, or sent nothing).
  std::optional<double> all_hovering_after_s;
  // From the phase's end: the formation error's 1 s trailing mean back within 0.05 m of its mean
  // over the 5 s before the phase, with every follower commanding MODE_VELOCITY (unset: never).
  std::optional<double> formation_resumed_after_s;
  std::optional<double> formation_err_before_m;  // that 5 s mean
  // From the phase's end: every follower's latest command is MODE_VELOCITY again (unset: never).
  std::optional<double> following_after_s;
};

std::vector<PhaseFigures> evaluatePhases(const RunReport& report, const std::vector<CommandSample>& commands,
                                         const std::vector<PhaseSpan>& phases, const std::set<int>& followers);

}  // namespace glint::eval

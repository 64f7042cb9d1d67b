// What a process's bus does wrong on purpose (testing only; everything off by default): the
// network faults a wireless LAN shows, receive side, and a wrong host clock. The injector that
// applies it is runtime/fault_injector.hpp; docs/faults.md describes the model.
//
// Times of the schedules are message time in seconds (the utime a message carries / 1e6; the
// simulator's clock starts at 0), so a run with faults is reproducible whatever the CPU load.
#pragma once

#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "runtime/cli_checks.hpp"

namespace glint::runtime {

// [from_s, to_s) of message time.
struct TimeWindow {
  double from_s = 0.0, to_s = 0.0;
  bool contains(int64_t utime) const { return utime >= from_s * 1e6 && utime < to_s * 1e6; }
};

struct FaultSpec {
  double loss = 0.0;               // independent receive-side loss, probability per message
  double burst_loss = 0.0;         // Gilbert-Elliott: long-run fraction of messages lost in bursts
  double burst_length = 1.0;       // Gilbert-Elliott: mean burst length, messages (>= 1)
  double delay_ms = 0.0;           // added receive delay, ms of message time
  double jitter_ms = 0.0;          // its standard deviation (normal, clipped at zero delay)
  double duplicate = 0.0;          // probability a message is delivered twice
  double reorder = 0.0;            // probability a message is held back behind the next one
  std::vector<TimeWindow> partition;  // this process hears nobody
  std::vector<TimeWindow> mute;       // nobody hears this process
  double clock_offset_ms = 0.0;    // this host's clock error at message time 0
  double clock_drift_ppm = 0.0;    // and its rate error
  // The inputs this host stamps with its own clock (the sensors): the clock error applies to these.
  std::string clock_channels = "ODOM_[0-9]+|UWB_RANGE|TRUTH|CAMERA_[0-9]+";
  uint64_t seed = 1;

  bool networkFaults() const {
    return loss > 0 || burst_loss > 0 || delay_ms > 0 || jitter_ms > 0 || duplicate > 0 || reorder > 0 ||
           !partition.empty() || !mute.empty();
  }
  bool clockFaults() const { return clock_offset_ms != 0 || clock_drift_ppm != 0; }
  bool any() const { return networkFaults() || clockFaults(); }
};

// Bounds: probabilities in [0, 0.95] (a link that loses everything is a partition, say so); a
// delay up to 10 s; a clock error up to 10 s and 1000 ppm (a wrong clock, not a broken one);
// windows within a day of message time.
inline constexpr double kMaxFaultProbability = 0.95;
inline constexpr double kMaxFaultDelayMs = 10000.0;
inline constexpr double kMaxClockOffsetMs = 10000.0;
inline constexpr double kMaxClockDriftPpm = 1000.0;
inline constexpr double kMaxWindowS = 86400.0;

// "T1:T2" -> a window; false with *why on anything else (not finite, negative, T2 <= T1, ...).
inline bool parseTimeWindow(const std::string& text, TimeWindow* w, std::string* why) {
  const auto colon = text.find(':');
  double a = 0, b = 0;
  if (colon == std::string::npos || !cli::detail::parseFinite(text.substr(0, colon), &a) ||
      !cli::detail::parseFinite(text.substr(colon + 1), &b)) {
    *why = "'" + text + "' is not FROM:TO in seconds of message time";
    return false;
  }
  if (a < 0 || b > kMaxWindowS || b <= a) {
    *why = "'" + text + "' needs 0 <= FROM < TO <= " + cli::detail::number(kMaxWindowS);
    return false;
  }
  *w = TimeWindow{a, b};
  return true;
}

inline std::string windowArg(const TimeWindow& w) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.17g:%.17g", w.from_s, w.to_s);
  return buf;
}

// The check of the whole spec (the same bounds as the command line's, for specs built in code,
// e.g. from a scenario's faults section); empty when fine.
inline std::string checkFaultSpec(const FaultSpec& s) {
  const auto prob = [](const char* name, double p) -> std::string {
    if (!std::isfinite(p) || p < 0 || p > kMaxFaultProbability)
      return std::string(name) + ": " + cli::detail::number(p) + " is not in [0, " +
             cli::detail::number(kMaxFaultProbability) + "]";
    return {};
  };
  for (const auto& e : {prob("loss", s.loss), prob("burst_loss", s.burst_loss), prob("duplicate", s.duplicate),
                        prob("reorder", s.reorder)})
    if (!e.empty()) return e;
  if (!std::isfinite(s.burst_length) || s.burst_length < 1 || s.burst_length > 1e4)
    return "burst_length: " + cli::detail::number(s.burst_length) + " is not in [1, 10000]";
  // Gilbert-Elliott: P(good -> bad) = q / (L (1 - q)) must be a probability.
  if (s.burst_loss > 0 && s.burst_loss / (s.burst_length * (1.0 - s.burst_loss)) > 1.0)
    return "burst_loss: " + cli::detail::number(s.burst_loss) + " needs bursts longer than " +
           cli::detail::number(s.burst_length) + " messages";
  if (!std::isfinite(s.delay_ms) || s.delay_ms < 0 || s.delay_ms > kMaxFaultDelayMs) return "delay_ms out of [0, 10000]";
  if (!std::isfinite(s.jitter_ms) || s.jitter_ms < 0 || s.jitter_ms > kMaxFaultDelayMs) return "jitter_ms out of [0, 10000]";
  if (!std::isfinite(s.clock_offset_ms) || std::abs(s.clock_offset_ms) > kMaxClockOffsetMs)
    return "clock_offset_ms out of [-10000, 10000]";
  if (!std::isfinite(s.clock_drift_ppm) || std::abs(s.clock_drift_ppm) > kMaxClockDriftPpm)
    return "clock_drift_ppm out of [-1000, 1000]";
  for (const auto* list : {&s.partition, &s.mute})
    for (const auto& w : *list)
      if (!(w.from_s >= 0 && w.to_s > w.from_s && w.to_s <= kMaxWindowS)) return "a time window is not 0 <= FROM < TO <= 86400";
  return {};
}

namespace detail {
// A repeatable FROM:TO option bound to a window list, each value checked.
inline void addWindowOption(CLI::App& app, const std::string& name, std::vector<TimeWindow>* windows,
                            const std::string& help) {
  app.add_option_function<std::vector<std::string>>(
         name,
         [windows, name](const std::vector<std::string>& values) {
           for (const auto& v : values) {
             TimeWindow w;
             std::string why;
             if (!parseTimeWindow(v, &w, &why)) throw CLI::ValidationError(name, why);
             windows->push_back(w);
           }
         },
         help)
      ->type_name("FROM:TO")
      ->allow_extra_args(false);
}
}  // namespace detail

// --fault-* and --clock-* on every process (through addCommonOptions).
inline void addFaultOptions(CLI::App& app, FaultSpec& s) {
  using cli::InRange;
  const double p = kMaxFaultProbability;
  app.add_option("--fault-loss", s.loss, "testing: independent receive-side loss probability")->check(InRange(0.0, p));
  app.add_option("--fault-burst-loss", s.burst_loss, "testing: bursty (Gilbert-Elliott) loss, long-run fraction")
      ->check(InRange(0.0, p));
  app.add_option("--fault-burst-length", s.burst_length, "testing: mean burst length, messages")->check(InRange(1.0, 1e4));
  app.add_option("--fault-delay-ms", s.delay_ms, "testing: added receive delay, ms of message time")
      ->check(InRange(0.0, kMaxFaultDelayMs));
  app.add_option("--fault-jitter-ms", s.jitter_ms, "testing: standard deviation of the delay, ms")
      ->check(InRange(0.0, kMaxFaultDelayMs));
  app.add_option("--fault-duplicate", s.duplicate, "testing: probability a message is delivered twice")
      ->check(InRange(0.0, p));
  app.add_option("--fault-reorder", s.reorder, "testing: probability a message is delivered after the next")
      ->check(InRange(0.0, p));
  detail::addWindowOption(app, "--fault-partition", &s.partition,
                          "testing: hear nobody during FROM:TO (s of message time; repeatable)");
  detail::addWindowOption(app, "--fault-mute", &s.mute,
                          "testing: nobody hears this process during FROM:TO (s of message time; repeatable)");
  app.add_option("--fault-seed", s.seed, "testing: seed of the fault draws")->check(CLI::NonNegativeNumber);
  app.add_option("--clock-offset-ms", s.clock_offset_ms, "testing: this host's clock error, ms")
      ->check(InRange(-kMaxClockOffsetMs, kMaxClockOffsetMs));
  app.add_option("--clock-drift-ppm", s.clock_drift_ppm, "testing: this host's clock rate error, ppm")
      ->check(InRange(-kMaxClockDriftPpm, kMaxClockDriftPpm));
  app.add_option("--clock-channels", s.clock_channels, "testing: inputs stamped by this host's clock (regex)");
}

// The arguments that give a process exactly this spec (only what differs from the default).
inline std::vector<std::string> faultArgs(const FaultSpec& s) {
  std::vector<std::string> a;
  const auto num = [&](const char* opt, double v, double def) {
    if (v == def) return;
    char buf[40];
    std::snprintf(buf, sizeof(buf), "%.17g", v);
    a.insert(a.end(), {opt, buf});
  };
  num("--fault-loss", s.loss, 0.0);
  num("--fault-burst-loss", s.burst_loss, 0.0);
  num("--fault-burst-length", s.burst_length, 1.0);
  num("--fault-delay-ms", s.delay_ms, 0.0);
  num("--fault-jitter-ms", s.jitter_ms, 0.0);
  num("--fault-duplicate", s.duplicate, 0.0);
  num("--fault-reorder", s.reorder, 0.0);
  for (const auto& w : s.partition) a.insert(a.end(), {"--fault-partition", windowArg(w)});
  for (const auto& w : s.mute) a.insert(a.end(), {"--fault-mute", windowArg(w)});
  num("--clock-offset-ms", s.clock_offset_ms, 0.0);
  num("--clock-drift-ppm", s.clock_drift_ppm, 0.0);
  if (s.any()) a.insert(a.end(), {"--fault-seed", std::to_string(s.seed)});
  if (s.clockFaults() && s.clock_channels != FaultSpec{}.clock_channels)
    a.insert(a.end(), {"--clock-channels", s.clock_channels});
  return a;
}

// The same, as one line for a log.
inline std::string faultArgsText(const FaultSpec& s) {
  std::string t;
  for (const auto& a : faultArgs(s)) t += (t.empty() ? "" : " ") + a;
  return t;
}

}  // namespace glint::runtime

// glint-uwb-calibrate: the antenna-delay calibration of one UWB pair at a known distance, from a
// glint log (the UWB_RANGE records between two aircraft) or a raw LinkTrack capture (one node's
// distances). Prints the estimate (uwb/antenna_calibration.hpp) and what to do with it.
// Exit 0: a good estimate; 1: too few ranges, a failed check or unreadable input; 2: bad usage.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <glint/uwb_range_t.hpp>

#include "lcmtypes/check.hpp"
#include "runtime/cli_checks.hpp"
#include "runtime/log_file.hpp"
#include "uwb/antenna_calibration.hpp"

namespace {

using glint::uwb::CalibrationParams;
using glint::uwb::CalibrationResult;

struct Options {
  std::string log, pair, capture, channel = "UWB_RANGE", ci = "normal";
  double node = -1, sender = -2;
  double min_ranges = 30, resamples = 1000, seed = 1;
  CalibrationParams params;
};

// "A:B" -> the two aircraft ids; false when it is not that.
bool parsePair(const std::string& text, int* a, int* b) {
  int n = 0;
  if (std::sscanf(text.c_str(), "%d:%d%n", a, b, &n) != 2 || n != static_cast<int>(text.size())) return false;
  return *a >= 0 && *a <= 1023 && *b >= 0 && *b <= 1023 && *a != *b;
}

// The pair's ranges from a glint log; with no pair given, the log's only pair. Empty + message on failure.
std::vector<double> logRanges(const Options& o, std::string* error) {
  glint::runtime::LogReader reader(o.log);
  if (!reader.good()) {
    *error = "cannot open " + o.log;
    return {};
  }
  int want_a = -1, want_b = -1;
  if (!o.pair.empty()) parsePair(o.pair, &want_a, &want_b);
  std::map<std::pair<int, int>, std::vector<double>> per_pair;
  std::map<std::pair<int, int>, std::set<int>> senders;
  glint::runtime::LogRecord rec;
  int64_t bad = 0;
  while (reader.next(&rec)) {
    if (rec.channel != o.channel) continue;
    glint::uwb_range_t m;
    if (!glint::lcmtypes::decodeChecked(rec.data.data(), rec.data.size(), &m)) {
      ++bad;
      continue;
    }
    if (o.sender >= -1 && m.sender_id != static_cast<int>(o.sender)) continue;
    const std::pair<int, int> key{std::min(m.initiator_id, m.responder_id), std::max(m.initiator_id, m.responder_id)};
    per_pair[key].push_back(m.range_m);
    senders[key].insert(m.sender_id);
  }
  std::printf("source: log %s, channel %s (%lld undecodable, %lld corrupt records)\n", o.log.c_str(), o.channel.c_str(),
              static_cast<long long>(bad), static_cast<long long>(reader.corruptRecords()));
  std::pair<int, int> key{std::min(want_a, want_b), std::max(want_a, want_b)};
  if (o.pair.empty()) {
    if (per_pair.size() != 1) {
      *error = per_pair.empty() ? "no range on " + o.channel : "ranges between several pairs: choose one with --pair";
      for (const auto& [k, v] : per_pair) std::printf("  pair %d:%d  %zu ranges\n", k.first, k.second, v.size());
      return {};
    }
    key = per_pair.begin()->first;
  }
  const auto it = per_pair.find(key);
  if (it == per_pair.end()) {
    *error = "no range between " + std::to_string(key.first) + " and " + std::to_string(key.second);
    return {};
  }
  std::printf("pair: %d:%d, published by", key.first, key.second);
  for (int s : senders[key]) std::printf(" %d", s);
  std::printf("%s\n", senders[key].size() > 1 ? " (both ends: each exchange may count twice; --sender S takes one)" : "");
  return it->second;
}

void print(const CalibrationResult& r, const CalibrationParams& p) {
  std::printf("distance_m: %.4f\n", p.distance_m);
  std::printf("ranges: %zu (invalid %zu)\n", r.n_input, r.n_invalid);
  std::printf("used: %zu\n", r.n_used);
  std::printf("rejected: %zu (above %zu, below %zu; window [%.4f, %.4f] m, k = %.1f)\n", r.nRejected(),
              r.n_rejected_high, r.n_rejected_low, r.window_low_m, r.window_high_m, p.reject_k);
  std::printf("median_m: %.4f\n", r.median_m);
  std::printf("trimmed_mean_m: %.4f\n", r.trimmed_mean_m);
  std::printf("robust_sigma_m: %.4f (1.4826 MAD; sd of the used ranges %.4f)\n", r.robust_sigma_m, r.sd_used_m);
  std::printf("median_bias_m: %+.4f\n", r.median_bias_m);
  std::printf("bias_m: %+.4f\n", r.bias_m);
  std::printf("ci_m: [%+.4f, %+.4f] (%.0f %%, %s)\n", r.ci_low_m, r.ci_high_m, 100.0 * p.confidence,
              r.ci == glint::uwb::CiMethod::kBootstrap ? "percentile bootstrap, fixed seed" : "normal, 1.96 sd/sqrt(used)");
}

// A whole number (ids, counts, the seed): checked after InRange, so the text is a finite number.
CLI::Validator Whole() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        const double v = std::strtod(text.c_str(), nullptr);
        return v == std::floor(v) ? std::string() : text + " is not a whole number";
      },
      "WHOLE", "Whole");
}

void addOptions(CLI::App& app, Options& o) {
  namespace cli = glint::runtime::cli;
  app.add_option("--distance-m", o.params.distance_m, "the tape-measured antenna-to-antenna distance D, m")
      ->required()->check(cli::InRange(0.05, 1000.0));
  auto* log = app.add_option("--log", o.log, "a glint log (lcm-logger format) with UWB_RANGE records");
  auto* capture = app.add_option("--capture", o.capture, "a raw LinkTrack capture (the module's serial bytes)");
  log->excludes(capture);
  app.add_option("--pair", o.pair, "with --log: the two aircraft A:B (default: the log's only pair)")->needs(log)
      ->check([](const std::string& t) { int a, b; return parsePair(t, &a, &b) ? std::string() : t + " is not A:B (0..1023, A != B)"; });
  app.add_option("--sender", o.sender, "with --log: only the records this aircraft published (default: all)")
      ->needs(log)->check(cli::InRange(-1, 1023))->check(Whole());
  app.add_option("--channel", o.channel, "with --log: the channel (default UWB_RANGE)")->needs(log);
  app.add_option("--node", o.node, "with --capture: the remote node id (default: the capture's only one)")
      ->needs(capture)->check(cli::InRange(0, 255))->check(Whole());
  app.add_option("--k", o.params.reject_k, "outlier window half-width in sigmas (default 3; docs/uwb.md)")->check(cli::InRange(1, 10));
  app.add_option("--min-ranges", o.min_ranges, "refuse fewer (default 30)")->check(cli::InRange(2, 1e8))->check(Whole());
  app.add_option("--max-sigma-m", o.params.max_sigma_m, "refuse a larger robust sigma (default 0.15)")->check(cli::InRange(0.001, 10));
  app.add_option("--max-rejected-share", o.params.max_rejected_share, "refuse more outliers (default 0.3)")
      ->check(cli::InRange(0, 1));
  app.add_option("--max-bias-m", o.params.max_abs_bias_m, "refuse a larger |bias| (default 0.5)")->check(cli::InRange(0.001, 100));
  app.add_option("--ci", o.ci, "normal (default) or bootstrap")->check(CLI::IsMember({"normal", "bootstrap"}));
  app.add_option("--resamples", o.resamples, "bootstrap resamples (default 1000)")->check(cli::InRange(100, 1e6))->check(Whole());
  app.add_option("--seed", o.seed, "bootstrap seed (default 1)")->check(cli::InRange(0, 4294967295.0))->check(Whole());
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"glint-uwb-calibrate: a UWB pair's range bias at a known distance (antenna-delay calibration)"};
  Options o;
  addOptions(app, o);
  if (const int code = glint::runtime::cli::parse(app, argc, argv); code >= 0) return code;
  if (o.log.empty() == o.capture.empty()) {
    std::cerr << "glint-uwb-calibrate: give one of --log or --capture\n";
    return 2;
  }
  o.params.min_ranges = static_cast<std::size_t>(o.min_ranges);
  o.params.ci = o.ci == "bootstrap" ? glint::uwb::CiMethod::kBootstrap : glint::uwb::CiMethod::kNormal;
  o.params.bootstrap_resamples = static_cast<int>(o.resamples);
  o.params.bootstrap_seed = static_cast<uint64_t>(o.seed);
  std::vector<double> ranges;
  std::string error;
  if (!o.log.empty()) {
    ranges = logRanges(o, &error);
  } else {
    try {
      const glint::uwb::CaptureRanges c = glint::uwb::captureRanges(o.capture, static_cast<int>(o.node));
      std::printf("source: capture %s, node %d (%llu frames, %llu checksum failures, %llu bytes skipped)\n", o.capture.c_str(),
                  c.node, static_cast<unsigned long long>(c.frames), static_cast<unsigned long long>(c.checksum_failures),
                  static_cast<unsigned long long>(c.bytes_skipped));
      ranges = c.ranges_m;
    } catch (const std::exception& e) {
      error = e.what();
    }
  }
  if (!error.empty()) {
    std::fprintf(stderr, "glint-uwb-calibrate: %s\n", error.c_str());
    return 1;
  }
  const CalibrationResult r = glint::uwb::calibrateAntennaDelay(ranges, o.params);
  print(r, o.params);
  if (!r.ok) {
    std::printf("result: refused: %s\n", r.why.c_str());
    return 1;
  }
  std::printf("result: ok\n%s", glint::uwb::calibrationAdvice(r).c_str());
  return 0;
}

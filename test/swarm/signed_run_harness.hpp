// What the signed-swarm tests (test_signed_swarm, test_identity_swarm) share: a live run's
// figures and refusals, glint-eval's formation error of a log, and the two log operations of the
// deterministic proof — a copy of a log without some records, and a log's records as one string
// of channels and bytes (to compare replays byte for byte).
#pragma once

#include <chrono>
#include <cmath>
#include <functional>
#include <map>
#include <optional>
#include <regex>
#include <string>
#include <vector>

#include "process_harness.hpp"
#include "runtime/log_file.hpp"
#include "runtime/signing.hpp"

namespace glint::testing {

struct SwarmRun {
  int exit_code = -1;
  std::string output, dir;
  double formation_error_m = NAN;           // the launcher's mean over the run
  std::map<std::string, int64_t> rejected;  // per STATUS_ channel: the largest rejected_inputs heard
  int64_t attacks = 0;                      // messages the attacker sent
};

// The launcher's last line: "formation error over the run: mean X m".
inline double formationMean(const std::string& output) {
  std::smatch m;
  static const std::regex re("formation error over the run: mean ([0-9.]+) m");
  return std::regex_search(output, m, re) ? std::stod(m[1]) : NAN;
}

// Refusals heard on the STATUS_ channels starting with prefix, summed.
inline int64_t rejectedOn(const SwarmRun& run, const std::string& prefix) {
  int64_t n = 0;
  for (const auto& [channel, count] : run.rejected)
    if (channel.rfind(prefix, 0) == 0) n += count;
  return n;
}

// glint-eval's formation error mean of a log (args: --swarm-key K or --permissions P), nullopt
// when it fails or has none.
inline std::optional<double> evalFormationMean(const std::string& log, const std::vector<std::string>& args,
                                               const std::string& out) {
  std::vector<std::string> argv{binDir() + "/glint-eval", log, "--out", out, "--no-plots"};
  argv.insert(argv.end(), args.begin(), args.end());
  Child eval(argv, out + ".log");
  if (eval.waitExit(std::chrono::seconds(60)) != 0) return std::nullopt;
  const auto summary = readJson(out + "/summary.json");
  const auto& mean = summary["formation_error_m"]["mean"];
  if (!mean.is_number()) return std::nullopt;
  return mean.get<double>();
}

// Copies the log without the records cut() picks; returns how many were cut.
inline int64_t copyLogWithout(const std::string& in, const std::string& out,
                              const std::function<bool(const runtime::LogRecord&)>& cut) {
  runtime::LogReader reader(in);
  runtime::LogWriter writer(out);
  runtime::LogRecord record;
  int64_t n = 0;
  while (reader.next(&record)) {
    if (cut(record)) {
      ++n;
      continue;
    }
    writer.write(record.timestamp_us, record.channel, record.data.data(), static_cast<uint32_t>(record.data.size()));
  }
  writer.flush();
  return n;
}

// The records keep() picks, in order: channel, size and bytes of each, as one string.
inline std::string recordsWhere(const std::string& path, const std::function<bool(const runtime::LogRecord&)>& keep) {
  runtime::LogReader reader(path);
  runtime::LogRecord record;
  std::string out;
  while (reader.next(&record)) {
    if (!keep(record)) continue;
    out += record.channel + '\n' + std::to_string(record.data.size()) + '\n';
    out.append(record.data.begin(), record.data.end());
  }
  return out;
}

// The signature trailer of a record (kNone: unsigned).
inline runtime::TrailerParse trailerOf(const runtime::LogRecord& record, runtime::SignatureTrailer* t) {
  return runtime::parseTrailer(record.data.data(), static_cast<uint32_t>(record.data.size()), t);
}

}  // namespace glint::testing

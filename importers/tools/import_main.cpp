// glint-import FORMAT SRC --out LOG [--seed N] [--odometry-noise MPS]
// glint-import mavlink FILE --out LOG [--aircraft SYSID:ID,...] [--format tlog|raw]
//
// A public UWB dataset as a glint log (importers/dataset_log.hpp): FORMAT tiers (TIERS
// cooperative UWB, wheel odometry) or miluv (MILUV, odometry made from motion capture). Or a
// recorded MAVLink telemetry stream as the ODOM_<i> the live bridge would have published
// (importers/mavlink_log.hpp). Prints
// what it read, used and did not use; every problem with the input is an error naming the file
// and the line (exit 1). glint-replay LOG --out LOG2 then glint-eval LOG2 evaluate it against the
// motion capture like a recorded run.
//
// Exit codes: 0 written, 1 bad input (nothing written), 2 bad usage or the log cannot be written.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>

#include "importers/csv_table.hpp"
#include "importers/dataset_log.hpp"
#include "importers/mavlink_log.hpp"
#include "importers/miluv.hpp"
#include "importers/tiers.hpp"
#include "runtime/cli_checks.hpp"

namespace {

int importMavlink(const std::string& src, const std::string& out, const std::string& capture,
                  const std::string& aircraft) {
  glint::importers::MavlinkImportOptions options;
  const bool tlog = capture.empty() ? std::filesystem::path(src).extension() == ".tlog" : capture == "tlog";
  options.format = tlog ? glint::importers::MavlinkCapture::kTlog : glint::importers::MavlinkCapture::kRaw;
  glint::importers::MavlinkImportReport r;
  try {
    options.aircraft = glint::importers::parseAircraftMap(aircraft);
    r = glint::importers::importMavlinkLog(src, options, out);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "glint-import: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "glint-import: error: %s\n", e.what());
    return 1;
  }
  const auto& p = r.parser;
  std::printf("glint-import: mavlink %s (%s) -> %s\n", src.c_str(), tlog ? "tlog" : "raw capture", out.c_str());
  if (tlog) std::printf("  records: %lld, bytes that were no record: %lld\n", static_cast<long long>(r.records),
                        static_cast<long long>(r.records_corrupt));
  std::printf("  frames: %llu good (%llu MAVLink 1), %llu CRC failures, %llu unknown ids skipped, %llu bytes of garbage skipped\n",
              static_cast<unsigned long long>(p.frames), static_cast<unsigned long long>(p.frames_v1),
              static_cast<unsigned long long>(p.crc_errors), static_cast<unsigned long long>(p.unknown_ids),
              static_cast<unsigned long long>(p.bytes_skipped));
  for (const auto& [name, n] : r.messages) std::printf("    %-30s %lld\n", name.c_str(), static_cast<long long>(n));
  for (const auto& [id, n] : r.odometry) {
    const auto& t = r.telemetry[id];
    std::printf("  aircraft %d: %lld ODOM_%d written; skipped: %lld out of bounds, %lld without attitude, %lld time "
                "not advancing, %lld in an unsupported frame; autopilot lost %lld times\n",
                id, static_cast<long long>(n), id, static_cast<long long>(t.out_of_bounds),
                static_cast<long long>(t.no_attitude), static_cast<long long>(t.time_refused),
                static_cast<long long>(t.unsupported_frame), static_cast<long long>(r.autopilot_lost[id]));
  }
  for (const auto& note : r.notes) std::printf("  note: %s\n", note.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string format, src, out, capture, aircraft;
  glint::importers::MiluvOptions miluv;
  int64_t seed = 1;
  CLI::App app{"glint-import: a public UWB dataset (tiers, miluv) or MAVLink telemetry (mavlink) as a glint log"};
  app.add_option("FORMAT", format, "tiers, miluv or mavlink")
      ->required()
      ->check(CLI::IsMember({"tiers", "miluv", "mavlink"}));
  app.add_option("SRC", src, "the dataset's folder (mavlink: the telemetry file)")->required();
  app.add_option("--format", capture, "mavlink: tlog (timestamped packets) or raw (bytes); default: by the name")
      ->check(CLI::IsMember({"tlog", "raw"}));
  app.add_option("--aircraft", aircraft, "mavlink: SYSID:ID,... (default: aircraft id = system id - 1)");
  app.add_option("--out", out, "the log to write (overwritten)")->required();
  app.add_option("--seed", seed, "miluv: seed of the odometry noise and heading offsets")
      ->check(glint::runtime::cli::InRange(int64_t{0}, int64_t{1} << 40));
  app.add_option("--odometry-noise", miluv.odometry_noise_mps,
                 "miluv: white noise on the mocap-derived velocity, m/s per axis (default 0.05)")
      ->check(glint::runtime::cli::InRange(0.0, 1.0));
  if (const int code = glint::runtime::cli::parse(app, argc, argv); code >= 0) return code;
  if (format == "mavlink") return importMavlink(src, out, capture, aircraft);
  miluv.seed = static_cast<uint64_t>(seed);
  glint::importers::Dataset d;
  try {
    d = format == "tiers" ? glint::importers::importTiers(src) : glint::importers::importMiluv(src, miluv);
  } catch (const glint::importers::ImportError& e) {
    std::fprintf(stderr, "glint-import: error: %s\nglint-import: nothing written\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "glint-import: error: %s\nglint-import: nothing written\n", e.what());
    return 1;
  }
  glint::importers::LogCounts c;
  try {
    c = glint::importers::writeDatasetLog(d, out);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "glint-import: error: %s\n", e.what());
    return 2;
  }
  std::printf("glint-import: %s %s -> %s\n%s", format.c_str(), d.source.c_str(), out.c_str(),
              glint::importers::describe(d).c_str());
  std::printf("  odometry: %s\n  height: %s\n", d.odometry.c_str(), d.height.c_str());
  std::printf("  written: %lld ODOM, %lld UWB_RANGE, %lld AGENT_STATE, %lld TRUTH, 1 DATASET; %zu robots\n",
              static_cast<long long>(c.odometry), static_cast<long long>(c.ranges),
              static_cast<long long>(c.agent_states), static_cast<long long>(c.truth), d.robots.size());
  if (c.refused > 0) {
    std::printf("  refused by the agents' broadcast builders: %lld\n", static_cast<long long>(c.refused));
    for (const auto& r : c.refusals) std::printf("    %s\n", r.c_str());
  }
  return 0;
}

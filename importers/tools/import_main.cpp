// glint-import FORMAT SRC --out LOG [--seed N] [--odometry-noise MPS]
//
// A public UWB dataset as a glint log (importers/dataset_log.hpp): FORMAT tiers (TIERS
// cooperative UWB, wheel odometry) or miluv (MILUV, odometry made from motion capture). Prints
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
#include "importers/miluv.hpp"
#include "importers/tiers.hpp"
#include "runtime/cli_checks.hpp"

int main(int argc, char** argv) {
  std::string format, src, out;
  glint::importers::MiluvOptions miluv;
  int64_t seed = 1;
  CLI::App app{"glint-import: a public UWB dataset (tiers, miluv) as a glint log"};
  app.add_option("FORMAT", format, "tiers or miluv")->required()->check(CLI::IsMember({"tiers", "miluv"}));
  app.add_option("SRC", src, "the dataset's folder")->required();
  app.add_option("--out", out, "the log to write (overwritten)")->required();
  app.add_option("--seed", seed, "miluv: seed of the odometry noise and heading offsets")
      ->check(glint::runtime::cli::InRange(int64_t{0}, int64_t{1} << 40));
  app.add_option("--odometry-noise", miluv.odometry_noise_mps,
                 "miluv: white noise on the mocap-derived velocity, m/s per axis (default 0.05)")
      ->check(glint::runtime::cli::InRange(0.0, 1.0));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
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

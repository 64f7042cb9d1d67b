// glint-export mcap LOG --out FILE.mcap: a glint LCM log as an MCAP file that Foxglove (or
// Lichtblick) and PlotJuggler open (export/mcap_export.hpp). Prints what it wrote and skipped.
#include <chrono>
#include <cstdio>
#include <iostream>

#include "export/mcap_export.hpp"
#include "runtime/cli_checks.hpp"

int main(int argc, char** argv) {
  CLI::App app{"glint-export: a glint LCM log in another format"};
  app.require_subcommand(1);
  std::string log_path, out_path;
  auto* mcap = app.add_subcommand("mcap", "MCAP with JSON messages and a JSON Schema per type (Foxglove, PlotJuggler)");
  mcap->add_option("LOG", log_path, "a glint LCM log")->required()->check(CLI::ExistingFile);
  mcap->add_option("--out", out_path, "the MCAP file to write")->required();
  std::string compression = "zstd";
  mcap->add_option("--compression", compression, "chunks compressed with zstd (default) or none")
      ->check(CLI::IsMember({"zstd", "none"}));
  if (const int code = glint::runtime::cli::parse(app, argc, argv); code >= 0) return code;
  try {
    const auto start = std::chrono::steady_clock::now();
    const auto c = glint::exporter::exportMcap(log_path, out_path, compression == "zstd");
    const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("glint-export: %lld messages on %zu channels and %lld of the 3D scene to %s (%u chunks, %.1f MB from %.1f MB of LCM log, "
                "%.2f s, %.3f s per MB); skipped %lld of no known type, %lld the decoder refused, %lld corrupt "
                "records, %lld bytes of a cut-off last record\n",
                static_cast<long long>(c.messages), c.per_channel.size(), static_cast<long long>(c.scene_messages),
                out_path.c_str(), c.chunks, c.mcap_bytes / 1e6,
                c.lcm_bytes / 1e6, wall_s, wall_s / std::max(1e-6, c.lcm_bytes / 1e6),
                static_cast<long long>(c.unknown_type), static_cast<long long>(c.decode_errors),
                static_cast<long long>(c.corrupt_records), static_cast<long long>(c.truncated_tail_bytes));
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "glint-export: error: " << e.what() << "\n";
    return 2;
  }
}

// glint-status [--duration S]: prints the heartbeat (status_t) of every glint process on the bus,
// one line per process, until stopped or the duration (wall clock) has passed.
#include <glint/status_t.hpp>

#include <cstdio>
#include <map>

#include "runtime/cli_checks.hpp"
#include "runtime/process.hpp"

using glint::runtime::Process;

namespace {
const char* stateName(int8_t state) {
  switch (state) {
    case glint::status_t::STATE_STARTING: return "starting";
    case glint::status_t::STATE_RUNNING: return "running";
    case glint::status_t::STATE_DEGRADED: return "degraded";
    case glint::status_t::STATE_STOPPING: return "stopping";
    default: return "?";
  }
}
}  // namespace

int main(int argc, char** argv) {
  double duration_s = 0.0;
  std::map<std::string, glint::status_t> latest;
  const int code = glint::runtime::processMain(
      "glint-status", argc, argv,
      [&](CLI::App& app) { 
        app.add_option("--duration", duration_s, "stop after S seconds (0: until Ctrl-C)")
            ->check(glint::runtime::cli::InRange(0.0, 1e6));
      },
      [&](Process& process) {
        process.bus().subscribe<glint::status_t>("STATUS_.*", [&](const glint::status_t& s, const std::string& channel) {
          if (s.process == "glint-status") return;
          latest[channel] = s;
          std::printf("%-26s %-17s %-9s up %6.1f s  rx %8.1f Hz  tx %7.1f Hz  decode errors %lld  rejected %lld  dropped %lld %s\n",
                      channel.c_str(), s.process.c_str(), stateName(s.state), s.uptime_s, s.receive_rate_hz,
                      s.publish_rate_hz, static_cast<long long>(s.decode_errors),
                      static_cast<long long>(s.rejected_inputs), static_cast<long long>(s.dropped), s.detail.c_str());
          std::fflush(stdout);
        }, 1000);
        if (duration_s > 0) {
          process.bus().addTimer(std::chrono::milliseconds(static_cast<int64_t>(duration_s * 1000)),
                                 [] { Process::stopFlag() = true; });
        }
      },
      /*with_id=*/false);
  std::printf("glint-status: heard %zu processes\n", latest.size());
  return code;
}

// glint-view: a live view of the swarm in the browser, served by glint itself.
//   glint-view [--lcm-url URL] [--port 8080] [--bind 127.0.0.1] [--swarm-key FILE | --identities DIR]
//   glint-view --log FILE [--speed 1] [--paused] [--port 8080] [--bind 127.0.0.1]
// Live, it is a glint process (runtime/process.hpp: the bus, signed-message verification, its
// heartbeat STATUS_VIEW_ALL; it publishes nothing else): the messages are bounded and fed to the
// model on the bus thread, the HTTP server runs on its own threads. With --log it plays a
// recorded log into the model instead, with play/pause/seek/speed from the page, and touches no
// bus. Loopback only unless --bind says otherwise; read-only either way (docs/view.md).
#include <glint/agent_state_t.hpp>
#include <glint/odometry_t.hpp>
#include <glint/velocity_cmd_t.hpp>

#include <atomic>
#include <csignal>
#include <cstring>
#include <iostream>
#include <memory>
#include <thread>

#include "runtime/cli_checks.hpp"
#include "runtime/data_dir.hpp"
#include "runtime/process.hpp"
#include "sanity/message_checks.hpp"
#include "view/http_server.hpp"
#include "view/replay.hpp"
#include "view/shared_view.hpp"
#include "view/view_inputs.hpp"

using glint::runtime::Process;
namespace view = glint::view;

namespace {

constexpr int kQueue = 1000;

struct ServeOptions {
  view::HttpOptions http;
  std::string log_path;
  double speed = 1.0;
  bool paused = false;
  double push_hz = 12.0;  // >= 10 updates a second; each costs a snapshot per page
};

void addServeOptions(CLI::App& app, ServeOptions& o) {
  app.add_option("--port", o.http.port, "HTTP port (0: any free one, printed)")->check(CLI::Range(0, 65535));
  app.add_option("--bind", o.http.bind, "address to listen on (default 127.0.0.1: this host only)");
  app.add_option("--page-dir", o.http.page_dir, "the page's folder (default: PREFIX/share/glint/view, else the source's)");
  app.add_option("--push-hz", o.push_hz, "snapshots per second pushed to each page")
      ->check(glint::runtime::cli::InRange(1, 50));
  app.add_option("--log", o.log_path, "replay this log into the view instead of listening to the bus");
}

void finishOptions(ServeOptions& o) {
  if (o.http.page_dir.empty()) o.http.page_dir = glint::runtime::dataDir("GLINT_VIEW_DIR", "view", GLINT_VIEW_PAGE_DIR);
  o.http.push_period_ms = static_cast<int>(1000.0 / o.push_hz);
  if (!view::isLoopbackAddress(o.http.bind))
    spdlog::warn("serving on {}: anyone who can reach this address sees the swarm (read-only)", o.http.bind);
}

// Typed subscription -> bounded input -> the model; a refusal is counted by the bus.
template <class Msg, class In, class Feed>
void feed(glint::runtime::Bus& bus, view::SharedView& shared, const std::string& regex, Feed f) {
  bus.subscribe<Msg>(regex, [&bus, &shared, f](const Msg& m, const std::string& channel) {
    In in;
    const char* why = "";
    if constexpr (std::is_same_v<In, view::EstimatesInput> || std::is_same_v<In, view::StatusInput>)
      why = view::toInput(m, channel, &in);
    else
      why = view::toInput(m, &in);
    if (*why) return bus.reject(channel, why);
    shared.update([&](view::SwarmView& model) { f(model, in); });
  }, kQueue);
}

// Counted for its rate only: bounded like everywhere else.
template <class Msg>
void rate(glint::runtime::Bus& bus, view::SharedView& shared, const std::string& regex) {
  bus.subscribe<Msg>(regex, [&bus, &shared](const Msg& m, const std::string& channel) {
    if (const char* why = glint::sanity::check(m); *why) return bus.reject(channel, why);
    if (view::channelId(channel) != m.sender_id) return bus.reject(channel, "sender is not the channel's aircraft");
    shared.update([&](view::SwarmView& model) { model.onMessage(channel, m.utime); });
  }, kQueue);
}

int runLive(int argc, char** argv) {
  ServeOptions o;
  view::SharedView shared;
  shared.setExtra([] { return std::string(R"({"mode":"live"})"); });
  std::unique_ptr<view::ViewServer> server;
  const int code = glint::runtime::processMain(
      "glint-view", argc, argv, [&](CLI::App& app) { addServeOptions(app, o); },
      [&](Process& process) {
        finishOptions(o);
        auto& bus = process.bus();
        feed<glint::truth_t, view::TruthInput>(bus, shared, "TRUTH", [](auto& m, const auto& in) { m.onTruth(in); });
        feed<glint::formation_t, view::FormationInput>(bus, shared, "FORMATION",
                                                        [](auto& m, const auto& in) { m.onFormation(in); });
        feed<glint::relative_poses_t, view::EstimatesInput>(bus, shared, "REL_POSE_[0-9]{1,4}",
                                                             [](auto& m, const auto& in) { m.onEstimates(in); });
        feed<glint::pose_summary_t, view::EstimatesInput>(bus, shared, "POSE_SUMMARY_[0-9]{1,4}",
                                                           [](auto& m, const auto& in) { m.onSummary(in); });
        feed<glint::status_t, view::StatusInput>(bus, shared, "STATUS_[A-Z0-9_]{1,100}",
                                                  [](auto& m, const auto& in) { m.onStatus(in); });
        rate<glint::agent_state_t>(bus, shared, "AGENT_STATE_[0-9]{1,4}");
        rate<glint::odometry_t>(bus, shared, "ODOM_[0-9]{1,4}");
        rate<glint::velocity_cmd_t>(bus, shared, "CMD_VEL_[0-9]{1,4}");
        server = std::make_unique<view::ViewServer>(
            o.http, [&shared](int observer) { return shared.json(observer); }, view::ViewServer::ControlHandler{},
            [&shared](int observer, view::StreamCursor* cursor) { return shared.push(observer, cursor); });
        server->start();
        process.setBeforeHeartbeat([&process, &server] {
          const auto c = server->counters();
          process.setDetail("http :" + std::to_string(server->port()) + " requests " + std::to_string(c.requests) +
                            " refused " + std::to_string(c.refused) + " streams " + std::to_string(c.events_open));
        });
        spdlog::info("serving http://{}:{}/ (page from {})", o.http.bind, server->port(), o.http.page_dir);
      },
      /*with_id=*/false);
  if (server) server->stop();
  return code;
}

std::atomic<bool> g_stop{false};
void onSignal(int) { g_stop = true; }

int runReplay(int argc, char** argv) {
  CLI::App app{"glint-view (glint): a recorded log in the browser"};
  ServeOptions o;
  std::string log_level = "info";
  addServeOptions(app, o);
  app.get_option("--log")->required();
  app.add_option("--speed", o.speed, "replay speed, x real time")->check(glint::runtime::cli::InRange(0.05, 100));
  app.add_flag("--paused", o.paused, "start paused at the log's start");
  app.add_option("--log-level", log_level, "trace|debug|info|warn|error")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}));
  if (const int code = glint::runtime::cli::parse(app, argc, argv); code >= 0) return code;
  spdlog::set_level(spdlog::level::from_str(log_level));
  try {
    finishOptions(o);
    view::SharedView shared;
    view::Replayer replayer(o.log_path, shared, o.speed);
    const auto& st = replayer.stats();
    spdlog::info("glint-view: {} events over {:.1f} s from {} ({} refused, {} corrupt records, {} on other channels)",
                 st.events, replayer.durationS(), o.log_path, st.refused, st.corrupt_records, st.other_channels);
    if (o.paused) {
      int status = 0;
      replayer.control({{"play", "0"}}, &status);
    }
    view::ViewServer server(
        o.http, [&shared](int observer) { return shared.json(observer); },
        [&replayer](const auto& params, int* status) { return replayer.control(params, status); },
        [&shared](int observer, view::StreamCursor* cursor) { return shared.push(observer, cursor); });
    server.start();
    replayer.start();
    spdlog::info("serving http://{}:{}/ (page from {})", o.http.bind, server.port(), o.http.page_dir);
    std::signal(SIGINT, onSignal);
    std::signal(SIGTERM, onSignal);
    while (!g_stop) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    replayer.stop();
    server.stop();
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "glint-view: error: " << e.what() << "\n";
    return 2;
  }
}

}  // namespace

int main(int argc, char** argv) {
  // --log picks the replay: no Process, no bus.
  for (int k = 1; k < argc; ++k)
    if (std::strcmp(argv[k], "--log") == 0 || std::strncmp(argv[k], "--log=", 6) == 0) return runReplay(argc, argv);
  return runLive(argc, argv);
}

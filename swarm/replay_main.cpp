// glint-replay LOG --out LOG2 [--estimator aml|ekf] [--tau S] [--scenario NAME] [--controllers]
//              [--threads N] [--quiet]
//
// Deterministic offline replay of a recorded run: runs one EstimatorNode per aircraft (the logic
// of glint-estimator, with glint-launch's parameters by default: aml, tau 8 s) over the sensor
// channels of LOG (AGENT_STATE_<i>) in log order, which is timestamp order, and writes LOG2:
// every input event copied, except the recorded REL_POSE_* (and, with --controllers, CMD_VEL_*),
// plus the new REL_POSE_<i> (and CMD_VEL_<i>) events, each right after the input event that caused
// it and with that event's timestamp. Nothing reads the wall clock, so the same LOG gives a
// byte-identical LOG2 every time; glint-eval reads LOG2 like a live recording.
//
// --scenario (the run's) turns on the camera path of the aircraft the scenario gives a camera, as
// glint-launch does (BLOBS_<i> -> reflection and marker-baseline estimates). The observers run on
// worker threads, one batch of the log at a time; the output does not depend on their number.
//
// --controllers also runs the formation controllers offline (ControllerNode, the logic of
// glint-controller): followers on the replayed REL_POSE_<i>, the leader on ODOM_<leader>, the
// shape from FORMATION. The simulator in the log does not react to them (open loop): the commands
// show what the controllers would have commanded from the replayed estimates.
//
// Malformed events on the channels it decodes are counted and skipped (and still copied).
// Exit codes: 0 written, 1 the input cannot be read or holds no AGENT_STATE_<i>, 2 bad usage or
// the output cannot be written.
#include <unistd.h>

#include <glint/agent_state_t.hpp>
#include <glint/blob_observation_t.hpp>
#include <glint/formation_t.hpp>
#include <glint/odometry_t.hpp>
#include <glint/relative_poses_t.hpp>
#include <glint/velocity_cmd_t.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>
#include <lcm/lcm-cpp.hpp>

#include "controller/controller_node.hpp"
#include "estimator/estimator_node.hpp"
#include "sim/scenario.hpp"
#include "sim/scenario_path.hpp"

namespace fs = std::filesystem;

namespace {

struct ReplayOptions {
  std::string in_path;
  std::string out_path;
  std::string estimator = "aml";
  // glint-launch's value (sim/tools/launch_main.cpp): 8 s rather than the estimator's own 15 s.
  double tau_s = 8.0;
  std::string joint = "auto";  // as glint-estimator --joint
  bool controllers = false;
  std::string scenario;         // the run's: cameras, and (--controllers) leader and anchor delay
  int leader_id = -1;           // --controllers: -1 = the scenario's, else the log's FORMATION
  double anchor_after_s = -1;   // --controllers: < 0 = the scenario's take-off + 0.5 s, as glint-launch
  unsigned threads = 0;          // worker threads; 0 = one per core
  bool quiet = false;
};

// glint-launch passes numbers to its children with std::to_string (6 decimals); the replay rounds
// the same way so that it runs the live estimators' exact parameters.
double asLaunched(double v) { return std::stod(std::to_string(v)); }

// "AGENT_STATE_12" with prefix "AGENT_STATE_" -> 12; nullopt unless prefix + digits only.
std::optional<int> channelId(const std::string& channel, const std::string& prefix) {
  if (channel.size() <= prefix.size() || channel.compare(0, prefix.size(), prefix) != 0) return std::nullopt;
  if (channel.size() - prefix.size() > 6) return std::nullopt;
  int id = 0;
  for (size_t k = prefix.size(); k < channel.size(); ++k) {
    if (channel[k] < '0' || channel[k] > '9') return std::nullopt;
    id = 10 * id + (channel[k] - '0');
  }
  return id;
}

bool startsWith(const std::string& s, const std::string& prefix) { return s.compare(0, prefix.size(), prefix) == 0; }

template <typename Msg>
bool decodeEvent(const lcm::LogEvent& event, Msg& msg) {
  return msg.decode(event.data, 0, static_cast<int>(event.datalen)) >= 0;
}

// What the first pass learns about the log.
struct LogScan {
  std::set<int> agent_ids;      // every AGENT_STATE_<i> channel
  std::optional<int> formation_leader_id;  // the first FORMATION that decodes
  int64_t events = 0, blob_channels = 0;
  int64_t first_timestamp_us = -1, last_timestamp_us = -1;  // event (receive) times, µs
};

bool scanLog(const std::string& path, LogScan& scan) {
  lcm::LogFile file(path, "r");
  if (!file.good()) return false;
  while (const lcm::LogEvent* event = file.readNextEvent()) {
    ++scan.events;
    if (scan.first_timestamp_us < 0) scan.first_timestamp_us = event->timestamp;
    scan.last_timestamp_us = event->timestamp;
    if (const auto id = channelId(event->channel, "AGENT_STATE_")) scan.agent_ids.insert(*id);
    if (channelId(event->channel, "BLOBS_")) ++scan.blob_channels;
    if (!scan.formation_leader_id && event->channel == "FORMATION") {
      glint::formation_t f;
      if (decodeEvent(*event, f)) scan.formation_leader_id = f.leader_id;
    }
  }
  return true;
}

// Writes events with consecutive event numbers; remembers the first failure.
class LogWriter {
 public:
  explicit LogWriter(const std::string& path) : file_(path, "w") {}
  bool good() const { return file_.good() && ok_; }

  template <typename Msg>
  void message(int64_t timestamp_us, const std::string& channel, const Msg& msg) {
    buffer_.resize(static_cast<size_t>(msg.getEncodedSize()));
    if (msg.encode(buffer_.data(), 0, static_cast<int>(buffer_.size())) < 0) {
      ok_ = false;
      return;
    }
    write(timestamp_us, channel, buffer_.data(), static_cast<int32_t>(buffer_.size()));
  }

  int64_t events() const { return eventnum_; }

  void write(int64_t timestamp_us, const std::string& channel, void* data, int32_t size) {
    lcm::LogEvent ev;
    ev.eventnum = eventnum_++;
    ev.timestamp = timestamp_us;
    ev.channel = channel;
    ev.datalen = size;
    ev.data = data;
    if (file_.writeEvent(&ev) != 0) ok_ = false;
  }

 private:

  lcm::LogFile file_;
  std::vector<uint8_t> buffer_;
  int64_t eventnum_ = 0;
  bool ok_ = true;
};

// A progress bar on stderr (a terminal only), shown once a replay has taken more than 0.5 s.
class Progress {
 public:
  Progress(bool enabled, int64_t total_bytes)
      : enabled_(enabled && isatty(STDERR_FILENO) != 0 && total_bytes > 0), total_bytes_(total_bytes),
        start_(std::chrono::steady_clock::now()), last_(start_) {}

  void update(int64_t done_bytes) {
    if (!enabled_ || (++calls_ & 1023) != 0) return;  // the clock only every 1024 events
    const auto now = std::chrono::steady_clock::now();
    if (now - start_ < std::chrono::milliseconds(500) || now - last_ < std::chrono::milliseconds(100)) return;
    last_ = now;
    draw(done_bytes);
    shown_ = true;
  }
  void finish() {
    if (!shown_) return;
    draw(total_bytes_);
    std::fputc('\n', stderr);
  }

 private:
  void draw(int64_t done_bytes) const {
    constexpr int kWidth = 40;
    const double frac = std::min(1.0, static_cast<double>(done_bytes) / static_cast<double>(total_bytes_));
    const int filled = static_cast<int>(frac * kWidth);
    const double elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    std::fprintf(stderr, "\rglint-replay [%s%s] %5.1f %%  %.0f MB/s", std::string(filled, '#').c_str(),
                 std::string(kWidth - filled, '.').c_str(), 100.0 * frac, done_bytes / 1e6 / std::max(elapsed_s, 1e-3));
    std::fflush(stderr);
  }

  bool enabled_;
  int64_t total_bytes_;
  std::chrono::steady_clock::time_point start_, last_;
  uint64_t calls_ = 0;
  bool shown_ = false;
};

struct Counters {
  int64_t events_in = 0, copied = 0, dropped_recorded = 0;
  int64_t agent_states = 0, poses_messages = 0, commands = 0;
  std::map<std::string, int64_t> malformed;  // per channel
  std::map<std::string, int64_t> rejected;   // per reason
};

int replay(const ReplayOptions& opt) {
  LogScan scan;
  if (!scanLog(opt.in_path, scan)) {
    std::cerr << "glint-replay: error: cannot open the log " << opt.in_path << "\n";
    return 1;
  }
  if (scan.agent_ids.empty()) {
    std::cerr << "glint-replay: error: " << opt.in_path << " holds no AGENT_STATE_<i> channel (" << scan.events
              << " events)\n";
    return 1;
  }

  glint::estimator::SwarmEstimatorParams params;
  params.kind = opt.estimator;
  params.pairwise.tau_s = asLaunched(opt.tau_s);
  params.joint = opt.joint == "on" || (opt.joint == "auto" && params.kind == "aml");
  std::optional<glint::sim::Scenario> scenario;
  if (!opt.scenario.empty()) {
    try {
      scenario = glint::sim::loadScenario(glint::sim::resolveScenarioPath(opt.scenario));
    } catch (const std::exception& e) {
      std::cerr << "glint-replay: error: " << e.what() << "\n";
      return 2;
    }
  }
  std::map<int, std::unique_ptr<glint::estimator::EstimatorNode>> estimators;  // by observer id
  int cameras = 0;
  for (int id : scan.agent_ids) {
    auto node = std::make_unique<glint::estimator::EstimatorNode>(id, params);
    if (scenario && scenario->hasCamera(id)) {  // as glint-launch configures glint-estimator --calib
      const auto& c = scenario->camera;
      const std::string calib = c.calibration.front() == '/' ? c.calibration : glint::sim::configDir() + "/" + c.calibration;
      glint::estimator::CameraEstimationParams cam;
      cam.reflection = c.reflection == "outdoor" ? glint::estimator::ReflectionParams::outdoor()
                                                 : glint::estimator::ReflectionParams::indoor();
      cam.baseline.marker_spacing_m = asLaunched(c.marker_spacing_m);
      cam.mount_pitch_rad = asLaunched(c.mount_pitch_rad * 180.0 / M_PI) * M_PI / 180.0;
      cam.seed = static_cast<std::uint64_t>(id) + 1;
      try {
        node->enableCamera(glint::vision::OcamModel::fromFile(calib), cam);
      } catch (const std::exception& e) {
        std::cerr << "glint-replay: error: camera of aircraft " << id << ": " << e.what() << "\n";
        return 2;
      }
      ++cameras;
    }
    estimators[id] = std::move(node);
  }
  if (cameras == 0 && scan.blob_channels > 0 && !opt.quiet)
    std::cerr << "glint-replay: warning: the log holds BLOBS_<i> but no camera is configured; pass --scenario "
                 "(the run's) for the reflection and marker-baseline estimates\n";

  std::map<int, std::unique_ptr<glint::controller::ControllerNode>> controllers;  // by aircraft id
  int leader_id = -1;
  if (opt.controllers) {
    double anchor_after_s = 0.5;  // glint-launch: the scenario's take-off duration (0 without) + 0.5 s
    std::optional<int> scenario_leader;
    if (scenario) {
      anchor_after_s = asLaunched(scenario->takeoff_duration_s + 0.5);
      scenario_leader = scenario->leader_id;
    }
    if (opt.anchor_after_s >= 0) anchor_after_s = opt.anchor_after_s;
    leader_id = opt.leader_id >= 0 ? opt.leader_id : scenario_leader ? *scenario_leader : scan.formation_leader_id.value_or(0);
    for (int id : scan.agent_ids) {
      glint::controller::ControllerNodeOptions c;
      c.leader = id == leader_id;
      if (c.leader) c.anchor_after_s = anchor_after_s;
      controllers[id] = std::make_unique<glint::controller::ControllerNode>(id, c);
    }
  }

  std::error_code ec;
  const auto total_bytes = static_cast<int64_t>(fs::file_size(opt.in_path, ec));
  lcm::LogFile in(opt.in_path, "r");
  LogWriter out(opt.out_path);
  if (!in.good()) {
    std::cerr << "glint-replay: error: cannot open the log " << opt.in_path << "\n";
    return 1;
  }
  if (!out.good()) {
    std::cerr << "glint-replay: error: cannot write " << opt.out_path << "\n";
    return 2;
  }

  Counters n;
  Progress progress(!opt.quiet, total_bytes);
  const auto start = std::chrono::steady_clock::now();
  std::vector<glint::velocity_cmd_t> commands;
  auto reject = [&n](const std::vector<std::string>& reasons) {
    for (const auto& why : reasons) ++n.rejected[why];
  };
  auto writeCommands = [&](int64_t timestamp_us, int id) {
    for (const auto& cmd : commands) out.message(timestamp_us, "CMD_VEL_" + std::to_string(id), cmd);
    n.commands += static_cast<int64_t>(commands.size());
    commands.clear();
  };

  // The log is read in batches. Within a batch every observer's EstimatorNode runs over the
  // batch's agent states on a worker thread of its own (the nodes share nothing), then the batch
  // is written in log order — the outputs of one input event in observer-id order — so the result
  // does not depend on the number of threads or their timing.
  std::vector<glint::estimator::EstimatorNode*> observers;
  for (auto& [id, node] : estimators) observers.push_back(node.get());
  const unsigned threads = std::max(
      1u, std::min<unsigned>(opt.threads > 0 ? opt.threads : std::thread::hardware_concurrency(),
                             static_cast<unsigned>(observers.size())));
  struct BatchEvent {
    int64_t timestamp_us;
    std::string channel;
    std::vector<uint8_t> data;
    int state_index;  // index into states, or -1
    int blobs_of;     // BLOBS_<i>: i, else -1
  };
  struct ObserverOutput {
    std::vector<std::pair<int, glint::relative_poses_t>> poses;  // (state index, poses)
    std::map<std::string, int64_t> rejected;
    std::map<std::string, int64_t> malformed;  // BLOBS_<i>, decoded by observer i's worker
  };
  constexpr size_t kBatchStates = 2048;
  constexpr size_t kBatchBytes = 64u << 20;
  std::vector<BatchEvent> batch;
  std::vector<glint::agent_state_t> states;
  std::vector<ObserverOutput> outputs(observers.size());
  bool more = true;
  while (more) {
    batch.clear();
    states.clear();
    size_t bytes = 0;
    while (states.size() < kBatchStates && bytes < kBatchBytes) {
      const lcm::LogEvent* event = in.readNextEvent();
      if (event == nullptr) {
        more = false;
        break;
      }
      ++n.events_in;
      progress.update(in.getFilePtr() != nullptr ? ftello(in.getFilePtr()) : 0);
      const std::string& channel = event->channel;
      if (startsWith(channel, "REL_POSE_") || (opt.controllers && startsWith(channel, "CMD_VEL_"))) {
        ++n.dropped_recorded;
        continue;
      }
      const auto* data = static_cast<const uint8_t*>(event->data);
      batch.push_back({event->timestamp, channel, std::vector<uint8_t>(data, data + event->datalen), -1, -1});
      bytes += event->datalen;
      if (const auto blobs = channelId(channel, "BLOBS_")) batch.back().blobs_of = *blobs;
      const auto id = channelId(channel, "AGENT_STATE_");
      if (!id) continue;
      glint::agent_state_t msg;
      if (!decodeEvent(*event, msg)) {
        ++n.malformed[channel];
        continue;
      }
      if (msg.sender_id != *id) {  // as glint-estimator: the channel must name the sender
        ++n.rejected["sender id does not match the channel"];
        continue;
      }
      batch.back().state_index = static_cast<int>(states.size());
      states.push_back(std::move(msg));
    }
    n.agent_states += static_cast<int64_t>(states.size());

    std::atomic<size_t> next_observer{0};
    auto work = [&] {
      std::vector<glint::relative_poses_t> poses;
      for (size_t o = next_observer++; o < observers.size(); o = next_observer++) {
        auto& result = outputs[o];
        result.poses.clear();
        result.rejected.clear();
        result.malformed.clear();
        auto& node = *observers[o];
        const bool camera = node.cameraEnabled();
        for (const auto& event : batch) {  // this observer's inputs in log order
          if (event.state_index >= 0) {
            poses.clear();
            for (const auto& why : node.onAgentState(states[event.state_index], &poses)) ++result.rejected[why];
            for (auto& p : poses) result.poses.emplace_back(event.state_index, std::move(p));
          } else if (camera && event.blobs_of == node.selfId()) {
            glint::blob_observation_t blobs;
            if (blobs.decode(event.data.data(), 0, static_cast<int>(event.data.size())) < 0) {
              ++result.malformed[event.channel];
              continue;
            }
            for (const auto& why : node.onBlobs(blobs)) ++result.rejected[why];
          }
        }
      }
    };
    if (!batch.empty()) {
      std::vector<std::thread> pool;
      for (unsigned t = 1; t < threads; ++t) pool.emplace_back(work);
      work();
      for (auto& t : pool) t.join();
    }

    std::vector<size_t> cursor(observers.size(), 0);
    for (auto& event : batch) {
      out.write(event.timestamp_us, event.channel, event.data.data(), static_cast<int32_t>(event.data.size()));
      ++n.copied;
      const int64_t t_us = event.timestamp_us;  // the input event's (receive) time: outputs inherit it
      if (event.state_index >= 0) {
        for (size_t o = 0; o < observers.size(); ++o) {
          auto& list = outputs[o].poses;
          for (; cursor[o] < list.size() && list[cursor[o]].first == event.state_index; ++cursor[o]) {
            const int observer = observers[o]->selfId();
            const auto& p = list[cursor[o]].second;
            out.message(t_us, "REL_POSE_" + std::to_string(observer), p);
            ++n.poses_messages;
            if (opt.controllers) {
              reject(controllers.at(observer)->onRelativePoses(p, &commands));
              writeCommands(t_us, observer);
            }
          }
        }
      } else if (opt.controllers && event.channel == "FORMATION") {
        glint::formation_t msg;
        if (msg.decode(event.data.data(), 0, static_cast<int>(event.data.size())) < 0) {
          ++n.malformed[event.channel];
          continue;
        }
        for (auto& [id, node] : controllers) reject(node->onFormation(msg));
      } else if (opt.controllers) {
        const auto id = channelId(event.channel, "ODOM_");
        if (!id || controllers.count(*id) == 0) continue;
        glint::odometry_t msg;
        if (msg.decode(event.data.data(), 0, static_cast<int>(event.data.size())) < 0) {
          ++n.malformed[event.channel];
          continue;
        }
        reject(controllers.at(*id)->onOdometry(msg, &commands));
        writeCommands(t_us, *id);
      }
    }
    for (const auto& result : outputs) {
      for (const auto& [why, k] : result.rejected) n.rejected[why] += k;
      for (const auto& [c, k] : result.malformed) n.malformed[c] += k;
    }
  }
  progress.finish();
  if (!out.good()) {
    std::cerr << "glint-replay: error: writing " << opt.out_path << " failed\n";
    return 2;
  }

  if (!opt.quiet) {
    const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double log_s = (scan.last_timestamp_us - scan.first_timestamp_us) * 1e-6;
    int64_t malformed = 0;
    for (const auto& [c, k] : n.malformed) malformed += k;
    std::fprintf(stderr,
                 "glint-replay: %lld events in, %lld out (%lld recorded REL_POSE/CMD_VEL dropped); %zu estimators "
                 "(%s, tau %.3g s)%s: %lld agent states -> %lld REL_POSE, %lld CMD_VEL; %lld malformed; "
                 "%d cameras; %.2f s on %u threads (%.0f events/s, %.0fx the log's %.1f s)\n",
                 static_cast<long long>(n.events_in), static_cast<long long>(out.events()),
                 static_cast<long long>(n.dropped_recorded), estimators.size(), opt.estimator.c_str(), opt.tau_s,
                 opt.controllers ? (", controllers, leader " + std::to_string(leader_id)).c_str() : "",
                 static_cast<long long>(n.agent_states), static_cast<long long>(n.poses_messages),
                 static_cast<long long>(n.commands), static_cast<long long>(malformed), cameras, wall_s, threads,
                 n.events_in / std::max(wall_s, 1e-6), log_s / std::max(wall_s, 1e-6), log_s);
    for (const auto& [c, k] : n.malformed)
      std::fprintf(stderr, "glint-replay: %lld malformed events on %s skipped\n", static_cast<long long>(k), c.c_str());
    for (const auto& [why, k] : n.rejected)
      std::fprintf(stderr, "glint-replay: %lld inputs refused: %s\n", static_cast<long long>(k), why.c_str());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  ReplayOptions opt;
  CLI::App app{"glint-replay: the estimators (and controllers) offline over a recorded log, deterministically"};
  app.add_option("log", opt.in_path, "recorded log (lcm-logger)")->required()->check(CLI::ExistingFile);
  app.add_option("--out", opt.out_path, "output log (overwritten)")->required();
  app.add_option("--estimator", opt.estimator, "UWB pose estimator of every aircraft: aml (paper 001) or ekf")
      ->check(CLI::IsMember({"aml", "ekf"}));
  app.add_option("--joint", opt.joint, "joint refinement: auto (on for aml), on, off")
      ->check(CLI::IsMember({"auto", "on", "off"}));
  app.add_option("--tau", opt.tau_s, "forgetting time constant of every UWB estimator, s (glint-launch's 8 s)")
      ->check(CLI::PositiveNumber);
  app.add_flag("--controllers", opt.controllers, "also run the formation controllers (CMD_VEL_<i>)");
  app.add_option("--scenario", opt.scenario,
                 "the run's scenario (name or path): its cameras (BLOBS_<i> -> reflection, marker baseline) and, with "
                 "--controllers, its leader and anchor delay, as glint-launch configures them");
  app.add_option("--leader", opt.leader_id, "--controllers: leader id (default: the scenario's, else the log's FORMATION)");
  app.add_option("--anchor-after", opt.anchor_after_s,
                 "--controllers: leader's anchor delay, s (default: scenario take-off + 0.5, as glint-launch)");
  app.add_option("--threads", opt.threads, "worker threads (default: one per core; the output does not depend on it)");
  app.add_flag("--quiet", opt.quiet, "no progress bar, no summary line");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  if (fs::exists(opt.out_path) && fs::equivalent(opt.in_path, opt.out_path)) {
    std::cerr << "glint-replay: error: --out must differ from the input log\n";
    return 2;
  }
  try {
    return replay(opt);
  } catch (const std::exception& e) {
    std::cerr << "glint-replay: error: " << e.what() << "\n";
    return 2;
  }
}

// glint-record --out LOG [--channels REGEX] [--queue-mb N] [--max-file-mb N] [--max-file-s S]
//              [--summary FILE]: records the bus into an LCM log (the lcm-logger format, which
// lcm-logplayer, glint-eval and glint-replay read) and never loses a message silently.
//  - Messages are recorded as they came off the wire (signature trailers included, nothing
//    verified), stamped with their receive time, through a 100 000-deep LCM subscription queue
//    into the writer's in-memory queue (recorder/record_writer.hpp): the disk never holds up
//    the receiving.
//  - Counted and reported in STATUS_RECORD_ALL (detail, and the heartbeat's dropped count), in
//    the last log line and in --summary: messages recorded, dropped because the queue was full,
//    dropped because the recording had stopped, and what the kernel dropped on this process's
//    sockets before LCM read them (/proc/self/net/udp).
//  - The disk full (or any write error): the recording stops, the process keeps running (the
//    swarm flies on), its heartbeat goes degraded and says why; every later message is counted.
//  - Rotation by size or time; each file fsynced when it is closed and on stop.
// Wall clock: a recorder stamps receive times, as lcm-logger does.
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>

#include <nlohmann/json.hpp>

#include "recorder/record_writer.hpp"
#include "recorder/socket_drops.hpp"
#include "runtime/cli_checks.hpp"
#include "runtime/process.hpp"

using glint::recorder::RecordWriter;
using glint::runtime::Process;

namespace {

constexpr int kSubscriptionQueue = 100000;

struct Settings {
  std::string out, channels = ".*", summary;
  double queue_mb = 256.0, max_file_mb = 0.0, max_file_s = 0.0;
};

struct Recorder {
  std::unique_ptr<RecordWriter> writer;
  int64_t socket_drops_at_start = 0, socket_drops = 0;
  int64_t reported_drops = 0;

  void updateSocketDrops() {
    const int64_t now = glint::recorder::ownUdpReceiveDrops();
    if (now >= 0) socket_drops = now - socket_drops_at_start;
  }
  int64_t notRecorded() const { return writer->counts().dropped() + socket_drops; }

  nlohmann::json json() const {
    const auto c = writer->counts();
    return {{"received", c.received},
            {"recorded", c.recorded},
            {"bytes", c.bytes},
            {"dropped_queue_full", c.dropped_queue_full},
            {"dropped_stopped", c.dropped_stopped},
            {"socket_drops", socket_drops},
            {"not_recorded", c.dropped() + socket_drops},
            {"queue_peak_bytes", c.queue_peak_bytes},
            {"files", writer->files()},
            {"stopped_why", writer->stoppedWhy()}};
  }

  std::string lastLine() const {
    const auto c = writer->counts();
    std::ostringstream s;
    s << "glint-record: " << c.recorded << " messages (" << c.bytes << " bytes) in " << c.files << " file"
      << (c.files == 1 ? "" : "s") << " from " << writer->files().front() << "; not recorded " << (c.dropped() + socket_drops)
      << " (queue full " << c.dropped_queue_full << ", after the recording stopped " << c.dropped_stopped
      << ", dropped by the kernel " << socket_drops << ")";
    if (!writer->stoppedWhy().empty()) s << "; the recording stopped: " << writer->stoppedWhy();
    return s.str();
  }
};

}  // namespace

int main(int argc, char** argv) {
  Settings s;
  Recorder rec;
  const int code = glint::runtime::processMain(
      "glint-record", argc, argv,
      [&](CLI::App& app) {
        using glint::runtime::cli::InRange;
        app.add_option("--out", s.out, "the log to write (with rotation: the first file)")->required();
        app.add_option("--channels", s.channels, "channels to record, a regular expression (default: all)");
        app.add_option("--queue-mb", s.queue_mb, "messages held for the disk at most, MB")->check(InRange(1.0, 65536.0));
        app.add_option("--max-file-mb", s.max_file_mb, "start a new file before one grows past this, MB (0: never)")
            ->check(InRange(0.0, 1e7));
        app.add_option("--max-file-s", s.max_file_s, "start a new file after this many seconds of messages (0: never)")
            ->check(InRange(0.0, 1e7));
        app.add_option("--summary", s.summary, "write the final counts there as JSON on stop");
      },
      [&](Process& process) {
        glint::recorder::RecorderConfig cfg;
        cfg.path = s.out;
        cfg.max_queue_bytes = static_cast<int64_t>(s.queue_mb * 1048576.0);
        cfg.max_file_bytes = static_cast<int64_t>(s.max_file_mb * 1048576.0);
        cfg.max_file_s = s.max_file_s;
        rec.writer = std::make_unique<RecordWriter>(cfg);
        rec.socket_drops_at_start = std::max<int64_t>(0, glint::recorder::ownUdpReceiveDrops());
        RecordWriter* writer = rec.writer.get();
        process.bus().subscribeRecording(
            s.channels,
            [writer](int64_t recv_utime, const void* data, uint32_t size, const std::string& channel) {
              writer->push(recv_utime, channel, data, size);
            },
            kSubscriptionQueue);
        process.setBeforeHeartbeat([&rec, &process] {
          rec.updateSocketDrops();
          const auto c = rec.writer->counts();
          const int64_t lost = rec.notRecorded();
          process.bus().countDropped(lost - rec.reported_drops);
          rec.reported_drops = lost;
          std::ostringstream d;
          d << "state=" << (rec.writer->recording() ? "recording" : "stopped") << " recorded=" << c.recorded
            << " bytes=" << c.bytes << " queued=" << c.queued << " queue_peak_bytes=" << c.queue_peak_bytes
            << " dropped_queue_full=" << c.dropped_queue_full << " dropped_stopped=" << c.dropped_stopped
            << " socket_drops=" << rec.socket_drops << " files=" << c.files;
          if (!rec.writer->recording() && !rec.writer->stoppedWhy().empty())
            d << " | recording stopped: " << rec.writer->stoppedWhy();
          process.setDetail(d.str());
          process.setDegraded(!rec.writer->recording() || lost > 0);
        });
        spdlog::info("recording {} into {} (queue {} MB{})", s.channels, s.out, s.queue_mb,
                     s.max_file_mb > 0 || s.max_file_s > 0 ? ", rotating" : "");
      },
      /*with_id=*/false);
  if (!rec.writer) return code;
  rec.writer->stop();
  rec.updateSocketDrops();
  if (!s.summary.empty()) {
    std::ofstream out(s.summary);
    out << rec.json().dump(2) << "\n";
    if (!out) std::fprintf(stderr, "glint-record: cannot write %s\n", s.summary.c_str());
  }
  std::fprintf(stderr, "%s\n", rec.lastLine().c_str());
  return code;
}

// The recorder's writer (glint-record): messages handed over by the bus thread go into a deep
// in-memory queue and are written to an LCM log (runtime/log_file.hpp) by a thread of their own,
// so a slow disk never holds up the receiving. Nothing is lost silently: a message the queue has
// no room for, and every message after the recording stopped (the disk full, a write error), is
// counted; a record counts as recorded once the flush that carried it to the file succeeded.
// Rotation by size or by time (the records' receive times) opens PATH, then PATH's stem with
// .0001, .0002, ... before its extension; each file is fsynced when it is closed (rotation, stop).
// Plain C++ (no LCM).
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "runtime/log_file.hpp"

namespace glint::recorder {

struct RecorderConfig {
  std::string path;                           // the first file
  int64_t max_queue_bytes = int64_t{256} << 20;  // queued and not yet written
  int64_t max_file_bytes = 0;                 // > 0: a new file before one would grow past this
  double max_file_s = 0.0;                    // > 0: a new file once a record is this much younger than the file's first
};

struct RecorderCounts {
  int64_t received = 0;            // handed to push()
  int64_t recorded = 0;            // on the file (flushed)
  int64_t bytes = 0;               // the files' total size
  int64_t dropped_queue_full = 0;  // no room in the queue
  int64_t dropped_stopped = 0;     // after (or lost when) the recording stopped
  int64_t queued = 0, queued_bytes = 0, queue_peak_bytes = 0;
  int64_t files = 0;
  int64_t dropped() const { return dropped_queue_full + dropped_stopped; }
};

class RecordWriter {
 public:
  // Opens the first file (throws std::runtime_error naming it and the reason) and starts the thread.
  explicit RecordWriter(RecorderConfig config);
  ~RecordWriter();
  RecordWriter(const RecordWriter&) = delete;
  RecordWriter& operator=(const RecordWriter&) = delete;

  // From the receiving thread; never waits for the disk.
  void push(int64_t recv_utime, const std::string& channel, const void* data, uint32_t size);
  // Writes what is queued, fsyncs and closes; later pushes are counted as dropped_stopped.
  void stop();

  RecorderCounts counts() const;
  bool recording() const;             // false once stopped (by stop() or a failure)
  std::string stoppedWhy() const;     // "" while recording or after a clean stop()
  std::vector<std::string> files() const;

  // The name of file k: k = 0 the path itself, else the stem with .%04d before the extension.
  static std::string filePath(const std::string& path, int k);

 private:
  struct Record {
    int64_t utime;
    std::string channel;
    std::vector<uint8_t> data;
  };
  void writerLoop();
  bool openFile(int k, std::string* why);  // false: why names the file and the error
  bool closeFile(std::string* why);         // sync + close
  void failLocked(const std::string& why, int64_t lost);

  RecorderConfig cfg_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Record> queue_;
  RecorderCounts counts_;
  bool stopping_ = false, stopped_ = false;
  std::string why_;
  std::vector<std::string> files_;
  // Writer thread only.
  std::unique_ptr<runtime::LogWriter> writer_;
  int file_index_ = 0;
  int64_t file_first_utime_ = -1, closed_bytes_ = 0;
  std::thread thread_;
};

}  // namespace glint::recorder

// The log backend of the bus: a recorded log played into the same process objects that run live.
// Events are dispatched in log order; message time is the event's log timestamp, and timers run
// on it. With an output path, every input event is copied to the output log (except the channels
// in drop_regex, which are neither copied nor dispatched) and every message a process publishes
// is written right after the event that caused it, with that event's timestamp, and delivered to
// this bus's own subscribers (as LCM delivers a process's own messages) once the event's handlers
// are done. Nothing reads the wall clock, so the same log gives the same output, byte for byte.
#pragma once

#include <deque>
#include <map>
#include <memory>
#include <regex>
#include <string>
#include <vector>

#include "runtime/bus.hpp"
#include "runtime/log_file.hpp"

namespace glint::runtime {

struct LogBusOptions {
  std::string input_path;
  std::string output_path;  // empty: no output log
  std::string drop_regex;   // input channels to leave out entirely (e.g. what a replay recomputes)
};

struct LogBusStats {
  int64_t events_in = 0;        // intact input records
  int64_t dropped_inputs = 0;   // matched drop_regex
  int64_t corrupt_records = 0;  // skipped by the reader
  int64_t truncated_tail_bytes = 0;  // a last record cut off at the end (not corruption)
  int64_t first_timestamp_us = -1, last_timestamp_us = -1;
  std::map<std::string, int64_t> events_per_channel;  // intact input records, dropped ones too
  std::map<std::string, int64_t> bytes_per_channel;   // their message bytes (signature trailers included)
};

class LogBus final : public Bus {
 public:
  // True while a message this bus's own processes published is handed back to them (a replay's
  // estimates reaching its controllers): it never came from the log.
  bool deliveringOwn() const { return delivering_own_; }
  // Throws BusError when the input cannot be opened or the output cannot be created.
  explicit LogBus(LogBusOptions options);
  ~LogBus() override;

  const std::string& url() const override { return url_; }
  bool isLog() const override { return true; }
  void addTimer(std::chrono::milliseconds period, std::function<void()> callback) override;
  int run(const std::atomic<bool>* stop_flag = nullptr) override;
  int spinOnce(int timeout_ms) override;

  // The timestamp of the event being dispatched (µs); -1 before the first.
  int64_t nowUtime() const { return now_us_; }
  const LogBusStats& stats() const { return stats_; }
  double fractionRead() const;
  // False once writing the output failed.
  bool outputGood() const { return !writer_ || writer_->good(); }
  int64_t eventsWritten() const { return writer_ ? writer_->events() : 0; }

 protected:
  void subscribeBytes(const std::string& channel_regex, RawHandler handler, int queue_capacity) override;
  bool sendBytes(const std::string& channel, const void* data, uint32_t size, int link_id) override;

 private:
  struct Subscription {
    std::regex pattern;
    RawHandler handler;
  };
  struct Timer {
    int64_t period_us, next_us;
    std::function<void()> callback;
  };
  struct Published {
    std::string channel;
    std::vector<uint8_t> data;
  };
  const std::vector<size_t>& subscribersOf(const std::string& channel);
  void dispatch(const std::string& channel, const std::vector<uint8_t>& data);
  void fireTimers();

  LogBusOptions options_;
  std::string url_;
  LogReader reader_;
  std::unique_ptr<LogWriter> writer_;
  std::unique_ptr<std::regex> drop_;
  std::vector<Subscription> subscriptions_;
  std::map<std::string, std::vector<size_t>> routes_;  // channel -> matching subscriptions
  std::map<std::string, bool> dropped_channels_;
  std::vector<Timer> timers_;
  std::deque<Published> loopback_;
  bool delivering_own_ = false;
  LogRecord record_;
  LogBusStats stats_;
  int64_t now_us_ = -1;
};

}  // namespace glint::runtime

// glint-view --log FILE: a recorded log played into the model on its own thread, paced by the
// log's timestamps at a chosen speed, with play, pause and seek (POST /control). The log is read
// once at start through the checked reader (runtime/log_file.hpp), every message decoded with the
// checked decoder and bounded as live (view/view_inputs.hpp); what is refused is counted. Seeking
// back replays the log from its start into a fresh model (the model is cheap: ~10^5 events/s).
#pragma once

#include <atomic>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <variant>
#include <vector>

#include "view/shared_view.hpp"

namespace glint::view {

struct ChannelTime {
  std::string channel;
  int64_t utime = 0;
};

struct ReplayStats {
  int64_t records = 0, corrupt_records = 0, refused = 0, other_channels = 0, events = 0;
  bool truncated_at_limit = false;  // the log held more than kMaxEvents
};

class Replayer {
 public:
  static constexpr std::size_t kMaxEvents = 5'000'000;  // ~1 h of a five-aircraft run

  // Loads the log; throws std::runtime_error when it cannot be read or holds nothing to show.
  Replayer(const std::string& path, SharedView& view, double speed = 1.0);
  ~Replayer();

  void start();
  void stop();
  // POST /control: play=0|1, speed=0.05..100, seek=seconds from the log's start.
  std::string control(const std::map<std::string, std::string>& params, int* status);
  // {"replay": {...}}: merged into every snapshot.
  std::string stateJson();
  const ReplayStats& stats() const { return stats_; }
  double durationS() const { return (last_us_ - first_us_) * 1e-6; }
  // Feeds everything up to position_s from the start (tests; the thread does the same).
  void seek(double position_s);

 private:
  struct SummaryInput {  // a POSE_SUMMARY_<i>: drawn unless the observer's full estimates are heard
    EstimatesInput estimates;
  };
  using Input = std::variant<TruthInput, EstimatesInput, SummaryInput, FormationInput, StatusInput, ChannelTime>;
  struct Event {
    int64_t log_us;
    Input input;
  };
  void load(const std::string& path);
  void loop();
  void feedTo(int64_t log_us);  // holds mutex_

  SharedView& view_;
  std::vector<Event> events_;
  ReplayStats stats_;
  int64_t first_us_ = 0, last_us_ = 0;
  std::mutex mutex_;
  std::size_t next_ = 0;
  int64_t position_us_ = 0;
  bool playing_ = true;
  double speed_ = 1.0;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace glint::view

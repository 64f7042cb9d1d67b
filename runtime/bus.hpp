// The LCM bus every glint process talks through: typed subscriptions with an explicit queue
// capacity, counted decode failures, rejects and drops, one loop for messages and timers.
// Backends are LCM's own, chosen by URL: udpm:// (live), memq:// (in-process, tests) and
// file://LOG?speed=0 (read a log as fast as possible; the loop ends at its end).
#pragma once

#include <lcm/lcm-cpp.hpp>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <unordered_set>
#include <vector>

namespace glint::runtime {

// ttl=0 keeps traffic on this host; recv_buf_size avoids losing large messages (LCM-NOTES trap 3).
inline constexpr const char* kDefaultLcmUrl = "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304";
// Subscription queue depth unless a caller says otherwise (LCM's own default of 30 drops bursts).
inline constexpr int kDefaultQueueCapacity = 1000;

// The URL to use: the command line's, else $LCM_DEFAULT_URL, else kDefaultLcmUrl.
std::string resolveLcmUrl(const std::string& cli_url);

class BusError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct BusCounters {
  int64_t received = 0;        // decoded and handed to a handler
  int64_t published = 0;
  int64_t decode_errors = 0;   // malformed, truncated or foreign-typed messages
  int64_t rejected = 0;        // decoded but refused by a handler (reason logged once per kind)
  int64_t dropped = 0;         // discarded by this process (e.g. stale, over capacity)
  int64_t handler_errors = 0;  // a handler threw; the message is skipped, the process goes on
  int64_t last_message_utime = -1;
};

class Bus {
 public:
  // Throws BusError with the fix when LCM cannot start (for udpm: the missing multicast route).
  explicit Bus(const std::string& url);
  ~Bus();
  Bus(const Bus&) = delete;
  Bus& operator=(const Bus&) = delete;

  const std::string& url() const { return url_; }
  bool isLogFile() const { return is_log_file_; }

  // Handler for a decoded message; channel is the concrete channel it arrived on.
  template <class Msg>
  using Handler = std::function<void(const Msg& msg, const std::string& channel)>;

  // channel_regex is anchored by LCM (^...$). queue_capacity is mandatory by design.
  template <class Msg>
  void subscribe(const std::string& channel_regex, Handler<Msg> handler, int queue_capacity);

  template <class Msg>
  void publish(const std::string& channel, const Msg& msg) {
    if (lcm_->publish(channel, &msg) == 0) ++counters_.published;
  }

  // Wall-clock timers: heartbeats and watchdogs only; algorithm logic runs on message time.
  void addTimer(std::chrono::milliseconds period, std::function<void()> callback);

  // Handles messages and timers until requestStop(), *stop_flag, or the end of a log file.
  // Returns 0 when stopped, 1 at the end of a log file, -1 on a bus error.
  int run(const std::atomic<bool>* stop_flag = nullptr);
  // One step: waits up to timeout_ms for one message, fires due timers. >0 handled, 0 none,
  // <0 end of log / error.
  int spinOnce(int timeout_ms);
  void requestStop() { stop_requested_ = true; }

  // For handlers: count a refused input; the reason is logged the first time it is seen.
  void reject(const std::string& channel, const std::string& reason);
  void countDropped(int64_t n = 1) { counters_.dropped += n; }
  const BusCounters& counters() const { return counters_; }

  lcm::LCM& lcm() { return *lcm_; }

 private:
  struct SubscriptionBase {
    virtual ~SubscriptionBase() = default;
    Bus* bus = nullptr;
    lcm::Subscription* lcm_subscription = nullptr;
    void onRaw(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
    virtual bool decodeAndHandle(const void* data, uint32_t size, const std::string& channel) = 0;
  };
  template <class Msg>
  struct Subscription final : SubscriptionBase {
    Handler<Msg> handler;
    bool decodeAndHandle(const void* data, uint32_t size, const std::string& channel) override {
      Msg msg;
      if (msg.decode(data, 0, size) < 0) return false;
      bus->noteMessageTime(msg.utime);
      handler(msg, channel);
      return true;
    }
  };
  struct Timer {
    std::chrono::milliseconds period;
    std::chrono::steady_clock::time_point next;
    std::function<void()> callback;
  };

  void attach(std::unique_ptr<SubscriptionBase> sub, const std::string& channel_regex, int capacity);
  void noteMessageTime(int64_t utime) {
    if (utime > counters_.last_message_utime) counters_.last_message_utime = utime;
  }
  void fireDueTimers();
  int millisecondsToNextTimer() const;
  void logOnce(const std::string& key, const std::string& text);

  std::string url_;
  bool is_log_file_ = false;
  std::unique_ptr<lcm::LCM> lcm_;
  std::vector<std::unique_ptr<SubscriptionBase>> subscriptions_;
  std::vector<Timer> timers_;
  BusCounters counters_;
  std::unordered_set<std::string> logged_once_;
  std::atomic<bool> stop_requested_{false};
};

template <class Msg>
void Bus::subscribe(const std::string& channel_regex, Handler<Msg> handler, int queue_capacity) {
  auto sub = std::make_unique<Subscription<Msg>>();
  sub->handler = std::move(handler);
  attach(std::move(sub), channel_regex, queue_capacity);
}

}  // namespace glint::runtime

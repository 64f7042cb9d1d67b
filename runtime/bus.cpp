#include "runtime/bus.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>

#include "runtime/multicast_route.hpp"

namespace glint::runtime {

std::string resolveLcmUrl(const std::string& cli_url) {
  if (!cli_url.empty()) return cli_url;
  if (const char* env = std::getenv("LCM_DEFAULT_URL"); env != nullptr && *env != '\0') return env;
  return kDefaultLcmUrl;
}

Bus::Bus(const std::string& url) : url_(url) {
  is_log_file_ = url_.rfind("file://", 0) == 0;
  const bool is_udpm = url_.rfind("udpm://", 0) == 0;
  if (is_udpm && !hasMulticastRoute()) {
    throw BusError("LCM cannot use " + url_ + ": this host has no multicast route. Fix (as root): " +
                   std::string(kMulticastRouteFix) + "  (or pass --lcm-url memq:// for one process)");
  }
  lcm_ = std::make_unique<lcm::LCM>(url_);
  if (!lcm_->good()) {
    std::string hint = is_udpm ? std::string(" Check the multicast route: ") + kMulticastRouteFix
                               : std::string(" Check the URL and, for file://, that the log exists.");
    throw BusError("LCM failed to start with " + url_ + "." + hint);
  }
}

Bus::~Bus() {
  for (auto& sub : subscriptions_) {
    if (sub->lcm_subscription != nullptr) lcm_->unsubscribe(sub->lcm_subscription);
  }
}

void Bus::SubscriptionBase::onRaw(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  try {
    if (!decodeAndHandle(rbuf->data, rbuf->data_size, channel)) {
      ++bus->counters_.decode_errors;
      bus->logOnce("decode:" + channel, "malformed or foreign message on channel " + channel +
                                            " (counted and skipped; further ones are only counted)");
      return;
    }
    ++bus->counters_.received;
  } catch (const std::exception& e) {
    ++bus->counters_.handler_errors;
    bus->logOnce("handler:" + channel, "handler for " + channel + " failed: " + e.what() + " (message skipped)");
  }
}

void Bus::attach(std::unique_ptr<SubscriptionBase> sub, const std::string& channel_regex, int capacity) {
  if (capacity <= 0) throw BusError("queue capacity for " + channel_regex + " must be positive");
  sub->bus = this;
  sub->lcm_subscription = lcm_->subscribe(channel_regex, &SubscriptionBase::onRaw, sub.get());
  if (sub->lcm_subscription == nullptr) throw BusError("LCM refused the subscription to " + channel_regex);
  sub->lcm_subscription->setQueueCapacity(capacity);
  subscriptions_.push_back(std::move(sub));
}

void Bus::addTimer(std::chrono::milliseconds period, std::function<void()> callback) {
  timers_.push_back(Timer{period, std::chrono::steady_clock::now() + period, std::move(callback)});
}

void Bus::reject(const std::string& channel, const std::string& reason) {
  ++counters_.rejected;
  logOnce("reject:" + channel + ":" + reason, "rejected input on " + channel + ": " + reason +
                                                   " (counted; repeats are not logged)");
}

void Bus::logOnce(const std::string& key, const std::string& text) {
  if (logged_once_.insert(key).second) spdlog::warn("{}", text);
}

void Bus::fireDueTimers() {
  const auto now = std::chrono::steady_clock::now();
  for (auto& timer : timers_) {
    if (now >= timer.next) {
      timer.next += timer.period;
      if (timer.next < now) timer.next = now + timer.period;  // do not fire a burst after a stall
      timer.callback();
    }
  }
}

int Bus::millisecondsToNextTimer() const {
  const auto now = std::chrono::steady_clock::now();
  int64_t wait_ms = 100;  // bounded, so a stop request is seen within 0.1 s
  for (const auto& timer : timers_) {
    const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(timer.next - now).count();
    wait_ms = std::min<int64_t>(wait_ms, std::max<int64_t>(ms, 0));
  }
  return static_cast<int>(wait_ms);
}

int Bus::spinOnce(int timeout_ms) {
  int status = 0;
  if (is_log_file_) {
    status = lcm_->handle() == 0 ? 1 : -1;  // file provider: -1 at the end of the log
  } else {
    status = lcm_->handleTimeout(std::max(timeout_ms, 0));
  }
  fireDueTimers();
  return status;
}

int Bus::run(const std::atomic<bool>* stop_flag) {
  while (!stop_requested_ && (stop_flag == nullptr || !*stop_flag)) {
    const int status = spinOnce(millisecondsToNextTimer());
    if (status < 0) {
      if (is_log_file_) return 1;
      if (errno == EINTR) continue;  // a signal: the loop condition decides
      spdlog::error("LCM handle failed on {}", url_);
      return -1;
    }
  }
  return 0;
}

}  // namespace glint::runtime

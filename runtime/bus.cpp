#include "runtime/bus.hpp"

#include <poll.h>

#include <thread>

#include <lcm/lcm-cpp.hpp>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>

#include "runtime/log_bus.hpp"
#include "runtime/multicast_route.hpp"

namespace glint::runtime {

std::string resolveLcmUrl(const std::string& cli_url) {
  if (!cli_url.empty()) return cli_url;
  if (const char* env = std::getenv("LCM_DEFAULT_URL"); env != nullptr && *env != '\0') return env;
  return kDefaultLcmUrl;
}

// ---- Bus: what both backends share.

void Bus::publishBytes(const std::string& channel, const void* data, uint32_t size, int link_id) {
  if (faults_ != nullptr && !faults_->allowSend(channel, data, size)) return;  // muted on purpose
  if (outbound_) {
    const auto* bytes = static_cast<const uint8_t*>(data);
    outbound_buffer_.assign(bytes, bytes + size);
    outbound_(channel, &outbound_buffer_);
    data = outbound_buffer_.data();
    size = static_cast<uint32_t>(outbound_buffer_.size());
  }
  if (!sendBytes(channel, data, size, link_id)) return;
  ++counters_.published;
  auto [it, first] = sent_per_channel_.try_emplace(channel);
  if (first) it->second.place = sendPlace(channel);
  ++it->second.messages;
  it->second.bytes += size;
}

void Bus::reject(const std::string& channel, const std::string& reason) {
  ++counters_.rejected;
  logOnce("reject:" + channel + ":" + reason, "rejected input on " + channel + ": " + reason +
                                                   " (counted; repeats are not logged)");
}

void Bus::logOnce(const std::string& key, const std::string& text) {
  if (logged_once_.insert(key).second) spdlog::warn("{}", text);
}

void Bus::countDecodeError(const std::string& channel, const std::string& why) {
  ++counters_.decode_errors;
  ++decode_errors_per_channel_[channel];
  logOnce("decode:" + channel, "malformed or foreign message on channel " + channel + " (" + why +
                                   "; counted and skipped; further ones are only counted)");
}

void Bus::countHandlerError(const std::string& channel, const char* what) {
  ++counters_.handler_errors;
  logOnce("handler:" + channel, "handler for " + channel + " failed: " + what + " (message skipped)");
}

// ---- LcmBus

struct LcmBus::Subscription {
  RawHandler handler;
  RecordHandler record;  // a recorder's instead
  std::vector<std::pair<lcm::LCM*, lcm::Subscription*>> lcm_subscriptions;  // one per bus it listens on
  void onRaw(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
    if (record) return record(rbuf->recv_utime, rbuf->data, rbuf->data_size, channel);
    handler(rbuf->data, rbuf->data_size, channel);
  }
};

namespace {
std::unique_ptr<lcm::LCM> openLcm(const std::string& url) {
  const bool is_udpm = url.rfind("udpm://", 0) == 0;
  if (is_udpm && !hasMulticastRoute()) {
    throw BusError("LCM cannot use " + url + ": this host has no multicast route. Fix (as root): " +
                   std::string(kMulticastRouteFix) + "  (or pass --lcm-url memq:// for one process)");
  }
  auto lcm = std::make_unique<lcm::LCM>(url);
  if (!lcm->good()) {
    std::string hint = is_udpm ? std::string(" Check the multicast route: ") + kMulticastRouteFix
                               : std::string(" Check the URL.");
    throw BusError("LCM failed to start with " + url + "." + hint);
  }
  return lcm;
}
}  // namespace

LcmBus::LcmBus(const std::string& url) : LcmBus(BusUrls{url, {}, "", BusPlacement()}) {}

LcmBus::LcmBus(const BusUrls& urls) : url_(urls.swarm), placement_(urls.placement) {
  endpoints_.push_back(Endpoint{BusPlace::kSwarm, urls.swarm, openLcm(urls.swarm)});
  for (const auto& url : urls.onboard) endpoints_.push_back(Endpoint{BusPlace::kOnboard, url, openLcm(url)});
  if (!urls.sim.empty()) endpoints_.push_back(Endpoint{BusPlace::kSim, urls.sim, openLcm(urls.sim)});
  for (const auto& [id, url] : urls.links) endpoints_.push_back(Endpoint{BusPlace::kLink, url, openLcm(url), id});
  if (!urls.telemetry.empty()) endpoints_.push_back(Endpoint{BusPlace::kTelemetry, urls.telemetry, openLcm(urls.telemetry)});
  if (!urls.command.empty()) endpoints_.push_back(Endpoint{BusPlace::kCommand, urls.command, openLcm(urls.command)});
}

LcmBus::~LcmBus() {
  for (auto& sub : subscriptions_)
    for (auto& [lcm, s] : sub->lcm_subscriptions) lcm->unsubscribe(s);
}

std::vector<LcmBus::Endpoint*> LcmBus::endpointsFor(BusPlace place, int id) {
  std::vector<Endpoint*> out;
  if (place == BusPlace::kLink && id >= 0)
    for (auto& e : endpoints_)
      if (e.place == place && e.aircraft_id == id) return {&e};
  for (auto& e : endpoints_)
    if (e.place == place) out.push_back(&e);
  if (out.empty()) out.push_back(&endpoints_.front());  // no bus of its own here: the swarm bus
  return out;
}

void LcmBus::addSubscription(const std::string& channel_regex, std::unique_ptr<Subscription> sub, int queue_capacity) {
  std::vector<Endpoint*> targets;
  // A regex that names one channel ("ODOM_3") listens on that aircraft's link only.
  const bool literal = literalHead(channel_regex).size() == channel_regex.size();
  const int id = literal ? channelId(channel_regex) : -1;
  for (const BusPlace place : placement_.placesFor(channel_regex))
    for (Endpoint* e : endpointsFor(place, id))
      if (std::find(targets.begin(), targets.end(), e) == targets.end()) targets.push_back(e);
  for (Endpoint* e : targets) {
    lcm::Subscription* s = e->lcm->subscribe(channel_regex, &Subscription::onRaw, sub.get());
    if (s == nullptr) throw BusError("LCM refused the subscription to " + channel_regex + " on " + e->url);
    s->setQueueCapacity(queue_capacity);
    sub->lcm_subscriptions.emplace_back(e->lcm.get(), s);
    e->listening = true;
  }
  subscriptions_.push_back(std::move(sub));
}

void LcmBus::subscribeBytes(const std::string& channel_regex, RawHandler handler, int queue_capacity) {
  auto sub = std::make_unique<Subscription>();
  sub->handler = std::move(handler);
  addSubscription(channel_regex, std::move(sub), queue_capacity);
}

void Bus::subscribeRecording(const std::string&, RecordHandler, int) {
  throw BusError("this bus (" + url() + ") cannot record: a recorder needs a live bus");
}

void LcmBus::subscribeRecording(const std::string& channel_regex, RecordHandler handler, int queue_capacity) {
  if (queue_capacity <= 0) throw BusError("queue capacity for " + channel_regex + " must be positive");
  auto sub = std::make_unique<Subscription>();
  sub->record = std::move(handler);
  addSubscription(channel_regex, std::move(sub), queue_capacity);
}

bool LcmBus::sendBytes(const std::string& channel, const void* data, uint32_t size, int link_id) {
  bool sent = true;
  for (Endpoint* e : endpointsFor(placement_.placeOf(channel), link_id >= 0 ? link_id : channelId(channel)))
    sent = e->lcm->publish(channel, data, size) == 0 && sent;
  return sent;
}

BusPlace LcmBus::sendPlace(const std::string& channel) {
  return endpointsFor(placement_.placeOf(channel), channelId(channel)).front()->place;
}

void LcmBus::addTimer(std::chrono::milliseconds period, std::function<void()> callback) {
  timers_.push_back(Timer{period, std::chrono::steady_clock::now() + period, std::move(callback)});
}

void LcmBus::fireDueTimers() {
  const auto now = std::chrono::steady_clock::now();
  for (auto& timer : timers_) {
    if (now >= timer.next) {
      timer.next += timer.period;
      if (timer.next < now) timer.next = now + timer.period;  // do not fire a burst after a stall
      timer.callback();
    }
  }
}

int LcmBus::millisecondsToNextTimer() const {
  const auto now = std::chrono::steady_clock::now();
  int64_t wait_ms = 100;  // bounded, so a stop request is seen within 0.1 s
  for (const auto& timer : timers_) {
    // Rounded up: a timer due in 0.9 ms waits 1 ms, not 0 (which would spin until it is due).
    const auto us = std::chrono::duration_cast<std::chrono::microseconds>(timer.next - now).count();
    wait_ms = std::min<int64_t>(wait_ms, std::max<int64_t>((us + 999) / 1000, 0));
  }
  return static_cast<int>(wait_ms);
}

void Bus::addReadable(int, std::function<void()>) {
  throw BusError("this bus (" + url() + ") cannot watch devices: run the driver on a live bus");
}

void LcmBus::addReadable(int fd, std::function<void()> on_readable) {
  if (fd < 0) throw BusError("addReadable: not an open file descriptor");
  readables_.emplace_back(fd, std::move(on_readable));
}

int LcmBus::spinOnce(int timeout_ms) {
  if (readables_.empty() && endpoints_.size() == 1) {
    const int status = endpoints_.front().lcm->handleTimeout(std::max(timeout_ms, 0));
    fireDueTimers();
    return status;
  }
  return spinEndpoints(timeout_ms);
}

// The buses that listen and the devices in one poll: whichever has bytes is served first. (A bus
// nobody subscribed on is not polled: asking LCM for its socket would join its group.)
int LcmBus::spinEndpoints(int timeout_ms) {
  std::vector<pollfd> fds;
  std::vector<lcm::LCM*> polled;
  for (auto& e : endpoints_) {
    if (!e.listening) continue;
    fds.push_back(pollfd{e.lcm->getFileno(), POLLIN, 0});
    polled.push_back(e.lcm.get());
  }
  for (const auto& r : readables_) fds.push_back(pollfd{r.first, POLLIN, 0});
  const int ready = ::poll(fds.data(), fds.size(), std::max(timeout_ms, 0));
  if (ready < 0) return errno == EINTR ? 0 : -1;
  int status = 0;
  // Each ready bus is drained (up to a bound, so that one flooded bus cannot hold up the others
  // for long): a message per poll would cost a poll per message.
  constexpr int kMaxPerBusAndCycle = 256;
  for (std::size_t k = 0; k < polled.size(); ++k) {
    if (fds[k].fd < 0 || (fds[k].revents & POLLIN)) {
      for (int n = 0; n < kMaxPerBusAndCycle; ++n) {
        const int handled = polled[k]->handleTimeout(0);
        if (handled < 0) return handled;
        if (handled == 0) break;
        status += handled;
      }
    }
  }
  for (std::size_t k = polled.size(); k < fds.size(); ++k)
    if (fds[k].revents & (POLLIN | POLLERR | POLLHUP)) readables_[k - polled.size()].second();
  fireDueTimers();
  return status;
}

int LcmBus::run(const std::atomic<bool>* stop_flag) {
  while (!stopRequested() && (stop_flag == nullptr || !*stop_flag)) {
    const auto began = std::chrono::steady_clock::now();
    const int handled = spinOnce(millisecondsToNextTimer());
    if (handled < 0) {
      if (errno == EINTR) continue;  // a signal: the loop condition decides
      spdlog::error("LCM handle failed on {}", url_);
      return -1;
    }
    if (handled > 0 && batch_cycle_.count() > 0) {
      // Let the cycle's messages gather; a timer due sooner ends the wait.
      const auto until = std::min(began + batch_cycle_, std::chrono::steady_clock::now() +
                                                            std::chrono::milliseconds(millisecondsToNextTimer()));
      std::this_thread::sleep_until(until);
    }
  }
  return 0;
}

std::unique_ptr<Bus> openBus(const std::string& url) {
  if (url.rfind("file://", 0) == 0) {
    std::string path = url.substr(7);
    if (const auto q = path.find('?'); q != std::string::npos) path.resize(q);
    LogBusOptions options;
    options.input_path = path;
    return std::make_unique<LogBus>(options);
  }
  return std::make_unique<LcmBus>(url);
}

}  // namespace glint::runtime

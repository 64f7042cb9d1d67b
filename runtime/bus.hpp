// The bus every glint process talks through: one interface, two backends.
//  - LcmBus: live LCM, by URL: udpm:// (the swarm), memq:// (one process, tests).
//  - LogBus (runtime/log_bus.hpp): a recorded log, dispatched in log order on message time, and
//    optionally a log written with what the processes publish (replay).
// Process objects (estimator, controller, agent, simulator) take a Bus& and run unchanged on
// either; openBus(url) picks the backend (file://LOG gives a LogBus).
// Typed subscriptions take an explicit queue capacity; decoding happens here, so a malformed or
// foreign message is counted and logged once per channel, never handed to a handler.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <unordered_set>
#include <vector>

#include "lcmtypes/check.hpp"
#include "runtime/bus_placement.hpp"

namespace lcm {
class LCM;
}

namespace glint::runtime {

// ttl=0 keeps traffic on this host; recv_buf_size avoids losing large messages (docs/lcm.md).
inline constexpr const char* kDefaultLcmUrl = "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304";
// Subscription queue depth unless a caller says otherwise (LCM's own default of 30 drops bursts).
inline constexpr int kDefaultQueueCapacity = 1000;

// The URL to use: the command line's, else $LCM_DEFAULT_URL, else kDefaultLcmUrl.
std::string resolveLcmUrl(const std::string& cli_url);

class BusError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// What a process sent on one channel, since it started.
struct ChannelTraffic {
  BusPlace place = BusPlace::kSwarm;  // the bus it went on (its place, or the swarm bus for want of one)
  int64_t messages = 0;
  int64_t bytes = 0;  // as handed to LCM: the encoded message and any signature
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

// Faults injected on purpose (testing only; runtime/fault_injector.hpp implements it). The bus
// hands every received message to onReceive before anything else (the injector delivers it now,
// later, twice or never), asks allowSend before sending, and restamps a decoded message's utime
// with stamp() when skewsClock().
class BusFaults {
 public:
  using Delivery = std::function<void(const void* data, uint32_t size, const std::string& channel)>;
  virtual ~BusFaults() = default;
  virtual void onReceive(const std::string& channel, const void* data, uint32_t size,
                         const std::shared_ptr<const Delivery>& deliver) = 0;
  virtual bool allowSend(const std::string& channel, const void* data, uint32_t size) = 0;
  virtual bool skewsClock() const = 0;
  virtual int64_t stamp(const std::string& channel, int64_t utime) = 0;
};

class Bus {
 public:
  virtual ~Bus() = default;
  Bus(const Bus&) = delete;
  Bus& operator=(const Bus&) = delete;

  virtual const std::string& url() const = 0;
  // True for a backend whose input ends (a log): run() then returns 1 at its end.
  virtual bool isLog() const = 0;

  // Handler for a decoded message; channel is the concrete channel it arrived on.
  template <class Msg>
  using Handler = std::function<void(const Msg& msg, const std::string& channel)>;

  // channel_regex is anchored (^...$). queue_capacity is mandatory by design.
  template <class Msg>
  void subscribe(const std::string& channel_regex, Handler<Msg> handler, int queue_capacity);
  // With a relevance test: a message it turns down is dropped before its signature is verified
  // (decoded first, by the checked decoder), neither received nor rejected. For a channel most of
  // whose messages are someone else's (an agent hears every UWB_RANGE, uses its own): with
  // identities a signature costs ~70 us, the test a few ns.
  template <class Msg>
  using Relevance = std::function<bool(const Msg& msg)>;
  template <class Msg>
  void subscribe(const std::string& channel_regex, Handler<Msg> handler, int queue_capacity, Relevance<Msg> relevant);

  template <class Msg>
  void publish(const std::string& channel, const Msg& msg) {
    const int size = msg.getEncodedSize();
    if (size < 0) return;
    encode_buffer_.resize(static_cast<std::size_t>(size));
    if (msg.encode(encode_buffer_.data(), 0, size) < 0) return;
    publishBytes(channel, encode_buffer_.data(), static_cast<uint32_t>(size));
  }
  // An already encoded message (tools, and tests that send garbage on purpose).
  void publishBytes(const std::string& channel, const void* data, uint32_t size) { publishBytes(channel, data, size, -1); }
  // A message for one aircraft on a channel whose name says none (the simulator's range, for each
  // of its two ends): on that aircraft's link when the channel lives on the links here, else as
  // publish() sends it.
  template <class Msg>
  void publishForAircraft(int aircraft_id, const std::string& channel, const Msg& msg) {
    const int size = msg.getEncodedSize();
    if (size < 0) return;
    encode_buffer_.resize(static_cast<std::size_t>(size));
    if (msg.encode(encode_buffer_.data(), 0, size) < 0) return;
    publishBytes(channel, encode_buffer_.data(), static_cast<uint32_t>(size), aircraft_id);
  }
  // Whether channel goes on the aircraft's links here (not the swarm bus for want of them).
  bool onLinks(const std::string& channel) { return sendPlace(channel) == BusPlace::kLink; }

  // Hooks on every message, whatever the backend. An outbound filter may rewrite what is sent
  // (e.g. append a signature); an inbound filter sees every received message before it is
  // decoded and may refuse it (counted as rejected, with the reason logged once) or narrow it to
  // its payload (e.g. strip and check a signature). None set: bytes pass unchanged.
  using OutboundFilter = std::function<void(const std::string& channel, std::vector<uint8_t>* bytes)>;
  using InboundFilter =
      std::function<bool(const std::string& channel, const uint8_t** data, uint32_t* size, std::string* why)>;
  void setOutboundFilter(OutboundFilter filter) { outbound_ = std::move(filter); }
  void setInboundFilter(InboundFilter filter) { inbound_ = std::move(filter); }
  // Where the message's own bytes end, unchecked (before a signature trailer): what a relevance
  // test decodes. None set: the whole message.
  using PayloadView = std::function<uint32_t(const uint8_t* data, uint32_t size)>;
  void setPayloadView(PayloadView view) { payload_view_ = std::move(view); }
  // Injected faults (nullptr: none, the default); not owned, must outlive the bus's dispatching.
  void setFaults(BusFaults* faults) { faults_ = faults; }

  // Live buses: after a cycle that handled messages, wait until `cycle` has passed since it
  // began before looking again, so a process fed hundreds of small messages a second (an
  // estimator hears every agent state) takes them in batches, one wake-up per cycle instead of
  // one per message; what it publishes is then at most `cycle` late. 0 (the default): none. A log
  // has no wall clock to wait on: ignored.
  virtual void setBatchCycle(std::chrono::milliseconds /*cycle*/) {}

  // Periodic callbacks: on the wall clock for live buses (heartbeats, watchdogs), on message time
  // for a log.
  virtual void addTimer(std::chrono::milliseconds period, std::function<void()> callback) = 0;
  // A device the process reads beside the bus (a serial port, a UDP socket to an autopilot):
  // on_readable runs in the bus's loop whenever fd has bytes, so the process stays on one thread.
  // Live buses only (a log has no devices: BusError).
  virtual void addReadable(int fd, std::function<void()> on_readable);

  // Handles messages and timers until requestStop(), *stop_flag, or the end of a log.
  // Returns 0 when stopped, 1 at the end of a log, -1 on a bus error.
  virtual int run(const std::atomic<bool>* stop_flag = nullptr) = 0;
  // One step: waits up to timeout_ms for one message, fires due timers. >0 handled, 0 none,
  // <0 end of log / error.
  virtual int spinOnce(int timeout_ms) = 0;
  void requestStop() { stop_requested_ = true; }

  // For a recorder: every message on channel_regex as it came off the wire (before signature
  // verification and fault injection: trailers included) with the time it was received, us since
  // the epoch. Only a live bus records (the default throws).
  using RecordHandler =
      std::function<void(int64_t recv_utime, const void* data, uint32_t size, const std::string& channel)>;
  virtual void subscribeRecording(const std::string& channel_regex, RecordHandler handler, int queue_capacity);

  // For handlers: count a refused input; the reason is logged the first time it is seen.
  void reject(const std::string& channel, const std::string& reason);
  void countDropped(int64_t n = 1) { counters_.dropped += n; }
  const BusCounters& counters() const { return counters_; }
  const std::map<std::string, int64_t>& decodeErrorsPerChannel() const { return decode_errors_per_channel_; }
  const std::map<std::string, ChannelTraffic>& sentPerChannel() const { return sent_per_channel_; }

 protected:
  Bus() = default;
  using RawHandler = std::function<void(const void* data, uint32_t size, const std::string& channel)>;
  virtual void subscribeBytes(const std::string& channel_regex, RawHandler handler, int queue_capacity) = 0;
  // link_id >= 0: that aircraft's link for a channel placed on the links (-1: the channel's id).
  virtual bool sendBytes(const std::string& channel, const void* data, uint32_t size, int link_id) = 0;
  // The bus a channel's messages go on (one bus: the swarm's).
  virtual BusPlace sendPlace(const std::string& /*channel*/) { return BusPlace::kSwarm; }
  bool stopRequested() const { return stop_requested_; }
  void logOnce(const std::string& key, const std::string& text);

 private:
  void publishBytes(const std::string& channel, const void* data, uint32_t size, int link_id);
  template <class Msg>
  void deliver(const Handler<Msg>& handler, const Relevance<Msg>& relevant, const void* data, uint32_t size,
               const std::string& channel);
  void countDecodeError(const std::string& channel, const std::string& why);
  void countHandlerError(const std::string& channel, const char* what);

  BusCounters counters_;
  std::map<std::string, int64_t> decode_errors_per_channel_;
  std::map<std::string, ChannelTraffic> sent_per_channel_;
  std::unordered_set<std::string> logged_once_;
  std::vector<uint8_t> encode_buffer_, outbound_buffer_;
  OutboundFilter outbound_;
  InboundFilter inbound_;
  PayloadView payload_view_;
  BusFaults* faults_ = nullptr;
  std::atomic<bool> stop_requested_{false};
};

// The buses of one process (runtime/bus_placement.hpp): the swarm bus always; an aircraft's
// process its onboard bus, a ground tool on the aircraft's host possibly several; the simulator's.
struct BusUrls {
  std::string swarm;
  std::vector<std::string> onboard;
  std::string sim;  // empty: none
  BusPlacement placement;
  // Per aircraft id, its link to the simulator: an aircraft's process its own, the simulator and
  // a ground tool every one.
  std::map<int, std::string> links = {};
  std::string telemetry = {};  // heartbeats and pose summaries to the ground; empty: none
  std::string command = {};    // the ground's formation to the aircraft; empty: none
};

// Live LCM: udpm:// or memq://, on one bus or several (BusUrls): a message is published on the
// bus its channel's place names (the swarm bus when this process has none there), a
// subscription listens on every bus its regex can hear. Throws BusError with the fix when LCM
// cannot start (for udpm: the missing multicast route).
class LcmBus final : public Bus {
 public:
  explicit LcmBus(const std::string& url);
  explicit LcmBus(const BusUrls& urls);
  ~LcmBus() override;

  const std::string& url() const override { return url_; }
  bool isLog() const override { return false; }
  void addTimer(std::chrono::milliseconds period, std::function<void()> callback) override;
  void addReadable(int fd, std::function<void()> on_readable) override;
  int run(const std::atomic<bool>* stop_flag = nullptr) override;
  int spinOnce(int timeout_ms) override;
  void subscribeRecording(const std::string& channel_regex, RecordHandler handler, int queue_capacity) override;
  void setBatchCycle(std::chrono::milliseconds cycle) override { batch_cycle_ = cycle; }

 protected:
  void subscribeBytes(const std::string& channel_regex, RawHandler handler, int queue_capacity) override;
  bool sendBytes(const std::string& channel, const void* data, uint32_t size, int link_id) override;
  BusPlace sendPlace(const std::string& channel) override;

 private:
  struct Subscription;
  struct Endpoint {
    BusPlace place;
    std::string url;
    std::unique_ptr<lcm::LCM> lcm;
    int aircraft_id = -1;    // a link's aircraft
    bool listening = false;  // has a subscription: its socket is polled
  };
  struct Timer {
    std::chrono::milliseconds period;
    std::chrono::steady_clock::time_point next;
    std::function<void()> callback;
  };
  void fireDueTimers();
  int millisecondsToNextTimer() const;
  void addSubscription(const std::string& channel_regex, std::unique_ptr<Subscription> sub, int queue_capacity);
  // The buses of a place (a link: aircraft id's when there is one for it); none here: the swarm's.
  std::vector<Endpoint*> endpointsFor(BusPlace place, int id = -1);
  int spinEndpoints(int timeout_ms);

  std::string url_;
  std::vector<Endpoint> endpoints_;  // [0]: the swarm bus
  BusPlacement placement_;
  std::vector<std::unique_ptr<Subscription>> subscriptions_;
  std::vector<Timer> timers_;
  std::vector<std::pair<int, std::function<void()>>> readables_;
  std::chrono::milliseconds batch_cycle_{0};
};

// The backend for a URL: file://PATH[?...] -> a LogBus reading PATH (no output log); anything
// else -> LcmBus.
std::unique_ptr<Bus> openBus(const std::string& url);

template <class Msg>
void Bus::subscribe(const std::string& channel_regex, Handler<Msg> handler, int queue_capacity) {
  subscribe<Msg>(channel_regex, std::move(handler), queue_capacity, Relevance<Msg>());
}

template <class Msg>
void Bus::subscribe(const std::string& channel_regex, Handler<Msg> handler, int queue_capacity, Relevance<Msg> relevant) {
  if (queue_capacity <= 0) throw BusError("queue capacity for " + channel_regex + " must be positive");
  auto direct = std::make_shared<const BusFaults::Delivery>(
      [this, h = std::move(handler), r = std::move(relevant)](const void* data, uint32_t size, const std::string& channel) {
        deliver<Msg>(h, r, data, size, channel);
      });
  subscribeBytes(
      channel_regex,
      [this, direct](const void* data, uint32_t size, const std::string& channel) {
        if (faults_ != nullptr) return faults_->onReceive(channel, data, size, direct);
        (*direct)(data, size, channel);
      },
      queue_capacity);
}

template <class Msg>
void Bus::deliver(const Handler<Msg>& handler, const Relevance<Msg>& relevant, const void* data, uint32_t size,
                  const std::string& channel) {
  const auto* bytes = static_cast<const uint8_t*>(data);
  Msg msg;
  std::string why;
  if (relevant && inbound_) {
    // Decoded from its own bytes, asked, and only then verified (the checked decode is the same
    // the verified message gets; the verification still sees every byte).
    const uint32_t payload = payload_view_ ? payload_view_(bytes, size) : size;
    if (!lcmtypes::decodeChecked(bytes, payload, &msg, &why)) return countDecodeError(channel, why);
    if (!relevant(msg)) return;
    if (!inbound_(channel, &bytes, &size, &why)) return reject(channel, why);
    if (size != payload) return reject(channel, "the signed payload is not the message decoded");
  } else {
    if (inbound_ && !inbound_(channel, &bytes, &size, &why)) return reject(channel, why);
    // Checked before decoding: an inflated count is refused before the decoder allocates for it.
    if (!lcmtypes::decodeChecked(bytes, size, &msg, &why)) return countDecodeError(channel, why);
    if (relevant && !relevant(msg)) return;
  }
  if (faults_ != nullptr && faults_->skewsClock()) msg.utime = faults_->stamp(channel, msg.utime);
  if (msg.utime > counters_.last_message_utime) counters_.last_message_utime = msg.utime;
  try {
    handler(msg, channel);
    ++counters_.received;
  } catch (const std::exception& e) {
    countHandlerError(channel, e.what());
  }
}

}  // namespace glint::runtime

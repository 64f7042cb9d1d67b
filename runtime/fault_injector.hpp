// The faults of one process's bus, on purpose (testing; runtime/fault_spec.hpp says what): it sits
// between the backend and the typed decoding (Bus::setFaults), so the same faults hit a process
// live and on a log. Receive side: loss (independent, and bursty after Gilbert-Elliott: a good
// and a bad state, every message lost in the bad one), delay with jitter, duplication,
// reordering, a partition schedule; send side: a mute schedule; and the host's clock error on
// the inputs it stamps itself (the sensors).
//
// Everything runs on message time, never the wall clock: a message's fate depends on its own
// utime (the partition and mute windows), on the process's message time (the newest utime it has
// received: a delayed message is handed over once that has advanced by its delay) and on one
// seeded generator drawn in arrival order. The same input order and seed give the same faults
// (a replay on a log reproduces them); a live bus's arrival order is what the network gave.
// Heartbeats (STATUS_*) carry the wall clock and are never faulted, so supervision still sees a
// process that is muted or partitioned.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <random>
#include <regex>
#include <string>
#include <vector>

#include "runtime/bus.hpp"
#include "runtime/fault_spec.hpp"

namespace glint::runtime {

struct FaultCounts {
  int64_t seen = 0;          // received messages subject to faults
  int64_t delivered = 0;     // handed over (duplicates included)
  int64_t lost = 0;          // independent loss
  int64_t burst_lost = 0;    // lost in a Gilbert-Elliott burst
  int64_t partitioned = 0;   // dropped by a partition window
  int64_t delayed = 0;       // held for a delay
  int64_t duplicated = 0;    // delivered a second time
  int64_t reordered = 0;     // held back behind the next message
  int64_t muted = 0;         // not sent: a mute window
  int64_t skewed = 0;        // inputs restamped by the host's clock error
  int64_t held_now = 0;      // waiting to be delivered
};

class FaultInjector final : public BusFaults {
 public:
  // Throws BusError when spec does not pass checkFaultSpec or clock_channels is no regex.
  explicit FaultInjector(FaultSpec spec);

  void onReceive(const std::string& channel, const void* data, uint32_t size,
                 const std::shared_ptr<const Delivery>& deliver) override;
  bool allowSend(const std::string& channel, const void* data, uint32_t size) override;
  bool skewsClock() const override { return spec_.clockFaults(); }
  int64_t stamp(const std::string& channel, int64_t utime) override;

  // Delivers everything still held (delayed or reordered), in due order; e.g. at the end of a log.
  void flush();

  const FaultSpec& spec() const { return spec_; }
  const FaultCounts& counts() const { return counts_; }
  // One line for the heartbeat's detail and the exit log, e.g.
  // "faults: of 1200 received lost 240 (burst 0), partitioned 0, delayed 0, ...".
  std::string summary() const;
  // The process's message time: the newest utime received (µs; -1 before any).
  int64_t nowUtime() const { return now_us_; }

  // The utime every glint message carries first (after the 8-byte fingerprint, big-endian);
  // false when there are fewer than 16 bytes.
  static bool peekUtime(const void* data, uint32_t size, int64_t* utime);

 private:
  struct Held {
    int64_t due_us;
    uint64_t order;
    std::string channel;
    std::vector<uint8_t> bytes;
    std::shared_ptr<const Delivery> deliver;
  };
  double uniform();
  double normal();
  void hold(int64_t due_us, const std::string& channel, const void* data, uint32_t size,
            const std::shared_ptr<const Delivery>& deliver);
  void releaseDue();
  void deliverNow(const Delivery& deliver, const void* data, uint32_t size, const std::string& channel);
  bool drawLoss();
  bool clockApplies(const std::string& channel);

  FaultSpec spec_;
  std::mt19937_64 rng_;
  double burst_enter_ = 0.0, burst_leave_ = 1.0;  // Gilbert-Elliott transition probabilities
  bool in_burst_ = false;
  int64_t now_us_ = -1;
  uint64_t next_order_ = 0;
  std::multimap<std::pair<int64_t, uint64_t>, Held> held_;  // by (due, arrival order)
  std::unique_ptr<Held> reorder_slot_;
  std::regex clock_channels_;
  std::map<std::string, bool> clock_applies_;
  FaultCounts counts_;
};

}  // namespace glint::runtime

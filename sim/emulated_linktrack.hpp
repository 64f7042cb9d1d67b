// The simulated aircraft's UWB radios as Nooploop LinkTrack modules (a scenario's
// `uwb: {device: linktrack}`): every aircraft's module writes the NLink NodeFrame2 a real one
// writes in distributed ranging (uwb/linktrack.hpp), one frame per exchange it takes part in —
// both ends hear a two-way range —, into a pseudo-terminal that the aircraft's glint-uwb driver
// opens as its serial port. glint-sim then publishes no UWB_RANGE.
//
// Time: the module's system time is the simulation time in ms (utime / 1000, wrapping at 2^32),
// so `glint-uwb --clock device` (offset 0) gives back the world's range times exactly (the world
// ranges on whole ms: 250 Hz is a 4 ms slot). A drifting counter would need a drift the driver
// cannot undo (it takes an offset only).
//
// EmulatedLinkTrack is plain bytes (no fds): the frames queue per module, bounded; a writer
// takes what fits from the front (LinkTrackPty does it non-blocking); a frame that does not fit
// into the queue is dropped whole and counted, so the stream never carries a cut frame.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include "sim/events.hpp"
#include "uwb/linktrack.hpp"

namespace glint::sim {

// The emulated module's signal levels: a constant line-of-sight level; an NLOS outlier (the
// world's RangeEvent::nlos) loses first-path power (fp - rx is how a module flags NLOS).
struct LinkTrackRadioModel {
  double rx_rssi_dbm = -80.0;
  double fp_rssi_dbm = -82.0;
  double nlos_fp_drop_db = 10.0;
  double supply_voltage_v = 5.0;
};

// The module's system time at sim time utime: ms, wrapping at 2^32.
inline uint32_t linktrackSystemTimeMs(int64_t utime) {
  return static_cast<uint32_t>(static_cast<uint64_t>(utime / 1000));
}

// The NodeFrame2 aircraft `own`'s module sends for exchange r (own must be one of its ends):
// role tag, id own, system (and local) time of the exchange, one remote node: the other end,
// the distance in mm (the encoder rounds: the module's resolution), the model's RSSI.
linktrack::LinkTrackFrame linktrackFrame(const RangeEvent& r, int own, const LinkTrackRadioModel& model = {});

// The file in the run folder that names aircraft id's pseudo-terminal (its slave's path, one line).
std::string linktrackPtyFile(const std::string& dir, int id);

struct LinkTrackCounters {
  uint64_t frames = 0;          // encoded
  uint64_t frames_written = 0;  // wholly taken by the writer
  uint64_t dropped = 0;         // frames that found the queue full (the reader is slow or absent)
  uint64_t bytes_written = 0;
};

class EmulatedLinkTrack {
 public:
  explicit EmulatedLinkTrack(int id, std::size_t max_queued_bytes = 64 * 1024, LinkTrackRadioModel model = {});

  int id() const { return id_; }
  // Exchange r: a frame if this module is one of its ends (true), else nothing.
  bool onRange(const RangeEvent& r);
  // The queued bytes, oldest first, and the writer's report that it took n of them.
  const std::deque<uint8_t>& queued() const { return queue_; }
  void consumed(std::size_t n);
  const LinkTrackCounters& counters() const { return counters_; }

 private:
  int id_;
  std::size_t max_queued_;
  LinkTrackRadioModel model_;
  std::deque<uint8_t> queue_;
  std::deque<std::size_t> frame_ends_;  // queued frames' sizes, for counting whole frames written
  std::size_t front_done_ = 0;          // bytes of the front frame already written
  LinkTrackCounters counters_;
};

}  // namespace glint::sim

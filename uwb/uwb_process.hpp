// glint-uwb as an object on a Bus: reads a Nooploop LinkTrack module (a serial device, a
// pseudo-terminal, or a capture file of its bytes) through UwbDriver and publishes UWB_RANGE
// (uwb_range_t: the bus clock, this aircraft as sender and initiator, the node map's aircraft and
// tags). Its heartbeat (STATUS_UWB_<I>) carries the parser's and driver's counters, the signal
// levels per node (uwb_range_t has no RSSI fields) and "radio lost" in `detail` as key=value pairs.
#pragma once

#include <CLI/CLI.hpp>

#include <memory>
#include <string>

#include "runtime/process.hpp"
#include "uwb/uwb_driver.hpp"
#include "uwb/uwb_source.hpp"

namespace glint::uwb {

struct UwbSettings {
  std::string device;              // serial device, pseudo-terminal, or a capture file
  int baud = 921600;
  std::string node_map;            // NODE:AIRCRAFT[/TAG],... (empty: node id = aircraft id, no tags)
  bool fast = false;               // a capture file as fast as possible
  std::string clock = "host";      // host | device
  int64_t clock_offset_us = 0;     // --clock device: bus = module time + this
  int own_tag = -1;                // this aircraft's antenna (initiator_tag), -1: none
  double silent_after_s = 1.0;     // radio lost after this long without a good frame
};

// Adds glint-uwb's options to app.
void addUwbOptions(CLI::App& app, UwbSettings& settings);
// The driver's configuration from the settings (throws std::invalid_argument naming the option).
UwbDriverConfig driverConfig(const UwbSettings& settings, int own_id);

class UwbProcess {
 public:
  UwbProcess(runtime::Process& process, const UwbSettings& settings);
  ~UwbProcess();

  const UwbDriver& driver() const { return driver_; }
  int64_t published() const { return published_; }

 private:
  void onReadable();
  void onCaptureTick();
  void onTick();
  void deviceGone(const std::string& why);
  void tryReopen();
  void publishRanges();
  void updateStatus();

  runtime::Process& process_;
  UwbSettings settings_;
  UwbDriver driver_;
  std::unique_ptr<CaptureFile> capture_;
  int fd_ = -1;              // the device (kept as this number across a reopen)
  int idle_write_fd_ = -1;   // while the device is gone: the write end of the pipe standing in for it
  bool device_gone_ = false;
  bool finished_ = false;
  int64_t next_reopen_us_ = 0;
  int64_t published_ = 0, publish_refused_ = 0, device_lost_ = 0, reopened_ = 0;
  std::string range_channel_ = "UWB_RANGE";
};

}  // namespace glint::uwb

#include "swarm/host_launch.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <regex>
#include <sstream>
#include <stdexcept>

namespace glint::swarm {

std::set<int> parseAircraftList(const std::string& text, int num_agents) {
  if (text.empty()) throw std::invalid_argument("an empty list (give ids such as 0,1)");
  std::set<int> ids;
  size_t begin = 0;
  while (begin <= text.size()) {
    const size_t comma = std::min(text.find(',', begin), text.size());
    const std::string item = text.substr(begin, comma - begin);
    // Digits only, at most 4 of them: no sign, blank, hex or overflow reaches std::stoi.
    if (item.empty() || item.size() > 4 || item.find_first_not_of("0123456789") != std::string::npos)
      throw std::invalid_argument("'" + item + "' is not an aircraft id (expected ids such as 0,1)");
    const int id = std::stoi(item);
    if (id >= num_agents)
      throw std::invalid_argument(item + " is not an aircraft of this scenario (0.." + std::to_string(num_agents - 1) + ")");
    if (!ids.insert(id).second) throw std::invalid_argument(item + " is listed twice");
    begin = comma + 1;
  }
  return ids;
}

SimulatorWatch::SimulatorWatch(double duration_s, double wait_s, double silence_s, Clock::time_point start)
    // The last TRUTH of a run comes one 50 Hz period or so before the scenario's end.
    : end_us_(static_cast<int64_t>(std::llround(duration_s * 1e6)) - 100000),
      wait_(std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(wait_s))),
      silence_(std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(silence_s))),
      start_(start), last_heard_(start) {
  // The simulator sends TRUTH and ODOM every 20 ms of message time: a source more than 2 s ahead
  // of itself is refused until it is consistently there (the gate's re-base).
  gate_.max_forward_us = 2'000'000;
}

void SimulatorWatch::onTime(const std::string& source, int64_t utime_us, Clock::time_point now) {
  if (state_ != State::kWaiting && state_ != State::kRunning) return;
  // The simulator's time starts at 0 and ends at the scenario's duration.
  if (utime_us < 0 || utime_us > end_us_ + 2'000'000 || !clocks_[source].check(utime_us, gate_).ok()) {
    ++refused_;
    return;
  }
  last_heard_ = now;
  utime_us_ = std::max(utime_us_, utime_us);
  state_ = State::kRunning;
  // The end counts only from a source heard for a while (half a second of 50 Hz messages): a
  // lone first message at the scenario's end does not stop the run.
  if (++accepted_[source] >= kEndAfterMessages && utime_us >= end_us_) state_ = State::kFinished;
}

SimulatorWatch::State SimulatorWatch::poll(Clock::time_point now) {
  if (state_ == State::kWaiting && now - start_ > wait_) state_ = State::kNeverHeard;
  if (state_ == State::kRunning && now - last_heard_ > silence_) state_ = State::kSilent;
  return state_;
}

std::string SimulatorWatch::describe() const {
  char b[160];
  const double silence_s = std::chrono::duration<double>(silence_).count();
  switch (state_) {
    case State::kNeverHeard:
      std::snprintf(b, sizeof(b), "no simulator heard (TRUTH or this host's ODOM) in %.0f s",
                    std::chrono::duration<double>(wait_).count());
      return b;
    case State::kSilent:
      std::snprintf(b, sizeof(b), "the simulator fell silent at t = %.1f s (nothing for %.0f s)", utime_us_ * 1e-6,
                    silence_s);
      return b;
    case State::kFinished: return "scenario finished";
    case State::kRunning: return "running";
    case State::kWaiting: return "waiting for the simulator";
  }
  return {};
}

}  // namespace glint::swarm

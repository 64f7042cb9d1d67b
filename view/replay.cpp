#include "view/replay.hpp"

#include <glint/agent_state_t.hpp>
#include <glint/odometry_t.hpp>
#include <glint/pose_summary_t.hpp>
#include <glint/velocity_cmd_t.hpp>

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <regex>
#include <stdexcept>

#include "lcmtypes/check.hpp"
#include "runtime/log_file.hpp"
#include "sanity/message_checks.hpp"
#include "view/view_inputs.hpp"

namespace glint::view {

namespace {
bool startsWith(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }

// A message that is only counted for its rate: decoded and bounded like the others.
template <class Msg>
bool channelTime(const runtime::LogRecord& r, ChannelTime* out) {
  Msg m;
  if (!lcmtypes::decodeChecked(r.data.data(), r.data.size(), &m)) return false;
  if (*sanity::check(m)) return false;
  out->channel = r.channel;
  out->utime = m.utime;
  return true;
}

// A double parsed whole ("2.5"), finite, in [lo, hi].
bool parseNumber(const std::string& text, double lo, double hi, double* out) {
  if (text.empty() || text.size() > 32) return false;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || !std::isfinite(v) || v < lo || v > hi) return false;
  *out = v;
  return true;
}
}  // namespace

Replayer::Replayer(const std::string& path, SharedView& view, double speed) : view_(view), speed_(speed) {
  load(path);
  view_.setExtra([this] { return stateJson(); });
}

Replayer::~Replayer() { stop(); }

void Replayer::load(const std::string& path) {
  runtime::LogReader reader(path);
  if (!reader.good()) throw std::runtime_error("cannot read the log " + path);
  static const std::regex kAircraftChannel("^(REL_POSE|POSE_SUMMARY|AGENT_STATE|ODOM|CMD_VEL)_[0-9]{1,4}$");
  runtime::LogRecord r;
  while (reader.next(&r)) {
    ++stats_.records;
    if (events_.size() >= kMaxEvents) {
      stats_.truncated_at_limit = true;
      break;
    }
    Event e{r.timestamp_us, ChannelTime{}};
    bool ok = false, known = true;
    const uint8_t* d = r.data.data();
    const std::size_t n = r.data.size();
    if (r.channel == "TRUTH") {
      glint::truth_t m;
      TruthInput in;
      ok = lcmtypes::decodeChecked(d, n, &m) && !*toInput(m, &in);
      e.input = std::move(in);
    } else if (r.channel == "FORMATION") {
      glint::formation_t m;
      FormationInput in;
      ok = lcmtypes::decodeChecked(d, n, &m) && !*toInput(m, &in);
      e.input = std::move(in);
    } else if (startsWith(r.channel, "STATUS_") && r.channel.size() <= 128) {
      glint::status_t m;
      StatusInput in;
      ok = lcmtypes::decodeChecked(d, n, &m) && !*toInput(m, r.channel, &in);
      e.input = std::move(in);
    } else if (std::regex_match(r.channel, kAircraftChannel)) {
      if (startsWith(r.channel, "REL_POSE_")) {
        glint::relative_poses_t m;
        EstimatesInput in;
        ok = lcmtypes::decodeChecked(d, n, &m) && !*toInput(m, r.channel, &in);
        e.input = std::move(in);
      } else if (startsWith(r.channel, "POSE_SUMMARY_")) {
        glint::pose_summary_t m;
        SummaryInput in;
        ok = lcmtypes::decodeChecked(d, n, &m) && !*toInput(m, r.channel, &in.estimates);
        e.input = std::move(in);
      } else {
        ChannelTime in;
        ok = startsWith(r.channel, "AGENT_STATE_") ? channelTime<glint::agent_state_t>(r, &in)
             : startsWith(r.channel, "ODOM_")      ? channelTime<glint::odometry_t>(r, &in)
                                                   : channelTime<glint::velocity_cmd_t>(r, &in);
        e.input = std::move(in);
      }
    } else {
      known = false;
    }
    if (!known) {
      ++stats_.other_channels;
      continue;
    }
    if (!ok) {
      ++stats_.refused;
      continue;
    }
    if (events_.empty()) first_us_ = r.timestamp_us;
    // Log time should not run backwards; where it does, the event keeps the order of the file.
    e.log_us = std::max(r.timestamp_us, events_.empty() ? r.timestamp_us : events_.back().log_us);
    last_us_ = e.log_us;
    events_.push_back(std::move(e));
  }
  stats_.corrupt_records = reader.corruptRecords();
  stats_.events = static_cast<int64_t>(events_.size());
  if (events_.empty()) throw std::runtime_error("the log " + path + " holds no message glint-view shows");
  position_us_ = first_us_;
}

void Replayer::feedTo(int64_t log_us) {
  view_.update([&](SwarmView& model) {
    for (; next_ < events_.size() && events_[next_].log_us <= log_us; ++next_) {
      std::visit(
          [&](const auto& in) {
            using T = std::decay_t<decltype(in)>;
            if constexpr (std::is_same_v<T, TruthInput>) model.onTruth(in);
            else if constexpr (std::is_same_v<T, EstimatesInput>) model.onEstimates(in);
            else if constexpr (std::is_same_v<T, SummaryInput>) model.onSummary(in.estimates);
            else if constexpr (std::is_same_v<T, FormationInput>) model.onFormation(in);
            else if constexpr (std::is_same_v<T, StatusInput>) model.onStatus(in);
            else model.onMessage(in.channel, in.utime);
          },
          events_[next_].input);
    }
  });
  position_us_ = std::min(std::max(log_us, first_us_), last_us_);
}

void Replayer::seek(double position_s) {
  std::lock_guard<std::mutex> lock(mutex_);
  const int64_t target = first_us_ + static_cast<int64_t>(std::llround(position_s * 1e6));
  if (target < position_us_) {
    view_.update([](SwarmView& model) { model.reset(); });
    next_ = 0;
  }
  feedTo(target);
}

void Replayer::start() {
  stop_ = false;
  thread_ = std::thread([this] { loop(); });
}

void Replayer::stop() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

void Replayer::loop() {
  // Paced on the wall clock (the only place the view reads it): log time advances by the elapsed
  // wall time times the speed.
  auto last = std::chrono::steady_clock::now();
  while (!stop_) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    const auto now = std::chrono::steady_clock::now();
    const double dt_s = std::chrono::duration<double>(now - last).count();
    last = now;
    bool ended = false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!playing_) continue;
      const auto step_us = static_cast<int64_t>(dt_s * speed_ * 1e6);
      feedTo(position_us_ + step_us);
      ended = position_us_ >= last_us_;
      if (ended) playing_ = false;  // at the end: paused there, seek to play again
    }
    if (ended) view_.touch();  // outside mutex_: json() takes its own lock, then ours
  }
}

std::string Replayer::control(const std::map<std::string, std::string>& params, int* status) {
  double play = -1, speed = -1, seek_s = -1;
  for (const auto& [k, v] : params) {
    const bool ok = (k == "play" && parseNumber(v, 0, 1, &play) && (play == 0 || play == 1)) ||
                    (k == "speed" && parseNumber(v, 0.05, 100, &speed)) ||
                    (k == "seek" && parseNumber(v, 0, durationS(), &seek_s));
    if (!ok) {
      *status = 400;
      return nlohmann::json{{"error", "bad parameter " + k.substr(0, 32) +
                                          " (play=0|1, speed=0.05..100, seek=0.." + std::to_string(durationS()) + ")"}}
          .dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    }
  }
  if (seek_s >= 0) seek(seek_s);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (speed > 0) speed_ = speed;
    if (play >= 0) playing_ = play == 1;
  }
  view_.touch();
  *status = 200;
  return stateJson();
}

std::string Replayer::stateJson() {
  std::lock_guard<std::mutex> lock(mutex_);
  nlohmann::json j;
  j["mode"] = "replay";
  j["replay"] = {{"playing", playing_},
                 {"speed", speed_},
                 {"position_s", (position_us_ - first_us_) * 1e-6},
                 {"duration_s", durationS()},
                 {"events", stats_.events},
                 {"refused", stats_.refused},
                 {"corrupt_records", stats_.corrupt_records},
                 {"truncated_at_limit", stats_.truncated_at_limit}};
  return j.dump();
}

}  // namespace glint::view

#include "runtime/log_bus.hpp"

namespace glint::runtime {

LogBus::LogBus(LogBusOptions options) : options_(std::move(options)), url_("file://" + options_.input_path),
                                        reader_(options_.input_path) {
  if (!reader_.good()) throw BusError("cannot open the log " + options_.input_path);
  if (!options_.output_path.empty()) {
    writer_ = std::make_unique<LogWriter>(options_.output_path);
    if (!writer_->good()) throw BusError("cannot write the log " + options_.output_path);
  }
  if (!options_.drop_regex.empty()) drop_ = std::make_unique<std::regex>(options_.drop_regex);
}

LogBus::~LogBus() = default;

double LogBus::fractionRead() const {
  return reader_.sizeBytes() > 0 ? static_cast<double>(reader_.bytesRead()) / reader_.sizeBytes() : 1.0;
}

void LogBus::subscribeBytes(const std::string& channel_regex, RawHandler handler, int /*queue_capacity*/) {
  subscriptions_.push_back(Subscription{std::regex(channel_regex), std::move(handler)});
  routes_.clear();  // recomputed per channel on the next event
}

const std::vector<size_t>& LogBus::subscribersOf(const std::string& channel) {
  auto it = routes_.find(channel);
  if (it != routes_.end()) return it->second;
  std::vector<size_t> matching;
  for (size_t k = 0; k < subscriptions_.size(); ++k)
    if (std::regex_match(channel, subscriptions_[k].pattern)) matching.push_back(k);
  return routes_.emplace(channel, std::move(matching)).first->second;
}

bool LogBus::sendBytes(const std::string& channel, const void* data, uint32_t size, int /*link_id*/) {
  if (writer_) writer_->write(now_us_, channel, data, size);
  // Looped back only where someone on this bus listens (the route is cached per channel): a
  // replay publishes far more than its processes hear back.
  if (subscribersOf(channel).empty()) return true;
  const auto* bytes = static_cast<const uint8_t*>(data);
  loopback_.push_back(Published{channel, std::vector<uint8_t>(bytes, bytes + size)});
  return true;
}

void LogBus::addTimer(std::chrono::milliseconds period, std::function<void()> callback) {
  const int64_t period_us = std::max<int64_t>(1, period.count()) * 1000;
  timers_.push_back(Timer{period_us, -1, std::move(callback)});
}

void LogBus::fireTimers() {
  for (auto& timer : timers_) {
    if (timer.next_us < 0) timer.next_us = now_us_ + timer.period_us;
    if (now_us_ < timer.next_us) continue;
    timer.next_us += timer.period_us;
    if (timer.next_us <= now_us_) timer.next_us = now_us_ + timer.period_us;  // a gap: no burst
    timer.callback();
  }
}

void LogBus::dispatch(const std::string& channel, const std::vector<uint8_t>& data) {
  for (size_t k : subscribersOf(channel))
    subscriptions_[k].handler(data.data(), static_cast<uint32_t>(data.size()), channel);
}

int LogBus::spinOnce(int /*timeout_ms*/) {
  while (reader_.next(&record_)) {
    ++stats_.events_in;
    ++stats_.events_per_channel[record_.channel];
    stats_.bytes_per_channel[record_.channel] += static_cast<int64_t>(record_.data.size());
    stats_.corrupt_records = reader_.corruptRecords();
    if (drop_) {
      auto [it, fresh] = dropped_channels_.emplace(record_.channel, false);
      if (fresh) it->second = std::regex_match(record_.channel, *drop_);
      if (it->second) {
        ++stats_.dropped_inputs;
        continue;
      }
    }
    // Message time never runs backwards, even if the logger's clock did.
    now_us_ = std::max(now_us_, record_.timestamp_us);
    if (stats_.first_timestamp_us < 0) stats_.first_timestamp_us = record_.timestamp_us;
    stats_.last_timestamp_us = record_.timestamp_us;
    if (writer_) writer_->write(record_.timestamp_us, record_.channel, record_.data.data(),
                                static_cast<uint32_t>(record_.data.size()));
    fireTimers();
    dispatch(record_.channel, record_.data);
    while (!loopback_.empty()) {
      const Published p = std::move(loopback_.front());
      loopback_.pop_front();
      delivering_own_ = true;
      dispatch(p.channel, p.data);
      delivering_own_ = false;
    }
    return 1;
  }
  stats_.corrupt_records = reader_.corruptRecords();
  stats_.truncated_tail_bytes = reader_.truncatedTailBytes();
  if (writer_) writer_->flush();  // the end of the input: the output is complete on disk
  return -1;
}

int LogBus::run(const std::atomic<bool>* stop_flag) {
  while (!stopRequested() && (stop_flag == nullptr || !*stop_flag)) {
    if (spinOnce(0) < 0) return 1;
  }
  return 0;
}

}  // namespace glint::runtime

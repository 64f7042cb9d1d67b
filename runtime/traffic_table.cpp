#include "runtime/traffic_table.hpp"

#include <algorithm>
#include <tuple>
#include <vector>

#include <glint/encoded_checks.hpp>

#include "runtime/bus_placement.hpp"

namespace glint::runtime {

namespace {
struct Row {
  std::string channel;
  BusPlace place;
  int64_t bytes;
};

// Rows with equal (name, place) merged, in name order.
std::vector<Row> merged(std::vector<Row> rows) {
  std::sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) {
    return std::tie(a.channel, a.place) < std::tie(b.channel, b.place);
  });
  std::vector<Row> out;
  for (Row& r : rows) {
    if (!out.empty() && out.back().channel == r.channel && out.back().place == r.place) out.back().bytes += r.bytes;
    else out.push_back(std::move(r));
  }
  return out;
}
}  // namespace

void TrafficTable::fill(const std::map<std::string, ChannelTraffic>& sent, int64_t now_us, bool final,
                        status_t* msg) {
  msg->traffic_period_s = 0;
  msg->num_channels = 0;
  msg->channel.clear();
  msg->channel_bus.clear();
  msg->channel_bytes.clear();
  if (++beats_ % kEveryBeats != 0 && !final) return;

  std::vector<Row> rows;
  for (const auto& [channel, t] : sent) {
    int64_t& before = bytes_at_last_table_[channel];
    if (t.bytes > before) rows.push_back({channel, t.place, t.bytes - before});
    before = t.bytes;
  }
  const std::size_t cap = static_cast<std::size_t>(lcmtypes::limits::status_t_num_channels);
  if (rows.size() > cap) {
    for (Row& r : rows)
      if (channelBase(r.channel) != r.channel) r.channel = channelBase(r.channel) + "_*";
    rows = merged(std::move(rows));
  }
  if (rows.size() > cap) {  // the largest cap - 1 as they are, the rest as "*" (on the swarm bus's row)
    std::sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) { return a.bytes > b.bytes; });
    Row rest{"*", BusPlace::kSwarm, 0};
    for (std::size_t k = cap - 1; k < rows.size(); ++k) rest.bytes += rows[k].bytes;
    rows.resize(cap - 1);
    rows.push_back(rest);
    rows = merged(std::move(rows));
  }
  const double period_s = (now_us - last_table_us_) * 1e-6;
  last_table_us_ = now_us;
  msg->traffic_period_s = static_cast<float>(std::clamp(period_s, 0.0, 3600.0));
  for (const Row& r : rows) {
    msg->channel.push_back(r.channel.substr(0, static_cast<std::size_t>(lcmtypes::limits::status_t_channel) - 1));
    msg->channel_bus.push_back(static_cast<int8_t>(r.place));
    msg->channel_bytes.push_back(static_cast<int32_t>(std::min<int64_t>(r.bytes, INT32_MAX)));
  }
  msg->num_channels = static_cast<int32_t>(rows.size());
}

}  // namespace glint::runtime

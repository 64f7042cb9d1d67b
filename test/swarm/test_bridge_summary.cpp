// summary.json's mavlink_bridges from the bridges' heartbeats: the detail's key=value pairs, the
// setpoint rate once streaming (start and stop left out), totals over bridges; and uwb_radios.
#include <gtest/gtest.h>

#include "swarm/bridge_summary.hpp"
#include "swarm/radio_summary.hpp"

namespace {

glint::status_t beat(double uptime_s, const std::string& detail, int8_t state = glint::status_t::STATE_RUNNING) {
  glint::status_t s{};
  s.uptime_s = uptime_s;
  s.state = state;
  s.detail = detail;
  return s;
}

}  // namespace

TEST(BridgeSummary, DetailPairs) {
  const auto p = glint::swarm::detailPairs("state=offboard mode=AUTO.LOITER crc_errors=3 | autopilot lost: no HEARTBEAT");
  EXPECT_EQ(p.at("state"), "offboard");
  EXPECT_EQ(p.at("mode"), "AUTO.LOITER");
  EXPECT_EQ(p.at("crc_errors"), "3");
  EXPECT_EQ(p.count("lost:"), 0u);
}

TEST(BridgeSummary, RatesOnceStreamingAndTotals) {
  glint::swarm::BridgeSummary s;
  s.add("STATUS_MAVLINK_0", beat(1.0, "state=waiting setpoint_hz=0.0 crc_errors=0"));
  s.add("STATUS_MAVLINK_0", beat(2.0, "state=streaming setpoint_hz=12.0 crc_errors=0"));  // the start
  s.add("STATUS_MAVLINK_0", beat(3.0, "state=offboard setpoint_hz=20.1 crc_errors=0"));
  s.add("STATUS_MAVLINK_0", beat(4.0, "state=offboard setpoint_hz=19.8 crc_errors=1"));
  s.add("STATUS_MAVLINK_0", beat(5.0, "state=offboard setpoint_hz=3.0 crc_errors=1", glint::status_t::STATE_STOPPING));
  s.add("STATUS_MAVLINK_1", beat(3.0, "state=lost setpoint_hz=20.0 crc_errors=2 | autopilot lost"));
  s.add("STATUS_MAVLINK_1", beat(4.0, "state=offboard setpoint_hz=20.4 crc_errors=2"));
  const auto j = s.json();
  EXPECT_EQ(j["count"], 2);
  EXPECT_EQ(j["crc_errors"], 3);
  EXPECT_DOUBLE_EQ(j["setpoint_hz_min"].get<double>(), 19.8);
  EXPECT_DOUBLE_EQ(j["bridges"]["STATUS_MAVLINK_0"]["setpoint_hz_median"].get<double>(), 20.1);
  EXPECT_EQ(j["bridges"]["STATUS_MAVLINK_1"]["setpoint_hz_samples"], 1);
  EXPECT_EQ(j["bridges"]["STATUS_MAVLINK_1"]["states"]["lost"], 1);
}

// summary.json's uwb_radios: the simulator's module counts against each driver's UWB_RANGE.
namespace {
glint::uwb_range_t rangeFrom(int sender) {
  glint::uwb_range_t r{};
  r.sender_id = sender;
  return r;
}
}  // namespace

TEST(RadioSummary, ModuleFramesAgainstRangesInTheLog) {
  glint::swarm::RadioSummary s;
  s.addStatus("STATUS_SIM_ALL", beat(5.0, "uwb0=frames:3,written:3,dropped:0 uwb1=frames:2,written:2,dropped:1 ap0=mode:3"));
  s.addStatus("STATUS_UWB_0", beat(5.0, "radio=ok frames=3 ranges=3 checksum_failures=0 resyncs=1"));
  s.addStatus("STATUS_UWB_1", beat(5.0, "radio=ok frames=2 ranges=1 checksum_failures=4"));
  s.addStatus("STATUS_UWB_x1", beat(5.0, "checksum_failures=100"));  // not an aircraft: ignored
  for (int k = 0; k < 3; ++k) s.addRange(rangeFrom(0));
  s.addRange(rangeFrom(1));
  s.addRange(rangeFrom(-1));  // the simulator's own: no driver's
  auto j = s.json();
  EXPECT_EQ(j["count"], 2);
  EXPECT_EQ(j["checksum_failures"], 4);
  EXPECT_EQ(j["module_frames"], 5);
  EXPECT_EQ(j["exchanges"], 2);
  EXPECT_EQ(j["ranges_published"], 4);
  EXPECT_EQ(j["ranges_in_log"], 4);
  EXPECT_EQ(j["lost"], 1);  // radio 1 wrote 2 frames, its driver published 1
  EXPECT_EQ(j["not_recorded"], 0);
  EXPECT_FALSE(j["every_range_reached"].get<bool>());
  EXPECT_EQ(j["radios"]["1"]["module_dropped"], 1);
  EXPECT_EQ(j["radios"]["0"]["resyncs"], 1);
  s.addStatus("STATUS_UWB_1", beat(6.0, "radio=ok frames=2 ranges=2 checksum_failures=4"));
  j = s.json();
  EXPECT_EQ(j["lost"], 0);
  EXPECT_TRUE(j["every_range_reached"].get<bool>());
  EXPECT_EQ(j["not_recorded"], 1);  // the driver published 2, the log holds 1
}

TEST(RadioSummary, RealRadiosHaveNothingToCompareWith) {
  glint::swarm::RadioSummary s;
  s.addStatus("STATUS_UWB_0", beat(5.0, "radio=ok frames=10 ranges=10 checksum_failures=0"));
  s.addRange(rangeFrom(0));
  const auto j = s.json();
  EXPECT_EQ(j["count"], 1);
  EXPECT_FALSE(j["every_range_reached"].get<bool>());
  EXPECT_EQ(j["module_frames"], 0);
}

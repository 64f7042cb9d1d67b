// swarm/log_scan.cpp: channelId (prefix + 1..6 digits, nothing else) and scanLog on a log written
// here -- the AGENT_STATE_<i> ids, the BLOBS_<i> events, every event counted, the leader of the
// first FORMATION that decodes (a damaged one before it skipped); a missing file is false.
#include <gtest/gtest.h>

#include <glint/formation_t.hpp>

#include <unistd.h>

#include <cstdio>
#include <string>
#include <vector>

#include "runtime/log_file.hpp"
#include "swarm/log_scan.hpp"

using glint::swarm::channelId;
using glint::swarm::LogScan;
using glint::swarm::scanLog;

namespace {
std::vector<uint8_t> formation(int leader) {
  glint::formation_t f{};
  f.utime = 1;
  f.sender_id = leader;
  f.leader_id = leader;
  f.num_agents = 1;
  f.agent_id = {leader};
  f.offset_m = {{0, 0, 0}};
  std::vector<uint8_t> b(f.getEncodedSize());
  f.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}
}  // namespace

TEST(LogScan, ChannelId) {
  EXPECT_EQ(channelId("AGENT_STATE_12", "AGENT_STATE_"), 12);
  EXPECT_EQ(channelId("AGENT_STATE_0", "AGENT_STATE_"), 0);
  EXPECT_EQ(channelId("AGENT_STATE_007", "AGENT_STATE_"), 7);
  EXPECT_EQ(channelId("AGENT_STATE_999999", "AGENT_STATE_"), 999999);
  EXPECT_FALSE(channelId("AGENT_STATE_1000000", "AGENT_STATE_"));  // 7 digits
  EXPECT_FALSE(channelId("AGENT_STATE_", "AGENT_STATE_"));
  EXPECT_FALSE(channelId("AGENT_STATE", "AGENT_STATE_"));
  EXPECT_FALSE(channelId("AGENT_STATE_1a", "AGENT_STATE_"));
  EXPECT_FALSE(channelId("AGENT_STATE_-1", "AGENT_STATE_"));
  EXPECT_FALSE(channelId("XAGENT_STATE_1", "AGENT_STATE_"));
  EXPECT_FALSE(channelId("agent_state_1", "AGENT_STATE_"));
  EXPECT_EQ(channelId("BLOBS_3", "BLOBS_"), 3);
}

TEST(LogScan, MissingFileIsFalse) {
  LogScan scan;
  EXPECT_FALSE(scanLog("/nonexistent/dir/run.lcm", &scan));
  EXPECT_EQ(scan.events, 0);
}

TEST(LogScan, IdsEventsAndTheFirstDecodableFormation) {
  const std::string path = ::testing::TempDir() + "log_scan_" + std::to_string(::getpid()) + ".lcm";
  {
    glint::runtime::LogWriter w(path);
    ASSERT_TRUE(w.good());
    const uint8_t junk[4] = {1, 2, 3, 4};
    w.write(1, "AGENT_STATE_3", junk, 4);  // the scan reads channels, not payloads
    w.write(2, "AGENT_STATE_1", junk, 4);
    w.write(3, "AGENT_STATE_3", junk, 4);
    w.write(4, "AGENT_STATE_x", junk, 4);
    w.write(5, "BLOBS_1", junk, 4);
    w.write(6, "BLOBS_2", junk, 4);
    w.write(7, "BLOBS_", junk, 4);         // no id: not a blob channel
    w.write(8, "FORMATION", junk, 4);      // does not decode: skipped
    const auto f5 = formation(5), f2 = formation(2);
    w.write(9, "FORMATION", f5.data(), static_cast<uint32_t>(f5.size()));
    w.write(10, "FORMATION", f2.data(), static_cast<uint32_t>(f2.size()));  // not the first
    w.write(11, "TRUTH", junk, 4);
    ASSERT_TRUE(w.sync());
  }
  LogScan scan;
  ASSERT_TRUE(scanLog(path, &scan));
  EXPECT_EQ(scan.events, 11);
  EXPECT_EQ(scan.blob_events, 2);
  EXPECT_EQ(scan.agent_ids, (std::set<int>{1, 3}));
  ASSERT_TRUE(scan.formation_leader_id.has_value());
  EXPECT_EQ(*scan.formation_leader_id, 5);
  std::remove(path.c_str());
}

TEST(LogScan, EmptyLog) {
  const std::string path = ::testing::TempDir() + "log_scan_empty_" + std::to_string(::getpid()) + ".lcm";
  { glint::runtime::LogWriter w(path); ASSERT_TRUE(w.good()); }
  LogScan scan;
  ASSERT_TRUE(scanLog(path, &scan));
  EXPECT_EQ(scan.events, 0);
  EXPECT_TRUE(scan.agent_ids.empty());
  EXPECT_FALSE(scan.formation_leader_id.has_value());
  std::remove(path.c_str());
}

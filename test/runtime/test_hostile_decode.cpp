// The crafted messages that crashed or bloated glint's processes, through both backends of the
// bus: a FORMATION and a TRUTH whose count is 2^29 (LCM 1.3.1's int length check wraps, the
// decoder resized its vector and crashed), and an AGENT_STATE with 2*10^7 ranges (hundreds of
// MB per message), each 112 bytes. Over memq:// and from a log they must be counted as decode
// errors on their channel, cost no memory, and leave the next good message handled.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <glint/agent_state_t.hpp>
#include <glint/formation_t.hpp>
#include <glint/truth_t.hpp>

#include <cstdio>
#include <string>
#include <vector>

#include "runtime/bus.hpp"
#include "runtime/log_bus.hpp"
#include "runtime/log_file.hpp"

using glint::runtime::Bus;
using glint::runtime::LcmBus;
using glint::runtime::LogBus;
using glint::runtime::LogBusOptions;

namespace {

long maxRssKb() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return ru.ru_maxrss;
}

struct Crafted {
  std::vector<uint8_t> bytes;
  void i64(int64_t v) {
    for (int k = 7; k >= 0; --k) bytes.push_back(static_cast<uint8_t>(static_cast<uint64_t>(v) >> (8 * k)));
  }
  void i32(int32_t v) {
    for (int k = 3; k >= 0; --k) bytes.push_back(static_cast<uint8_t>(static_cast<uint32_t>(v) >> (8 * k)));
  }
  Crafted& padTo(std::size_t n) {
    bytes.resize(n, 0);
    return *this;
  }
};

// 112 bytes each, as sent by the attacker.
std::vector<uint8_t> hostileFormation() {
  Crafted c;
  c.i64(glint::formation_t::getHash());
  c.i64(5'000'000);
  c.i32(-1);
  c.i32(0);
  c.i32(1 << 29);
  return c.padTo(112).bytes;
}
std::vector<uint8_t> hostileTruth() {
  Crafted c;
  c.i64(glint::truth_t::getHash());
  c.i64(5'000'000);
  c.i32(-1);
  c.i32(1 << 29);
  return c.padTo(112).bytes;
}
std::vector<uint8_t> hostileAgentState() {
  Crafted c;
  c.i64(glint::agent_state_t::getHash());
  c.i64(5'000'000);
  c.i32(2);
  c.padTo(8 + 8 + 4 + 6 * 4);  // fingerprint, utime, sender, six floats
  c.i32(20'000'000);
  return c.padTo(112).bytes;
}

glint::formation_t goodFormation() {
  glint::formation_t f{};
  f.utime = 6'000'000;
  f.leader_id = 0;
  f.num_agents = 2;
  f.agent_id = {0, 1};
  f.offset_m = {{0, 0, 0}, {2, 0, 0}};
  return f;
}
glint::truth_t goodTruth() {
  glint::truth_t t{};
  t.utime = 6'000'000;
  t.num_agents = 1;
  t.agent_id = {0};
  t.position_m = {{1, 2, 3}};
  t.vel_mps = {{0, 0, 0}};
  t.yaw_rad = {0.5};
  t.frame_yaw_rad = {0.0};
  return t;
}
glint::agent_state_t goodAgentState() {
  glint::agent_state_t a{};
  a.utime = 6'000'000;
  a.sender_id = 2;
  a.num_ranges = 1;
  a.ranges.resize(1);
  a.ranges[0].range_mm = 3500;
  return a;
}

struct Received {
  int formations = 0, truths = 0, states = 0;
  double last_offset = 0, last_position = 0, last_range = 0;
};

void subscribeAll(Bus& bus, Received& got) {
  bus.subscribe<glint::formation_t>("FORMATION", [&](const glint::formation_t& f, const std::string&) {
    ++got.formations;
    got.last_offset = f.offset_m.at(1).at(0);
  }, 100);
  bus.subscribe<glint::truth_t>("TRUTH", [&](const glint::truth_t& t, const std::string&) {
    ++got.truths;
    got.last_position = t.position_m.at(0).at(2);
  }, 100);
  bus.subscribe<glint::agent_state_t>("AGENT_STATE_2", [&](const glint::agent_state_t& a, const std::string&) {
    ++got.states;
    got.last_range = a.ranges.at(0).range_mm * 1e-3;
  }, 100);
}

void expectOnlyTheGoodOnes(const Bus& bus, const Received& got, int rounds) {
  EXPECT_EQ(got.formations, rounds);
  EXPECT_EQ(got.truths, rounds);
  EXPECT_EQ(got.states, rounds);
  EXPECT_DOUBLE_EQ(got.last_offset, 2.0);
  EXPECT_DOUBLE_EQ(got.last_position, 3.0);
  EXPECT_DOUBLE_EQ(got.last_range, 3.5);
  EXPECT_EQ(bus.counters().decode_errors, 3 * rounds);
  EXPECT_EQ(bus.counters().received, 3 * rounds);
  const auto& per_channel = bus.decodeErrorsPerChannel();
  ASSERT_EQ(per_channel.size(), 3u);
  EXPECT_EQ(per_channel.at("FORMATION"), rounds);
  EXPECT_EQ(per_channel.at("TRUTH"), rounds);
  EXPECT_EQ(per_channel.at("AGENT_STATE_2"), rounds);
}

constexpr int kRounds = 20;

TEST(HostileDecode, InflatedCountsOverMemqAreDecodeErrorsAndCostNoMemory) {
  ASSERT_EQ(hostileFormation().size(), 112u);
  ASSERT_EQ(hostileAgentState().size(), 112u);
  LcmBus bus("memq://");
  Received got;
  subscribeAll(bus, got);
  const long rss_before = maxRssKb();
  for (int k = 0; k < kRounds; ++k) {
    const auto f = hostileFormation(), t = hostileTruth(), a = hostileAgentState();
    bus.publishBytes("FORMATION", f.data(), static_cast<uint32_t>(f.size()));
    bus.publishBytes("TRUTH", t.data(), static_cast<uint32_t>(t.size()));
    bus.publishBytes("AGENT_STATE_2", a.data(), static_cast<uint32_t>(a.size()));
    bus.publish("FORMATION", goodFormation());
    bus.publish("TRUTH", goodTruth());
    bus.publish("AGENT_STATE_2", goodAgentState());
    for (int step = 0; step < 100 && bus.spinOnce(0) > 0; ++step) {
    }
  }
  const long grown_kb = maxRssKb() - rss_before;
  expectOnlyTheGoodOnes(bus, got, kRounds);
  EXPECT_LT(grown_kb, 50 * 1024) << "peak RSS grew by " << grown_kb << " kB";
}

TEST(HostileDecode, InflatedCountsInALogAreDecodeErrorsAndCostNoMemory) {
  const std::string path = ::testing::TempDir() + "hostile_decode_" + std::to_string(getpid()) + ".lcmlog";
  {
    glint::runtime::LogWriter w(path);
    ASSERT_TRUE(w.good());
    auto put = [&](int64_t t, const char* channel, const std::vector<uint8_t>& b) {
      w.write(t, channel, b.data(), static_cast<uint32_t>(b.size()));
    };
    auto encode = [](const auto& msg) {
      std::vector<uint8_t> b(static_cast<std::size_t>(msg.getEncodedSize()));
      msg.encode(b.data(), 0, static_cast<int>(b.size()));
      return b;
    };
    for (int k = 0; k < kRounds; ++k) {
      const int64_t t = 1'000'000 + 100'000 * k;
      put(t, "FORMATION", hostileFormation());
      put(t, "TRUTH", hostileTruth());
      put(t, "AGENT_STATE_2", hostileAgentState());
      put(t + 1, "FORMATION", encode(goodFormation()));
      put(t + 1, "TRUTH", encode(goodTruth()));
      put(t + 1, "AGENT_STATE_2", encode(goodAgentState()));
    }
    w.flush();
  }
  LogBus bus(LogBusOptions{path, "", ""});
  Received got;
  subscribeAll(bus, got);
  const long rss_before = maxRssKb();
  EXPECT_EQ(bus.run(), 1);
  const long grown_kb = maxRssKb() - rss_before;
  expectOnlyTheGoodOnes(bus, got, kRounds);
  EXPECT_EQ(bus.stats().corrupt_records, 0);  // intact records holding malformed messages
  EXPECT_EQ(bus.stats().events_in, 6 * kRounds);
  EXPECT_LT(grown_kb, 50 * 1024) << "peak RSS grew by " << grown_kb << " kB";
  std::remove(path.c_str());
}

}  // namespace

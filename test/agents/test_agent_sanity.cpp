// AgentProcess against poisoned input (memq:// bus): one message with a wild time or an absurd
// value is refused and counted, and the agent goes on broadcasting what the honest ones say.
#include <gtest/gtest.h>

#include <glint/agent_state_t.hpp>
#include <glint/uwb_range_t.hpp>

#include <cstdint>
#include <limits>

#include "agent_test_images.hpp"
#include "agents/agent_process.hpp"

using glint::testing::drain;
using glint::testing::odometry;
using glint::testing::range;

namespace {

struct Agent {
  glint::runtime::LcmBus bus{"memq://"};
  std::unique_ptr<glint::agents::AgentProcess> agent;
  std::vector<glint::agent_state_t> states;
  Agent() {
    glint::agents::AgentSettings s;
    s.id = 0;
    agent = std::make_unique<glint::agents::AgentProcess>(bus, s);
    bus.subscribe<glint::agent_state_t>(
        "AGENT_STATE_0", [this](const glint::agent_state_t& m, const std::string&) { states.push_back(m); }, 1000);
  }
  // 50 Hz odometry and a range every 40 ms over [from, to) µs.
  void fly(int64_t from, int64_t to, bool ranges = true) {
    for (int64_t u = from; u < to; u += 20000) {
      if (ranges && u % 40000 == 0) bus.publish("UWB_RANGE", range(u + 5, 0, 1, 4.0));
      bus.publish("ODOM_0", odometry(u, 0));
      drain(bus);
    }
  }
  int rangesAfter(int64_t utime) const {
    int n = 0;
    for (const auto& s : states)
      if (s.utime > utime) n += s.num_ranges;
    return n;
  }
};

}  // namespace

// One ODOM_0 at INT64_MAX once made the agent spin at 100 % and stop publishing.
TEST(AgentSanity, OdometryAtInt64MaxIsRefusedAndBroadcastsGoOn) {
  Agent a;
  a.fly(0, 1000000);
  const auto before = a.states.size();
  a.bus.publish("ODOM_0", odometry(std::numeric_limits<int64_t>::max(), 0));
  drain(a.bus);
  a.fly(1000000, 2000000);
  EXPECT_EQ(a.bus.counters().rejected, 1);
  EXPECT_EQ(a.states.size() - before, 10u);  // 1 s more of broadcasts at 10 Hz
  EXPECT_EQ(a.states.back().utime, 1900000);
}

// Within bounds but 1000 s ahead: refused by the time gate, never the reference.
TEST(AgentSanity, FarFutureOdometryIsRefusedAndNeverTheReference) {
  Agent a;
  a.fly(0, 1000000);
  a.bus.publish("ODOM_0", odometry(1000000000, 0));
  drain(a.bus);
  a.fly(1000000, 2000000);
  EXPECT_EQ(a.bus.counters().rejected, 1);
  EXPECT_EQ(a.states.back().utime, 1900000);
  EXPECT_EQ(a.agent->timeGate().rejected(), 1);
}

// One far-future UWB_RANGE once made every later AGENT_STATE carry no ranges.
TEST(AgentSanity, FarFutureRangeDoesNotStopTheRanges) {
  Agent a;
  a.fly(0, 1000000);
  a.bus.publish("UWB_RANGE", range(int64_t{4'000'000'000'000'000}, 0, 1, 4.0));  // year 2096
  drain(a.bus);
  a.fly(1000000, 2000000);
  EXPECT_EQ(a.bus.counters().rejected, 1);
  Agent clean;
  clean.fly(0, 2000000);
  EXPECT_EQ(a.rangesAfter(1000000), clean.rangesAfter(1000000));  // every honest range
  EXPECT_EQ(a.rangesAfter(1000000), 22);
}

// 1e20 m/s is finite but not a multirotor's: refused, the broadcast velocity stays the honest 0.5.
TEST(AgentSanity, AbsurdVelocityIsRefused) {
  Agent a;
  a.fly(0, 500000);
  auto bad = odometry(500000, 0);
  bad.vel_mps[0] = 1e20;
  a.bus.publish("ODOM_0", bad);
  drain(a.bus);
  a.fly(520000, 1500000);
  EXPECT_EQ(a.bus.counters().rejected, 1);
  for (const auto& s : a.states) EXPECT_NEAR(s.vel_mps[0], 0.5, 1e-12);
}

// A restarted source (its time back at 0) is taken again after 5 consistent messages.
TEST(AgentSanity, RestartedSourceIsReacceptedAfterFiveMessages) {
  Agent a;
  a.fly(50'000'000, 51'000'000);
  const auto before = a.states.size();
  a.fly(0, 2000000);
  // Odometry: 4 refused (the 5th re-bases); ranges: 4 refused likewise.
  EXPECT_EQ(a.bus.counters().rejected, 8);
  ASSERT_GT(a.states.size(), before);
  EXPECT_EQ(a.states.back().utime, 1900000);
  int ranges = 0;  // carried by the broadcasts of the second second after the restart
  for (auto k = before; k < a.states.size(); ++k)
    if (a.states[k].utime > 1000000) ranges += a.states[k].num_ranges;
  EXPECT_EQ(ranges, 22);  // as many as a clean run's second second
}

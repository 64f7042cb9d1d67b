// Per-host launch helpers: the aircraft list and the TTL refuse what is not a plain answer, the
// route lookup names the interface multicast leaves by, and a host without the simulator follows
// the simulator's message time to the scenario's end, refusing lone far-off times.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "swarm/host_launch.hpp"

using glint::swarm::parseAircraftList;
using glint::swarm::SimulatorWatch;
using glint::swarm::udpmTtl;
using glint::swarm::withTtl;
using namespace std::chrono_literals;

namespace {
std::string refusal(const std::string& text, int n) {
  try {
    parseAircraftList(text, n);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(AircraftList, ParsesIdsOfTheScenario) {
  EXPECT_EQ(parseAircraftList("0,1", 5), (std::set<int>{0, 1}));
  EXPECT_EQ(parseAircraftList("4,2,3", 5), (std::set<int>{2, 3, 4}));
  EXPECT_EQ(parseAircraftList("0", 1), (std::set<int>{0}));
}

TEST(AircraftList, RefusesAnythingElseWithTheReason) {
  EXPECT_EQ(refusal("5", 5), "5 is not an aircraft of this scenario (0..4)");
  EXPECT_EQ(refusal("1,1", 5), "1 is listed twice");
  EXPECT_EQ(refusal("-1", 5), "'-1' is not an aircraft id (expected ids such as 0,1)");
  EXPECT_EQ(refusal("0,,1", 5), "'' is not an aircraft id (expected ids such as 0,1)");
  EXPECT_EQ(refusal("0,", 5), "'' is not an aircraft id (expected ids such as 0,1)");
  EXPECT_EQ(refusal("", 5), "an empty list (give ids such as 0,1)");
  for (const char* bad : {" 1", "1 ", "0x1", "1.0", "+1", "99999999999999999999", "nan", "1;2"})
    EXPECT_NE(refusal(bad, 64), "") << bad;
}

TEST(Ttl, SetOrReplacedInUdpmUrlsOnly) {
  const std::string def = "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304";
  EXPECT_EQ(withTtl(def, 1), "udpm://239.255.76.67:7667?ttl=1&recv_buf_size=4194304");
  EXPECT_EQ(withTtl("udpm://239.255.76.67:7667?recv_buf_size=4194304&ttl=0", 1),
            "udpm://239.255.76.67:7667?recv_buf_size=4194304&ttl=1");
  EXPECT_EQ(withTtl("udpm://239.255.76.67:7667", 1), "udpm://239.255.76.67:7667?ttl=1");
  EXPECT_EQ(withTtl("udpm://239.255.76.67:7667?recv_buf_size=4194304", 1),
            "udpm://239.255.76.67:7667?recv_buf_size=4194304&ttl=1");
  EXPECT_EQ(udpmTtl(def), 0);
  EXPECT_EQ(udpmTtl(withTtl(def, 1)), 1);
  EXPECT_EQ(udpmTtl("udpm://239.255.76.67:7667"), 0);  // LCM's default
  EXPECT_THROW(withTtl("memq://", 1), std::invalid_argument);
  EXPECT_THROW(withTtl("file:///tmp/x.lcmlog", 1), std::invalid_argument);
  EXPECT_THROW(withTtl(def, 256), std::invalid_argument);
  EXPECT_THROW(udpmTtl("udpm://239.255.76.67:7667?ttl=-1"), std::invalid_argument);
  EXPECT_THROW(udpmTtl("udpm://239.255.76.67:7667?ttl=1e9"), std::invalid_argument);
  EXPECT_THROW(udpmTtl("udpm://239.255.76.67:7667?ttl="), std::invalid_argument);
}

TEST(MulticastRoute, TheMostSpecificRouteNamesTheInterface) {
  const std::string path = ::testing::TempDir() + "/glint_route_" + std::to_string(getpid());
  // Iface Destination Gateway Flags RefCnt Use Metric Mask ... (addresses little-endian hex)
  std::ofstream(path) << "Iface\tDestination\tGateway \tFlags\tRefCnt\tUse\tMetric\tMask\t\tMTU\tWindow\tIRTT\n"
                      << "eth0\t00000000\t0100000A\t0003\t0\t0\t0\t00000000\t0\t0\t0\n"  // default via eth0
                      << "lan0\t000000E0\t00000000\t0001\t0\t0\t0\t000000F0\t0\t0\t0\n"  // 224.0.0.0/4
                      << "down0\t004CFFEF\t00000000\t0000\t0\t0\t0\t00FFFFFF\t0\t0\t0\n" // not up
                      << "junk line\n";
  EXPECT_EQ(glint::swarm::multicastRouteInterface(path), "lan0");
  std::ofstream(path) << "Iface\tDestination\tGateway \tFlags\tRefCnt\tUse\tMetric\tMask\n"
                      << "eth0\t00000000\t0100000A\t0003\t0\t0\t0\t00000000\n";
  EXPECT_EQ(glint::swarm::multicastRouteInterface(path), "eth0");
  std::ofstream(path) << "Iface\tDestination\tGateway \tFlags\tRefCnt\tUse\tMetric\tMask\n"
                      << "eth0\tZZZZ\t0100000A\t0003\t0\t0\t0\t00000000\n";
  EXPECT_EQ(glint::swarm::multicastRouteInterface(path), "");
  EXPECT_EQ(glint::swarm::multicastRouteInterface(path + ".missing"), "");
  std::filesystem::remove(path);
}

TEST(SimulatorWatch, FollowsTheSimulatorToTheScenariosEnd) {
  const auto t0 = SimulatorWatch::Clock::time_point{};
  SimulatorWatch w(10.0, 30.0, 5.0, t0);
  EXPECT_EQ(w.poll(t0 + 29s), SimulatorWatch::State::kWaiting);
  // 50 Hz TRUTH at speed 1 from t = 0 to 10 s.
  for (int k = 0; k <= 500; ++k) {
    const auto now = t0 + 29s + std::chrono::milliseconds(20 * k);
    w.onTime("TRUTH", int64_t{20000} * k, now);
    if (k < 495) {
      ASSERT_EQ(w.poll(now), SimulatorWatch::State::kRunning) << k;
    }
  }
  EXPECT_EQ(w.poll(t0 + 40s), SimulatorWatch::State::kFinished);
  EXPECT_EQ(w.utime(), 9'900'000);  // the end: the last 0.1 s is not waited for
  EXPECT_EQ(w.refused(), 0);
}

TEST(SimulatorWatch, RefusesFarOffTimesAndLoneEnds) {
  const auto t0 = SimulatorWatch::Clock::time_point{};
  SimulatorWatch w(10.0, 30.0, 5.0, t0);
  w.onTime("TRUTH", INT64_MAX, t0 + 1s);  // beyond the scenario: never accepted
  w.onTime("TRUTH", -5, t0 + 1s);
  EXPECT_EQ(w.poll(t0 + 1s), SimulatorWatch::State::kWaiting);
  // A lone first message at the scenario's end does not end the run ...
  w.onTime("ODOM_3", 9'950'000, t0 + 1s);
  EXPECT_EQ(w.poll(t0 + 1s), SimulatorWatch::State::kRunning);
  // ... and, once TRUTH runs at t = 1 s, one TRUTH 8 s ahead is refused.
  for (int k = 0; k < 50; ++k) w.onTime("TRUTH", 1'000'000 + 20000 * k, t0 + 2s);
  w.onTime("TRUTH", 9'990'000, t0 + 2s);
  EXPECT_EQ(w.poll(t0 + 2s), SimulatorWatch::State::kRunning);
  EXPECT_EQ(w.refused(), 3);
}

TEST(SimulatorWatch, GivesUpOnASimulatorNeverHeardOrFallenSilent) {
  const auto t0 = SimulatorWatch::Clock::time_point{};
  SimulatorWatch never(10.0, 30.0, 5.0, t0);
  EXPECT_EQ(never.poll(t0 + 31s), SimulatorWatch::State::kNeverHeard);
  EXPECT_EQ(never.describe(), "no simulator heard (TRUTH or this host's ODOM) in 30 s");
  SimulatorWatch silent(10.0, 30.0, 5.0, t0);
  silent.onTime("TRUTH", 2'000'000, t0 + 1s);
  EXPECT_EQ(silent.poll(t0 + 5s), SimulatorWatch::State::kRunning);
  EXPECT_EQ(silent.poll(t0 + 7s), SimulatorWatch::State::kSilent);
  EXPECT_EQ(silent.describe(), "the simulator fell silent at t = 2.0 s (nothing for 5 s)");
  silent.onTime("TRUTH", 2'020'000, t0 + 8s);  // too late: the run was given up
  EXPECT_EQ(silent.poll(t0 + 8s), SimulatorWatch::State::kSilent);
}

// runtime/lcm_url.cpp: the TTL and the port of a udpm:// URL read and rewritten, the buses beside
// a swarm bus (simulator port + 1, onboard port + 2 + i at ttl=0, link port + 1026 + i at the
// swarm's TTL, telemetry + 2050 and command + 2051), the same URLs from scripts/spy --bus, and
// the refusals (not udpm://, ttl outside 0..255, port outside 1..65535).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <utility>

#include "runtime/lcm_url.hpp"

using namespace glint::runtime;

TEST(LcmUrl, TtlAbsentIsZeroAndPresentIsRead) {
  EXPECT_EQ(udpmTtl("udpm://239.255.76.67:7667"), 0);
  EXPECT_EQ(udpmTtl("udpm://239.255.76.67:7667?ttl=1"), 1);
  EXPECT_EQ(udpmTtl("udpm://239.255.76.67:7667?recv_buf_size=2097152&ttl=255"), 255);
  EXPECT_EQ(udpmTtl("udpm://239.255.76.67?ttl=0"), 0);
}

TEST(LcmUrl, TtlOutOfRangeOrNotANumberIsRefused) {
  for (const char* url : {"udpm://239.255.76.67:7667?ttl=256", "udpm://239.255.76.67:7667?ttl=",
                          "udpm://239.255.76.67:7667?ttl=-1", "udpm://239.255.76.67:7667?ttl=1a",
                          "udpm://239.255.76.67:7667?ttl=0001", "udpm://239.255.76.67:7667?ttl=nan"})
    EXPECT_THROW(udpmTtl(url), std::invalid_argument) << url;
}

TEST(LcmUrl, OnlyUdpmHasATtlOrAPort) {
  for (const char* url : {"memq://", "file:///tmp/x.lcm?mode=r", "", "udp://239.255.76.67:7667", "UDPM://1.2.3.4"}) {
    EXPECT_THROW(udpmTtl(url), std::invalid_argument) << url;
    EXPECT_THROW(withTtl(url, 1), std::invalid_argument) << url;
    EXPECT_THROW(udpmPort(url), std::invalid_argument) << url;
    EXPECT_THROW(withPort(url, 7000), std::invalid_argument) << url;
    EXPECT_THROW(simBusUrl(url), std::invalid_argument) << url;
  }
}

TEST(LcmUrl, WithTtlAddsOrReplacesKeepingOtherParameters) {
  EXPECT_EQ(withTtl("udpm://239.255.76.67:7667", 1), "udpm://239.255.76.67:7667?ttl=1");
  EXPECT_EQ(withTtl("udpm://239.255.76.67:7667?recv_buf_size=4096", 2),
            "udpm://239.255.76.67:7667?recv_buf_size=4096&ttl=2");
  EXPECT_EQ(withTtl("udpm://239.255.76.67:7667?ttl=1", 0), "udpm://239.255.76.67:7667?ttl=0");
  EXPECT_EQ(withTtl("udpm://239.255.76.67:7667?ttl=3&recv_buf_size=4096", 7),
            "udpm://239.255.76.67:7667?ttl=7&recv_buf_size=4096");
  EXPECT_EQ(withTtl("udpm://239.255.76.67:7667?a=b&ttl=3&c=d", 9), "udpm://239.255.76.67:7667?a=b&ttl=9&c=d");
  // A replaced bad ttl is fine: the new one is what counts.
  EXPECT_EQ(udpmTtl(withTtl("udpm://239.255.76.67:7667?ttl=999", 4)), 4);
  EXPECT_THROW(withTtl("udpm://239.255.76.67:7667", -1), std::invalid_argument);
  EXPECT_THROW(withTtl("udpm://239.255.76.67:7667", 256), std::invalid_argument);
  EXPECT_EQ(udpmTtl(withTtl("udpm://239.255.76.67:7667", 255)), 255);
}

TEST(LcmUrl, PortAbsentIsLcmDefault) {
  EXPECT_EQ(udpmPort("udpm://239.255.76.67"), 7667);
  EXPECT_EQ(udpmPort("udpm://239.255.76.67?ttl=1"), 7667);
  EXPECT_EQ(udpmPort("udpm://239.255.76.67:7700"), 7700);
  EXPECT_EQ(udpmPort("udpm://239.255.76.67:1?ttl=1"), 1);
  EXPECT_EQ(udpmPort("udpm://239.255.76.67:65535"), 65535);
}

TEST(LcmUrl, PortOutOfRangeOrNotANumberIsRefused) {
  for (const char* url : {"udpm://239.255.76.67:0", "udpm://239.255.76.67:65536",
                          "udpm://239.255.76.67:-5", "udpm://239.255.76.67:76a7", "udpm://239.255.76.67:123456?ttl=1"})
    EXPECT_THROW(udpmPort(url), std::invalid_argument) << url;
  EXPECT_THROW(withPort("udpm://239.255.76.67:7667", 0), std::invalid_argument);
  EXPECT_THROW(withPort("udpm://239.255.76.67:7667", 65536), std::invalid_argument);
  // withPort checks the port already there too.
  EXPECT_THROW(withPort("udpm://239.255.76.67:99999", 7000), std::invalid_argument);
}

TEST(LcmUrl, WithPortReplacesOrAddsBeforeTheQuery) {
  EXPECT_EQ(withPort("udpm://239.255.76.67:7667", 7700), "udpm://239.255.76.67:7700");
  EXPECT_EQ(withPort("udpm://239.255.76.67", 7700), "udpm://239.255.76.67:7700");
  EXPECT_EQ(withPort("udpm://239.255.76.67?ttl=1", 7701), "udpm://239.255.76.67:7701?ttl=1");
  EXPECT_EQ(withPort("udpm://239.255.76.67:7667?ttl=1&recv_buf_size=9", 1), "udpm://239.255.76.67:1?ttl=1&recv_buf_size=9");
  // Round trip over a few ports.
  for (int port : {1, 80, 7667, 40000, 65535}) EXPECT_EQ(udpmPort(withPort("udpm://239.255.76.67:7667?ttl=1", port)), port);
}

TEST(LcmUrl, BusesBesideTheSwarmBus) {
  const std::string swarm = "udpm://239.255.76.67:7667?ttl=1";
  EXPECT_EQ(simBusUrl(swarm), "udpm://239.255.76.67:7668?ttl=1");
  EXPECT_EQ(onboardBusUrl(swarm, 0), "udpm://239.255.76.67:7669?ttl=0");
  EXPECT_EQ(onboardBusUrl(swarm, 5), "udpm://239.255.76.67:7674?ttl=0");
  EXPECT_EQ(linkBusUrl(swarm, 0), "udpm://239.255.76.67:8693?ttl=1");
  EXPECT_EQ(linkBusUrl(swarm, 3), "udpm://239.255.76.67:8696?ttl=1");
  // No port, no ttl: LCM's 7667, onboard gets ttl=0 added, the link keeps none (ttl 0).
  const std::string bare = "udpm://239.255.76.67";
  EXPECT_EQ(simBusUrl(bare), "udpm://239.255.76.67:7668");
  EXPECT_EQ(onboardBusUrl(bare, 1), "udpm://239.255.76.67:7670?ttl=0");
  EXPECT_EQ(linkBusUrl(bare, 1), "udpm://239.255.76.67:8694");
  EXPECT_EQ(udpmTtl(linkBusUrl(bare, 1)), 0);
  // Ports of distinct aircraft never collide with each other or with the swarm/sim buses for
  // up to 1024 aircraft.
  for (int i = 0; i < 1024; ++i) {
    const int onboard = udpmPort(onboardBusUrl(swarm, i)), link = udpmPort(linkBusUrl(swarm, i));
    EXPECT_GT(onboard, 7668);
    EXPECT_LT(onboard, 8693);
    EXPECT_GE(link, 8693);
    if (HasFailure()) break;
  }
}

TEST(LcmUrl, BusesRefuseNegativeIdsAndPortOverflow) {
  EXPECT_THROW(onboardBusUrl("udpm://239.255.76.67:7667", -1), std::invalid_argument);
  EXPECT_THROW(linkBusUrl("udpm://239.255.76.67:7667", -1), std::invalid_argument);
  EXPECT_THROW(simBusUrl("udpm://239.255.76.67:65535"), std::invalid_argument);
  EXPECT_THROW(linkBusUrl("udpm://239.255.76.67:65000", 0), std::invalid_argument);
  EXPECT_EQ(simBusUrl("udpm://239.255.76.67:65534"), "udpm://239.255.76.67:65535");
}

// A colon with no port after it ("udpm://GROUP:", "udpm://GROUP:?ttl=1") is refused, not read as
// LCM's default port (withPort once wrote "udpm://239.255.76.67::7700" from it).
TEST(LcmUrl, EmptyPortAfterColonIsRefused) {
  EXPECT_THROW(udpmPort("udpm://239.255.76.67:"), std::invalid_argument);
  EXPECT_THROW(udpmPort("udpm://239.255.76.67:?ttl=1"), std::invalid_argument);
  EXPECT_THROW(withPort("udpm://239.255.76.67:", 7700), std::invalid_argument);
}

// scripts/spy --bus computes a split swarm's bus URLs in bash: they must be the ones the
// processes use (these functions), or lcm-spy would watch an empty group.
TEST(LcmUrl, SpyScriptNamesTheSameBusesAsTheProcesses) {
  const std::string swarm = "udpm://239.255.76.67:7667?ttl=1&recv_buf_size=4194304";
  const std::pair<std::string, std::string> cases[] = {
      {"swarm", swarm},
      {"sim", simBusUrl(swarm)},
      {"telemetry", telemetryBusUrl(swarm)},
      {"command", commandBusUrl(swarm)},
      {"onboard:3", onboardBusUrl(swarm, 3)},
      {"onboard:1023", onboardBusUrl(swarm, 1023)},
      {"link:4", linkBusUrl(swarm, 4)},
      {"link:0", linkBusUrl(swarm, 0)},
  };
  for (const auto& [bus, want] : cases) {
    const std::string command = std::string("bash ") + GLINT_SOURCE_DIR + "/scripts/spy --print-url --bus=" + bus +
                                " '--lcm-url=" + swarm + "' 2>&1";
    FILE* pipe = ::popen(command.c_str(), "r");
    ASSERT_NE(pipe, nullptr);
    char line[512] = {};
    const bool read = std::fgets(line, sizeof(line), pipe) != nullptr;
    const int status = ::pclose(pipe);
    ASSERT_TRUE(read) << bus;
    std::string got(line);
    while (!got.empty() && got.back() == '\n') got.pop_back();
    EXPECT_EQ(got, want) << bus;
    EXPECT_EQ(status, 0) << bus;
  }
  // A bus it does not know is refused, not guessed.
  const std::string bad = std::string("bash ") + GLINT_SOURCE_DIR + "/scripts/spy --print-url --bus=radio >/dev/null 2>&1";
  EXPECT_NE(std::system(bad.c_str()), 0);
}

// The bus over memq:// (in-process) and file:// (reading a log).
#include <gtest/gtest.h>

#include <glint/odometry_t.hpp>
#include <glint/relative_pose_t.hpp>
#include <glint/uwb_range_t.hpp>
#include <lcm/lcm-cpp.hpp>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "runtime/bus.hpp"
#include "runtime/log_bus.hpp"
#include "runtime/multicast_route.hpp"
#include "runtime/process.hpp"

using glint::runtime::Bus;
using glint::runtime::LcmBus;
using glint::runtime::LogBus;
using glint::runtime::LogBusOptions;

namespace {
glint::uwb_range_t range(int64_t utime, double range_m) {
  glint::uwb_range_t r{};
  r.utime = utime;
  r.initiator_id = 1;
  r.responder_id = 2;
  r.range_m = range_m;
  return r;
}
void drain(Bus& bus, int max_steps = 100) {
  for (int k = 0; k < max_steps; ++k)
    if (bus.spinOnce(0) == 0) break;
}
}  // namespace

TEST(BusMemq, TypedPublishSubscribe) {
  LcmBus bus("memq://");
  std::vector<double> got;
  std::string got_channel;
  bus.subscribe<glint::uwb_range_t>("UWB_.*", [&](const glint::uwb_range_t& r, const std::string& c) {
    got.push_back(r.range_m);
    got_channel = c;
  }, 100);
  for (int k = 0; k < 5; ++k) bus.publish("UWB_RANGE", range(1000 * k, 1.0 + k));
  drain(bus);
  ASSERT_EQ(got.size(), 5u);
  EXPECT_DOUBLE_EQ(got[4], 5.0);
  EXPECT_EQ(got_channel, "UWB_RANGE");
  EXPECT_EQ(bus.counters().received, 5);
  EXPECT_EQ(bus.counters().published, 5);
  EXPECT_EQ(bus.counters().last_message_utime, 4000);
}

TEST(BusMemq, ChannelRegexIsAnchored) {
  LcmBus bus("memq://");
  int count = 0;
  bus.subscribe<glint::uwb_range_t>("UWB", [&](const glint::uwb_range_t&, const std::string&) { ++count; }, 10);
  bus.publish("UWB_RANGE", range(1, 1.0));
  bus.publish("UWB", range(2, 1.0));
  drain(bus);
  EXPECT_EQ(count, 1);
}

TEST(BusMemq, MalformedAndForeignMessagesAreCountedAndSkipped) {
  LcmBus bus("memq://");
  int good = 0;
  bus.subscribe<glint::uwb_range_t>("UWB_RANGE", [&](const glint::uwb_range_t&, const std::string&) { ++good; }, 100);
  const uint8_t garbage[7] = {1, 2, 3, 4, 5, 6, 7};
  bus.publishBytes("UWB_RANGE", garbage, sizeof(garbage));
  glint::odometry_t foreign{};
  bus.publish("UWB_RANGE", foreign);  // another type on this channel
  bus.publish("UWB_RANGE", range(3, 2.0));
  drain(bus);
  EXPECT_EQ(good, 1);
  EXPECT_EQ(bus.counters().decode_errors, 2);
  EXPECT_EQ(bus.counters().received, 1);
}

TEST(BusMemq, ThrowingHandlerDoesNotStopTheLoop) {
  LcmBus bus("memq://");
  int calls = 0;
  bus.subscribe<glint::uwb_range_t>("UWB_RANGE", [&](const glint::uwb_range_t& r, const std::string&) {
    ++calls;
    if (r.range_m < 0) throw std::invalid_argument("negative range");
  }, 100);
  bus.publish("UWB_RANGE", range(1, -1.0));
  bus.publish("UWB_RANGE", range(2, 1.0));
  drain(bus);
  EXPECT_EQ(calls, 2);
  EXPECT_EQ(bus.counters().handler_errors, 1);
  EXPECT_EQ(bus.counters().received, 1);
}

TEST(BusMemq, RejectsAreCounted) {
  LcmBus bus("memq://");
  bus.subscribe<glint::uwb_range_t>("UWB_RANGE", [&](const glint::uwb_range_t& r, const std::string& c) {
    if (!std::isfinite(r.range_m)) bus.reject(c, "range is not finite");
  }, 100);
  for (int k = 0; k < 4; ++k) bus.publish("UWB_RANGE", range(k, std::nan("")));
  drain(bus);
  EXPECT_EQ(bus.counters().rejected, 4);
}

TEST(BusMemq, QueueCapacityMustBePositive) {
  // memq:// in LCM 1.3.1 ignores queue capacities; the udpm suite checks that they bound the queue.
  LcmBus bus("memq://");
  EXPECT_THROW(bus.subscribe<glint::uwb_range_t>("X", [](const glint::uwb_range_t&, const std::string&) {}, 0),
               glint::runtime::BusError);
  EXPECT_THROW(bus.subscribe<glint::uwb_range_t>("X", [](const glint::uwb_range_t&, const std::string&) {}, -5),
               glint::runtime::BusError);
}

TEST(BusMemq, TimersFireInTheLoop) {
  LcmBus bus("memq://");
  int ticks = 0;
  bus.addTimer(std::chrono::milliseconds(20), [&] {
    if (++ticks == 3) bus.requestStop();
  });
  const auto start = std::chrono::steady_clock::now();
  EXPECT_EQ(bus.run(), 0);
  const double elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(ticks, 3);
  EXPECT_GT(elapsed_s, 0.05);
  EXPECT_LT(elapsed_s, 0.5);
}

TEST(BusUrl, ResolutionOrder) {
  unsetenv("LCM_DEFAULT_URL");
  EXPECT_EQ(glint::runtime::resolveLcmUrl(""), glint::runtime::kDefaultLcmUrl);
  EXPECT_NE(std::string(glint::runtime::kDefaultLcmUrl).find("ttl=0"), std::string::npos);
  EXPECT_NE(std::string(glint::runtime::kDefaultLcmUrl).find("recv_buf_size="), std::string::npos);
  setenv("LCM_DEFAULT_URL", "memq://", 1);
  EXPECT_EQ(glint::runtime::resolveLcmUrl(""), "memq://");
  EXPECT_EQ(glint::runtime::resolveLcmUrl("udpm://239.255.76.67:7700?ttl=0"), "udpm://239.255.76.67:7700?ttl=0");
  unsetenv("LCM_DEFAULT_URL");
}

TEST(BusUrl, ChannelNames) {
  EXPECT_EQ(glint::runtime::statusChannel("glint-estimator", 3), "STATUS_ESTIMATOR_3");
  EXPECT_EQ(glint::runtime::statusChannel("glint-sim", -1), "STATUS_SIM_ALL");
  EXPECT_EQ(glint::runtime::channel("REL_POSE", 12), "REL_POSE_12");
}

TEST(MulticastRoute, ReadsProcNetRoute) {
  const std::string path = ::testing::TempDir() + "/route_table";
  auto write = [&](const std::string& text) {
    FILE* f = std::fopen(path.c_str(), "w");
    std::fputs(text.c_str(), f);
    std::fclose(f);
  };
  const std::string header = "Iface\tDestination\tGateway\tFlags\tRefCnt\tUse\tMetric\tMask\tMTU\tWindow\tIRTT\n";
  write(header + "eth0\t0002000A\t00000000\t0001\t0\t0\t0\t00FFFFFF\t0\t0\t0\n");
  EXPECT_FALSE(glint::runtime::hasMulticastRoute(path));
  write(header + "lo\t000000E0\t00000000\t0001\t0\t0\t0\t000000F0\t0\t0\t0\n");  // 224.0.0.0/4
  EXPECT_TRUE(glint::runtime::hasMulticastRoute(path));
  write(header + "eth0\t00000000\t0102000A\t0003\t0\t0\t0\t00000000\t0\t0\t0\n");  // default route
  EXPECT_TRUE(glint::runtime::hasMulticastRoute(path));
}

TEST(BusFile, ReadsALogWrittenThroughLcm) {
  // Written with LCM's own log writer here; the multi-process suite checks a log by lcm-logger.
  const std::string path = ::testing::TempDir() + "/bus_file_test.lcmlog";
  {
    lcm::LogFile log(path, "w");
    ASSERT_TRUE(log.good());
    for (int k = 0; k < 20; ++k) {
      const auto r = range(1000000 + 100000 * k, 0.5 * k);
      std::vector<uint8_t> buf(r.getEncodedSize());
      r.encode(buf.data(), 0, static_cast<int>(buf.size()));
      lcm::LogEvent event{};
      event.eventnum = k;
      event.timestamp = r.utime;
      event.channel = "UWB_RANGE";
      event.datalen = static_cast<int32_t>(buf.size());
      event.data = buf.data();
      ASSERT_EQ(log.writeEvent(&event), 0);
    }
  }
  LogBus bus(LogBusOptions{path + "", "", ""});
  EXPECT_TRUE(bus.isLog());
  std::vector<double> got;
  bus.subscribe<glint::uwb_range_t>("UWB_RANGE", [&](const glint::uwb_range_t& r, const std::string&) {
    got.push_back(r.range_m);
  }, 100);
  EXPECT_EQ(bus.run(), 1);  // the end of the log ends the loop
  ASSERT_EQ(got.size(), 20u);
  EXPECT_DOUBLE_EQ(got[19], 9.5);
}

TEST(BusFile, MissingLogIsAClearError) {
  EXPECT_THROW(glint::runtime::openBus("file:///nonexistent/glint.lcmlog?speed=0"), glint::runtime::BusError);
}

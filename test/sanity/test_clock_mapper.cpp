// ClockMapper and WrapUnwrapper (sanity/clock_mapper.hpp): a wrapping counter keeps rising, device
// times map onto the bus clock (a fixed offset, or the window's least-latency sample), the mapped
// times never go back, a time that does not advance is refused and a large jump back is a reboot.
#include <gtest/gtest.h>

#include <cstdint>

#include "sanity/clock_mapper.hpp"

using glint::sanity::ClockMapper;
using glint::sanity::ClockMapperParams;
using glint::sanity::ClockMode;
using glint::sanity::secondsToUs;
using glint::sanity::WrapUnwrapper;

TEST(ClockMapper, SecondsToUsRounds) {
  EXPECT_EQ(secondsToUs(1.5), 1500000);
  EXPECT_EQ(secondsToUs(0.0000014), 1);
  EXPECT_EQ(secondsToUs(-0.0000016), -2);
}

TEST(ClockMapper, UnwrapperCountsWrapsAndPlacesALateSampleBeforeTheWrap) {
  WrapUnwrapper u;
  EXPECT_EQ(u.unwrap(0xFFFFFFF0u), 0xFFFFFFF0ull);
  EXPECT_EQ(u.unwrap(0x10u), 0x100000010ull);      // wrapped forward
  EXPECT_EQ(u.unwrap(0xFFFFFFF8u), 0xFFFFFFF8ull);  // late, from before the wrap
  EXPECT_EQ(u.unwrap(0x20u), 0x100000020ull);      // the late one did not move the reference
  EXPECT_EQ(u.unwrap(0x18u), 0x100000018ull);      // a small step back is no wrap
  u.reset();
  EXPECT_EQ(u.unwrap(0x10u), 0x10ull);
}

TEST(ClockMapper, DeviceModeAddsTheOffsetAndRefusesTimesThatDoNotAdvance) {
  ClockMapperParams p;
  p.mode = ClockMode::kDevice;
  p.device_offset_us = 1000;
  ClockMapper m(p);
  EXPECT_EQ(m.map(5000, 999999).value(), 6000);  // the receive time plays no part
  EXPECT_FALSE(m.map(5000, 0).has_value());
  EXPECT_FALSE(m.map(4000, 0).has_value());      // back by less than reboot_jump_s: refused
  EXPECT_EQ(m.refused(), 2);
  EXPECT_EQ(m.map(7000, 0).value(), 8000);
  EXPECT_EQ(m.offsetUs(), 1000);
}

TEST(ClockMapper, AJumpBackBeyondTheRebootThresholdStartsAfresh) {
  ClockMapperParams p;
  p.mode = ClockMode::kDevice;
  p.device_offset_us = 1000;
  p.reboot_jump_s = 1.0;
  ClockMapper m(p);
  EXPECT_EQ(m.map(10000000, 0).value(), 10001000);
  EXPECT_EQ(m.map(12000000, 0).value(), 12001000);
  EXPECT_EQ(m.map(5000000, 0).value(), 5001000);  // a reboot: the bus time goes back with it
  EXPECT_EQ(m.resets(), 1);
  EXPECT_EQ(m.refused(), 0);
}

TEST(ClockMapper, HostModeTakesTheLeastLatencySampleOfTheWindowAndFollowsDrift) {
  ClockMapperParams p;
  p.mode = ClockMode::kHost;
  p.window_s = 10.0;
  ClockMapper m(p);
  EXPECT_EQ(m.map(0, 1000).value(), 1000);             // offset 1000
  EXPECT_EQ(m.map(100000, 100500).value(), 100500);    // offset 500: the new minimum
  EXPECT_EQ(m.map(200000, 203000).value(), 200500);    // waited 3 ms: mapped with offset 500
  EXPECT_EQ(m.offsetUs(), 500);
  // Past the window the minimum of 500 has left; the least latency since is 2000.
  EXPECT_EQ(m.map(10100001, 10102001).value(), 10102001);
  EXPECT_EQ(m.offsetUs(), 2000);
}

TEST(ClockMapper, HostModeNeverMapsBack) {
  ClockMapper m(ClockMapperParams{});  // kHost
  EXPECT_EQ(m.map(200000, 200500).value(), 200500);
  // A much lower minimum would map this sample before the last one: it lands 1 µs after it.
  EXPECT_EQ(m.map(200001, 199001).value(), 200501);
  EXPECT_EQ(m.offsetUs(), -1000);
  EXPECT_EQ(m.map(300000, 299000).value(), 299000);  // the new offset once it no longer goes back
}

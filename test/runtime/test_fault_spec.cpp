// runtime/fault_spec.hpp: the time windows ([from, to) of message time), FROM:TO parsing and its
// refusals, the whole-spec check's bounds (probabilities, Gilbert-Elliott feasibility, delays,
// clock errors, windows), and faultArgs -> command line -> the same spec (round trip).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "runtime/fault_spec.hpp"

using namespace glint::runtime;

namespace {
const double kNan = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

// Parses args with addFaultOptions into *s: the exit code of cli::parse (-1: go on).
int parseInto(const std::vector<std::string>& args, FaultSpec* s) {
  CLI::App app{"t"};
  addFaultOptions(app, *s);
  std::vector<std::string> copy = args;
  std::vector<char*> argv;
  std::string prog = "p";
  argv.push_back(prog.data());
  for (auto& a : copy) argv.push_back(a.data());
  testing::internal::CaptureStderr();
  const int rc = cli::parse(app, static_cast<int>(argv.size()), argv.data());
  testing::internal::GetCapturedStderr();
  return rc;
}
}  // namespace

TEST(FaultSpec, TimeWindowIsHalfOpenOnMicroseconds) {
  const TimeWindow w{1.5, 3.0};
  EXPECT_FALSE(w.contains(1499999));
  EXPECT_TRUE(w.contains(1500000));
  EXPECT_TRUE(w.contains(2999999));
  EXPECT_FALSE(w.contains(3000000));
  EXPECT_FALSE(TimeWindow{}.contains(0));  // [0, 0) is empty
}

TEST(FaultSpec, DefaultHasNoFaults) {
  const FaultSpec s;
  EXPECT_FALSE(s.any());
  EXPECT_EQ(checkFaultSpec(s), "");
  EXPECT_TRUE(faultArgs(s).empty());
  EXPECT_EQ(faultArgsText(s), "");
}

TEST(FaultSpec, EachFaultCountsAsNetworkOrClock) {
  const auto net = [](auto set) { FaultSpec s; set(s); return s.networkFaults() && !s.clockFaults() && s.any(); };
  EXPECT_TRUE(net([](FaultSpec& s) { s.loss = 0.1; }));
  EXPECT_TRUE(net([](FaultSpec& s) { s.burst_loss = 0.1; }));
  EXPECT_TRUE(net([](FaultSpec& s) { s.delay_ms = 1; }));
  EXPECT_TRUE(net([](FaultSpec& s) { s.jitter_ms = 1; }));
  EXPECT_TRUE(net([](FaultSpec& s) { s.duplicate = 0.1; }));
  EXPECT_TRUE(net([](FaultSpec& s) { s.reorder = 0.1; }));
  EXPECT_TRUE(net([](FaultSpec& s) { s.partition.push_back({1, 2}); }));
  EXPECT_TRUE(net([](FaultSpec& s) { s.mute.push_back({1, 2}); }));
  FaultSpec c;
  c.clock_drift_ppm = -3;
  EXPECT_TRUE(c.clockFaults());
  EXPECT_FALSE(c.networkFaults());
  FaultSpec b;
  b.burst_length = 5;  // a length without a burst loss is no fault
  EXPECT_FALSE(b.any());
}

TEST(FaultSpec, ParseTimeWindowAcceptsFromTo) {
  TimeWindow w;
  std::string why;
  ASSERT_TRUE(parseTimeWindow("10:20.5", &w, &why)) << why;
  EXPECT_DOUBLE_EQ(w.from_s, 10.0);
  EXPECT_DOUBLE_EQ(w.to_s, 20.5);
  ASSERT_TRUE(parseTimeWindow("0:86400", &w, &why)) << why;
  EXPECT_DOUBLE_EQ(w.to_s, 86400.0);
}

TEST(FaultSpec, ParseTimeWindowRefusesTheRest) {
  for (const char* t : {"10", "10:", ":20", "a:b", "nan:5", "1:inf", "-1:5", "5:5", "6:5", "0:86400.5", "1:2:3", ""}) {
    TimeWindow w{7, 8};
    std::string why;
    EXPECT_FALSE(parseTimeWindow(t, &w, &why)) << t;
    EXPECT_FALSE(why.empty()) << t;
    EXPECT_DOUBLE_EQ(w.from_s, 7.0) << t;  // untouched
  }
}

TEST(FaultSpec, WindowArgRoundTripsExactly) {
  const TimeWindow w{0.1, 1.0 / 3.0};
  TimeWindow back;
  std::string why;
  ASSERT_TRUE(parseTimeWindow(windowArg(w), &back, &why)) << why;
  EXPECT_EQ(back.from_s, w.from_s);
  EXPECT_EQ(back.to_s, w.to_s);
}

TEST(FaultSpec, CheckRefusesOutOfBoundsAndNonFinite) {
  const auto bad = [](auto set) { FaultSpec s; set(s); return checkFaultSpec(s); };
  EXPECT_EQ(bad([](FaultSpec& s) { s.loss = 0.96; }), "loss: 0.96 is not in [0, 0.95]");
  EXPECT_EQ(bad([](FaultSpec& s) { s.reorder = -0.01; }), "reorder: -0.01 is not in [0, 0.95]");
  EXPECT_NE(bad([](FaultSpec& s) { s.duplicate = kNan; }), "");
  EXPECT_NE(bad([](FaultSpec& s) { s.burst_length = 0.5; }), "");
  EXPECT_NE(bad([](FaultSpec& s) { s.burst_length = 1e4 + 1; }), "");
  EXPECT_NE(bad([](FaultSpec& s) { s.delay_ms = kInf; }), "");
  EXPECT_NE(bad([](FaultSpec& s) { s.delay_ms = -1; }), "");
  EXPECT_NE(bad([](FaultSpec& s) { s.jitter_ms = 10001; }), "");
  EXPECT_NE(bad([](FaultSpec& s) { s.clock_offset_ms = -10001; }), "");
  EXPECT_NE(bad([](FaultSpec& s) { s.clock_drift_ppm = kNan; }), "");
  EXPECT_NE(bad([](FaultSpec& s) { s.clock_drift_ppm = 1001; }), "");
  EXPECT_NE(bad([](FaultSpec& s) { s.partition.push_back({5, 5}); }), "");
  EXPECT_NE(bad([](FaultSpec& s) { s.mute.push_back({-1, 5}); }), "");
  EXPECT_NE(bad([](FaultSpec& s) { s.mute.push_back({0, kNan}); }), "");
  // The bounds themselves pass.
  FaultSpec edge;
  edge.loss = edge.duplicate = edge.reorder = 0.95;
  edge.delay_ms = edge.jitter_ms = 10000;
  edge.clock_offset_ms = -10000;
  edge.clock_drift_ppm = 1000;
  edge.partition.push_back({0, 86400});
  EXPECT_EQ(checkFaultSpec(edge), "");
}

TEST(FaultSpec, GilbertElliottNeedsBurstsLongEnough) {
  // P(good -> bad) = q / (L (1 - q)): q = 0.6, L = 1 gives 1.5 (refused); L = 1.5 gives exactly 1.
  FaultSpec s;
  s.burst_loss = 0.6;
  s.burst_length = 1.0;
  EXPECT_NE(checkFaultSpec(s).find("needs bursts longer than 1"), std::string::npos) << checkFaultSpec(s);
  s.burst_length = 1.5;
  EXPECT_EQ(checkFaultSpec(s), "");
  s.burst_length = 1.49;
  EXPECT_NE(checkFaultSpec(s), "");
  s.burst_loss = 0.5;
  s.burst_length = 1.0;  // 0.5 / 0.5 = 1: allowed
  EXPECT_EQ(checkFaultSpec(s), "");
}

TEST(FaultSpec, FaultArgsListOnlyWhatDiffers) {
  FaultSpec s;
  s.loss = 0.25;
  EXPECT_EQ(faultArgs(s), (std::vector<std::string>{"--fault-loss", "0.25", "--fault-seed", "1"}));
  s = FaultSpec{};
  s.clock_offset_ms = 12;
  s.seed = 9;
  EXPECT_EQ(faultArgsText(s), "--clock-offset-ms 12 --fault-seed 9");
  s.clock_channels = "ODOM_1";
  EXPECT_EQ(faultArgsText(s), "--clock-offset-ms 12 --fault-seed 9 --clock-channels ODOM_1");
  // Clock channels without a clock fault say nothing.
  FaultSpec t;
  t.clock_channels = "X";
  EXPECT_TRUE(faultArgs(t).empty());
}

TEST(FaultSpec, FaultArgsRoundTripThroughTheCommandLine) {
  FaultSpec s;
  s.loss = 0.1;
  s.burst_loss = 0.2;
  s.burst_length = 4.5;
  s.delay_ms = 30;
  s.jitter_ms = 1.0 / 7.0;
  s.duplicate = 0.05;
  s.reorder = 0.3;
  s.partition = {{1, 2}, {10.25, 11}};
  s.mute = {{0.5, 0.75}};
  s.clock_offset_ms = -250.5;
  s.clock_drift_ppm = 40;
  s.clock_channels = "ODOM_[0-9]+";
  s.seed = 77;
  FaultSpec back;
  ASSERT_EQ(parseInto(faultArgs(s), &back), -1) << faultArgsText(s);
  EXPECT_EQ(back.loss, s.loss);
  EXPECT_EQ(back.burst_loss, s.burst_loss);
  EXPECT_EQ(back.burst_length, s.burst_length);
  EXPECT_EQ(back.delay_ms, s.delay_ms);
  EXPECT_EQ(back.jitter_ms, s.jitter_ms);  // %.17g is exact
  EXPECT_EQ(back.duplicate, s.duplicate);
  EXPECT_EQ(back.reorder, s.reorder);
  ASSERT_EQ(back.partition.size(), 2u);
  EXPECT_EQ(back.partition[1].from_s, 10.25);
  EXPECT_EQ(back.partition[1].to_s, 11.0);
  ASSERT_EQ(back.mute.size(), 1u);
  EXPECT_EQ(back.mute[0].to_s, 0.75);
  EXPECT_EQ(back.clock_offset_ms, s.clock_offset_ms);
  EXPECT_EQ(back.clock_drift_ppm, s.clock_drift_ppm);
  EXPECT_EQ(back.clock_channels, s.clock_channels);
  EXPECT_EQ(back.seed, 77u);
  EXPECT_EQ(faultArgs(back), faultArgs(s));
}

TEST(FaultSpec, CommandLineRefusesOutOfBounds) {
  for (std::vector<std::string> args :
       {std::vector<std::string>{"--fault-loss", "0.96"}, {"--fault-loss", "nan"}, {"--fault-burst-length", "0.9"},
        {"--fault-delay-ms", "-1"}, {"--fault-jitter-ms", "inf"}, {"--clock-offset-ms", "10001"},
        {"--clock-drift-ppm", "-1001"}, {"--fault-partition", "5:4"}, {"--fault-mute", "x"},
        {"--fault-seed", "-3"}}) {
    FaultSpec s;
    EXPECT_EQ(parseInto(args, &s), 2) << args[0] << " " << args[1];
  }
}

// The fault injector's statistics against their models (binomial loss, Gilbert-Elliott bursts,
// the delay distribution), its schedules on message time, its determinism per seed, and the
// same faults through a real bus and a process's command line.
#include <gtest/gtest.h>

#include <glint/uwb_range_t.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <numeric>
#include <set>
#include <string>
#include <vector>

#include "runtime/bus.hpp"
#include "runtime/fault_injector.hpp"
#include "runtime/process.hpp"

using glint::runtime::BusFaults;
using glint::runtime::FaultInjector;
using glint::runtime::FaultSpec;
using glint::runtime::TimeWindow;

namespace {

// A fake message: 8 bytes of fingerprint, the utime (big-endian), a 4-byte sequence number.
std::vector<uint8_t> fakeMessage(int64_t utime, uint32_t seq) {
  std::vector<uint8_t> b(20, 0xAB);
  for (int k = 0; k < 8; ++k) b[8 + k] = static_cast<uint8_t>(static_cast<uint64_t>(utime) >> (56 - 8 * k));
  for (int k = 0; k < 4; ++k) b[16 + k] = static_cast<uint8_t>(seq >> (24 - 8 * k));
  return b;
}
uint32_t seqOf(const void* data) {
  const auto* b = static_cast<const uint8_t*>(data) + 16;
  return (uint32_t{b[0]} << 24) | (uint32_t{b[1]} << 16) | (uint32_t{b[2]} << 8) | b[3];
}

struct Delivered {
  uint32_t seq;
  int64_t now_us;  // the injector's message time at delivery
};

// Feeds n messages, period_us apart in message time, through an injector; what came out goes to
// *out (which must outlive the injector: it keeps the delivery of held messages).
void feed(FaultInjector& inj, int n, std::vector<Delivered>* out, int64_t period_us = 10000) {
  auto deliver = std::make_shared<const BusFaults::Delivery>(
      [out, &inj](const void* d, uint32_t, const std::string&) { out->push_back({seqOf(d), inj.nowUtime()}); });
  for (int k = 0; k < n; ++k) {
    const auto m = fakeMessage(k * period_us, static_cast<uint32_t>(k));
    inj.onReceive("AGENT_STATE_1", m.data(), static_cast<uint32_t>(m.size()), deliver);
  }
}
std::vector<Delivered> run(FaultInjector& inj, int n, int64_t period_us = 10000) {
  std::vector<Delivered> out;
  feed(inj, n, &out, period_us);
  return out;  // held messages are not delivered later: the injector is not used after this
}

// Lengths of the runs of consecutive lost sequence numbers.
std::vector<int> lossRuns(const std::vector<Delivered>& out, int n) {
  std::vector<bool> got(static_cast<size_t>(n), false);
  for (const auto& d : out) got[d.seq] = true;
  std::vector<int> runs;
  int len = 0;
  for (int k = 0; k < n; ++k) {
    if (!got[static_cast<size_t>(k)]) {
      ++len;
    } else if (len > 0) {
      runs.push_back(len);
      len = 0;
    }
  }
  if (len > 0) runs.push_back(len);
  return runs;
}

double mean(const std::vector<double>& v) { return std::accumulate(v.begin(), v.end(), 0.0) / v.size(); }
double stddev(const std::vector<double>& v) {
  const double m = mean(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / (v.size() - 1));
}

}  // namespace

TEST(FaultInjector, IndependentLossIsBinomial) {
  const int n = 20000;
  for (double p : {0.05, 0.2, 0.4}) {
    FaultSpec spec;
    spec.loss = p;
    spec.seed = 3;
    FaultInjector inj(spec);
    const auto out = run(inj, n);
    const double lost = n - static_cast<double>(out.size());
    const double sigma = std::sqrt(n * p * (1 - p));
    EXPECT_NEAR(lost, n * p, 4 * sigma) << "p " << p;
    EXPECT_EQ(inj.counts().lost, static_cast<int64_t>(lost));
    EXPECT_EQ(inj.counts().seen, n);
    // Independent: the runs of losses are geometric with mean 1/(1-p).
    const auto runs = lossRuns(out, n);
    std::vector<double> r(runs.begin(), runs.end());
    EXPECT_NEAR(mean(r), 1.0 / (1.0 - p), 0.1) << "p " << p;
  }
}

TEST(FaultInjector, GilbertElliottBurstsHaveTheirRateAndLength) {
  const int n = 100000;
  FaultSpec spec;
  spec.burst_loss = 0.4;
  spec.burst_length = 5.0;
  spec.seed = 11;
  FaultInjector inj(spec);
  const auto out = run(inj, n);
  const double rate = 1.0 - static_cast<double>(out.size()) / n;
  // A two-state chain with lambda = 1 - p - r = 0.667: the rate's variance is (1+l)/(1-l) = 5 times
  // the binomial one; 4 sigma of that is 0.014.
  EXPECT_NEAR(rate, 0.4, 0.014);
  const auto runs = lossRuns(out, n);
  std::vector<double> r(runs.begin(), runs.end());
  // Geometric bursts of mean 5 (sd 4.5) over ~8000 bursts: 4 sigma of the mean is 0.2.
  EXPECT_NEAR(mean(r), 5.0, 0.2);
  EXPECT_NEAR(static_cast<double>(runs.size()), n * 0.4 / 5.0, 400.0);
  EXPECT_EQ(inj.counts().burst_lost, n - static_cast<int64_t>(out.size()));
  // A rate the bursts cannot give is refused, with the reason.
  FaultSpec bad;
  bad.burst_loss = 0.8;
  bad.burst_length = 1.0;
  EXPECT_THROW(FaultInjector{bad}, glint::runtime::BusError);
}

TEST(FaultInjector, DelayHasItsMeanAndJitterOnMessageTime) {
  const int n = 5000;
  FaultSpec spec;
  spec.delay_ms = 100.0;
  spec.jitter_ms = 20.0;
  spec.seed = 5;
  FaultInjector inj(spec);
  const auto out = run(inj, n, 10000);
  // Released at the first arrival at or after the due time: the delay is rounded up to the next
  // 10 ms of message time (+5 ms on average, sd sqrt(20^2 + 10^2/12) = 20.2 ms).
  std::vector<double> d_ms;
  for (const auto& d : out) d_ms.push_back((d.now_us - static_cast<int64_t>(d.seq) * 10000) * 1e-3);
  ASSERT_GT(d_ms.size(), static_cast<size_t>(n - 20));  // only the last ~100 ms are still held
  EXPECT_NEAR(mean(d_ms), 105.0, 1.5);
  EXPECT_NEAR(stddev(d_ms), 20.2, 1.5);
  EXPECT_GE(*std::min_element(d_ms.begin(), d_ms.end()), 0.0);
  EXPECT_EQ(inj.counts().delayed, n);
  EXPECT_EQ(inj.counts().held_now, n - static_cast<int64_t>(out.size()));
  // The jitter reorders: some messages overtake others.
  int inversions = 0;
  for (size_t k = 1; k < out.size(); ++k) inversions += out[k].seq < out[k - 1].seq;
  EXPECT_GT(inversions, n / 10);
}

TEST(FaultInjector, DuplicationAndReorderingKeepEveryMessage) {
  const int n = 20000;
  FaultSpec spec;
  spec.duplicate = 0.1;
  spec.reorder = 0.2;
  spec.seed = 8;
  FaultInjector inj(spec);
  std::vector<Delivered> out;
  feed(inj, n, &out);
  inj.flush();  // the last message may wait in the reorder slot for a next one
  std::map<uint32_t, int> copies;
  for (const auto& d : out) ++copies[d.seq];
  EXPECT_EQ(static_cast<int>(copies.size()), n);
  int dups = 0;
  for (const auto& [seq, c] : copies) dups += c == 2;
  EXPECT_EQ(dups, inj.counts().duplicated);
  EXPECT_NEAR(dups, 0.1 * n, 4 * std::sqrt(n * 0.1 * 0.9));
  // Each reordered message comes right after the next one: exactly one inversion each.
  int inversions = 0;
  for (size_t k = 1; k < out.size(); ++k) inversions += out[k].seq < out[k - 1].seq;
  // (the last message, flushed from the slot, is delivered last: no inversion)
  EXPECT_TRUE(inversions == inj.counts().reordered || inversions == inj.counts().reordered - 1)
      << inversions << " inversions, " << inj.counts().reordered << " reordered";
  // About p of the messages, less those that could not be held (the slot was busy).
  EXPECT_NEAR(inj.counts().reordered, n * 0.2 / 1.2, 4 * std::sqrt(n * 0.2));
}

TEST(FaultInjector, SameSeedSameFaultsOtherSeedOthers) {
  FaultSpec spec;
  spec.loss = 0.1;
  spec.burst_loss = 0.2;
  spec.burst_length = 4;
  spec.delay_ms = 30;
  spec.jitter_ms = 15;
  spec.duplicate = 0.05;
  spec.seed = 42;
  FaultInjector a(spec), b(spec);
  const auto ra = run(a, 5000), rb = run(b, 5000);
  ASSERT_EQ(ra.size(), rb.size());
  for (size_t k = 0; k < ra.size(); ++k) {
    ASSERT_EQ(ra[k].seq, rb[k].seq);
    ASSERT_EQ(ra[k].now_us, rb[k].now_us);
  }
  spec.seed = 43;
  FaultInjector c(spec);
  const auto rc = run(c, 5000);
  size_t same = 0;
  for (size_t k = 0; k < std::min(ra.size(), rc.size()); ++k) same += ra[k].seq == rc[k].seq;
  EXPECT_LT(same, ra.size() / 2);
}

TEST(FaultInjector, PartitionAndMuteFollowMessageTime) {
  FaultSpec spec;
  spec.partition = {TimeWindow{2.0, 3.0}, TimeWindow{5.0, 5.5}};
  spec.mute = {TimeWindow{1.0, 4.0}};
  FaultInjector inj(spec);
  const auto out = run(inj, 700, 10000);  // 0 .. 6.99 s
  std::set<uint32_t> got;
  for (const auto& d : out) got.insert(d.seq);
  EXPECT_EQ(got.size(), 700u - 100u - 50u);
  EXPECT_EQ(got.count(199), 1u);
  EXPECT_EQ(got.count(200), 0u);  // t = 2.0 s: in [2, 3)
  EXPECT_EQ(got.count(299), 0u);
  EXPECT_EQ(got.count(300), 1u);
  EXPECT_EQ(got.count(549), 0u);
  EXPECT_EQ(got.count(550), 1u);
  EXPECT_EQ(inj.counts().partitioned, 150);
  // Heartbeats are never faulted: the supervisor still hears a partitioned process.
  int beats = 0;
  auto deliver = std::make_shared<const BusFaults::Delivery>([&](const void*, uint32_t, const std::string&) { ++beats; });
  const auto m = fakeMessage(2500000, 1);
  inj.onReceive("STATUS_ESTIMATOR_1", m.data(), 20, deliver);
  EXPECT_EQ(beats, 1);
  // Mute, on the sent message's own utime.
  const auto before = fakeMessage(999999, 0), during = fakeMessage(1000000, 0), after = fakeMessage(4000000, 0);
  EXPECT_TRUE(inj.allowSend("AGENT_STATE_0", before.data(), 20));
  EXPECT_FALSE(inj.allowSend("AGENT_STATE_0", during.data(), 20));
  EXPECT_TRUE(inj.allowSend("STATUS_AGENT_0", during.data(), 20));
  EXPECT_TRUE(inj.allowSend("AGENT_STATE_0", after.data(), 20));
  EXPECT_EQ(inj.counts().muted, 1);
  // Too short to carry a utime: passes unchanged (the decoder refuses it).
  EXPECT_TRUE(inj.allowSend("AGENT_STATE_0", during.data(), 10));
}

TEST(FaultInjector, ClockErrorRestampsOnlyTheHostsOwnInputs) {
  FaultSpec spec;
  spec.clock_offset_ms = 50.0;
  spec.clock_drift_ppm = 100.0;
  FaultInjector inj(spec);
  EXPECT_EQ(inj.stamp("ODOM_3", 10000000), 10000000 + 50000 + 1000);
  EXPECT_EQ(inj.stamp("UWB_RANGE", 0), 50000);
  EXPECT_EQ(inj.stamp("AGENT_STATE_3", 10000000), 10000000);  // stamped by its sender's clock
  EXPECT_EQ(inj.stamp("ODOM_3", INT64_MAX), INT64_MAX);       // hostile: left to the bounds check
  EXPECT_EQ(inj.stamp("ODOM_3", -5), -5);
  spec.clock_channels = "([";
  EXPECT_THROW(FaultInjector{spec}, glint::runtime::BusError);
}

TEST(FaultInjector, ThroughABusLossMuteAndClock) {
  glint::runtime::LcmBus bus("memq://");
  FaultSpec spec;
  spec.loss = 0.3;
  spec.mute = {TimeWindow{10.0, 20.0}};
  spec.clock_offset_ms = -20.0;
  spec.seed = 9;
  FaultInjector inj(spec);
  bus.setFaults(&inj);
  std::vector<int64_t> utimes;
  bus.subscribe<glint::uwb_range_t>("UWB_RANGE", [&](const glint::uwb_range_t& r, const std::string&) {
    utimes.push_back(r.utime);
  }, 5000);
  const int n = 3000;
  for (int k = 0; k < n; ++k) {
    glint::uwb_range_t r{};
    r.utime = 1000000 + k * 10000;  // 1 .. 31 s: 1000 of them inside the mute window
    r.initiator_id = 1;
    r.responder_id = 2;
    r.range_m = 2.0;
    bus.publish("UWB_RANGE", r);
    while (bus.spinOnce(0) > 0) {
    }
  }
  EXPECT_EQ(inj.counts().muted, 1000);
  EXPECT_EQ(bus.counters().published, 2000);
  const double kept = static_cast<double>(utimes.size());
  EXPECT_NEAR(kept, 2000 * 0.7, 4 * std::sqrt(2000 * 0.3 * 0.7));
  EXPECT_EQ(bus.counters().received, static_cast<int64_t>(utimes.size()));
  ASSERT_FALSE(utimes.empty());
  for (int64_t t : utimes) ASSERT_EQ((t + 20000 - 1000000) % 10000, 0);  // every one 20 ms early
  EXPECT_LT(utimes.front(), 1000000 + 10000 * 20);
  EXPECT_EQ(inj.counts().skewed, static_cast<int64_t>(utimes.size()));
}

TEST(FaultOptions, CheckedOnTheCommandLineAndRoundTripped) {
  const auto parse = [](std::vector<std::string> args, glint::runtime::ProcessOptions* o) {
    CLI::App app;
    glint::runtime::addCommonOptions(app, *o, false);
    std::vector<char*> argv{const_cast<char*>("glint-test")};
    for (auto& a : args) argv.push_back(a.data());
    return glint::runtime::cli::parse(app, static_cast<int>(argv.size()), argv.data());
  };
  glint::runtime::ProcessOptions o;
  EXPECT_EQ(parse({"--fault-loss", "1.5"}, &o), 2);
  EXPECT_EQ(parse({"--fault-loss", "nan"}, &o), 2);
  EXPECT_EQ(parse({"--fault-partition", "5:3"}, &o), 2);
  EXPECT_EQ(parse({"--fault-mute", "x"}, &o), 2);
  EXPECT_EQ(parse({"--clock-offset-ms", "1e9"}, &o), 2);
  glint::runtime::ProcessOptions good;
  ASSERT_EQ(parse({"--fault-loss", "0.2", "--fault-burst-loss", "0.3", "--fault-burst-length", "4", "--fault-partition",
                   "3:5", "--fault-partition", "7.5:8", "--fault-mute", "30:40", "--clock-offset-ms", "50",
                   "--fault-seed", "7"},
                  &good),
            -1);
  EXPECT_DOUBLE_EQ(good.faults.loss, 0.2);
  ASSERT_EQ(good.faults.partition.size(), 2u);
  EXPECT_DOUBLE_EQ(good.faults.partition[1].from_s, 7.5);
  EXPECT_DOUBLE_EQ(good.faults.mute[0].to_s, 40.0);
  EXPECT_EQ(good.faults.seed, 7u);
  // The launcher's arguments give back the same spec.
  glint::runtime::ProcessOptions back;
  ASSERT_EQ(parse(glint::runtime::faultArgs(good.faults), &back), -1);
  EXPECT_EQ(glint::runtime::faultArgs(back.faults), glint::runtime::faultArgs(good.faults));
  EXPECT_DOUBLE_EQ(back.faults.clock_offset_ms, 50.0);
  EXPECT_FALSE(glint::runtime::ProcessOptions{}.faults.any());  // off by default
}

// glint-record as a process, in a private network namespace: under a flood of 11 000 messages a
// second it records every one or counts every one it did not (beside lcm-logger on the same
// flood, for comparison), and with the disk full it keeps running, says why in its heartbeat and
// last line, and counts everything it could not record.
#include <gtest/gtest.h>

#include <glint/status_t.hpp>
#include <glint/uwb_range_t.hpp>

#include <csignal>
#include <filesystem>
#include <map>
#include <thread>

#include "process_harness.hpp"
#include "runtime/bus.hpp"
#include "runtime/log_file.hpp"

namespace fs = std::filesystem;
using glint::runtime::LcmBus;
using glint::testing::Child;
using glint::testing::InNamespace;
using namespace std::chrono_literals;

namespace {

std::string tempDir(const std::string& name) {
  const std::string dir = ::testing::TempDir() + "/glint_record_" + name + "_" + std::to_string(getpid());
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::map<std::string, int64_t> countPerChannel(const std::string& path) {
  glint::runtime::LogReader reader(path);
  std::map<std::string, int64_t> out;
  glint::runtime::LogRecord r;
  while (reader.next(&r)) ++out[r.channel];
  return out;
}

// Waits for a heartbeat of glint-record whose detail contains `text`.
bool awaitRecorderDetail(LcmBus& bus, glint::status_t* last, const std::string& text, std::chrono::seconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    bus.spinOnce(20);
    if (last->detail.find(text) != std::string::npos) return true;
  }
  return false;
}

}  // namespace

TEST_F(InNamespace, RecordsAFloodOfElevenThousandPerSecondOrCountsWhatItMissed) {
  const std::string dir = tempDir("flood");
  LcmBus bus(glint::testing::kTestLcmUrl);
  glint::status_t recorder_status{};
  bus.subscribe<glint::status_t>("STATUS_RECORD_ALL", [&](const glint::status_t& s, const std::string&) { recorder_status = s; }, 100);
  Child record({glint::testing::binDir() + "/glint-record", "--lcm-url", glint::testing::kTestLcmUrl, "--out",
                dir + "/record.lcmlog", "--summary", dir + "/record.json"},
               dir + "/record.log");
  Child logger({"lcm-logger", "-f", std::string("--lcm-url=") + glint::testing::kTestLcmUrl, dir + "/lcm-logger.lcmlog"},
               dir + "/lcm-logger.log");
  ASSERT_TRUE(awaitRecorderDetail(bus, &recorder_status, "state=recording", 10s)) << record.output();
  std::this_thread::sleep_for(300ms);  // lcm-logger subscribed too

  // 3 s at 11 000 messages/s on three channels: 110 every 10 ms.
  const std::vector<std::string> channels{"FLOOD_A", "FLOOD_B", "FLOOD_C"};
  std::map<std::string, int64_t> published;
  glint::uwb_range_t m{};
  m.sender_id = 1;
  m.range_m = 3.0;
  const auto start = std::chrono::steady_clock::now();
  for (int tick = 0; tick < 300; ++tick) {
    for (int k = 0; k < 110; ++k) {
      m.utime = tick * 110 + k + 1;
      const std::string& ch = channels[static_cast<std::size_t>(k % 3)];
      bus.publish(ch, m);
      ++published[ch];
    }
    std::this_thread::sleep_until(start + (tick + 1) * 10ms);
  }
  const double flood_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::this_thread::sleep_for(500ms);
  record.signal(SIGINT);
  logger.signal(SIGINT);
  ASSERT_EQ(record.waitExit(10000ms), 0) << record.output();
  logger.waitExit(10000ms);

  const auto recorded = countPerChannel(dir + "/record.lcmlog");
  const auto logged = countPerChannel(dir + "/lcm-logger.lcmlog");
  const auto summary = glint::testing::readJson(dir + "/record.json");
  ASSERT_TRUE(summary.contains("not_recorded")) << summary.dump();
  int64_t total_published = 0, total_recorded = 0, total_logged = 0;
  for (const auto& ch : channels) {
    total_published += published[ch];
    total_recorded += recorded.count(ch) ? recorded.at(ch) : 0;
    total_logged += logged.count(ch) ? logged.at(ch) : 0;
    std::printf("%s: published %lld, glint-record %lld, lcm-logger %lld\n", ch.c_str(),
                static_cast<long long>(published[ch]), static_cast<long long>(recorded.count(ch) ? recorded.at(ch) : 0),
                static_cast<long long>(logged.count(ch) ? logged.at(ch) : 0));
  }
  const int64_t not_recorded = summary["not_recorded"].get<int64_t>();
  std::printf("flood of %lld messages in %.2f s (%.0f/s): glint-record %lld (not recorded, counted: %lld), lcm-logger %lld\n%s\n",
              static_cast<long long>(total_published), flood_s, total_published / flood_s,
              static_cast<long long>(total_recorded), static_cast<long long>(not_recorded),
              static_cast<long long>(total_logged), summary.dump().c_str());
  // Every message on the file or counted: what is missing is what the recorder says it missed.
  EXPECT_EQ(total_recorded + not_recorded, total_published);
  EXPECT_EQ(not_recorded, 0);  // the goal, on a machine that is not starved
  // The file holds every message the recorder counted as recorded (the flood and the heartbeats).
  int64_t in_file = 0;
  for (const auto& [ch, n] : recorded) in_file += n;
  EXPECT_EQ(in_file, summary["recorded"].get<int64_t>());
  EXPECT_NE(record.output().find("glint-record: " + std::to_string(in_file) + " messages"), std::string::npos)
      << record.output();
}

TEST_F(InNamespace, TheDiskFullStopsTheRecordingNotTheProcessAndEveryMessageIsCounted) {
  const std::string dir = tempDir("full");
  LcmBus bus(glint::testing::kTestLcmUrl);
  glint::status_t recorder_status{};
  bus.subscribe<glint::status_t>("STATUS_RECORD_ALL", [&](const glint::status_t& s, const std::string&) { recorder_status = s; }, 100);
  Child record({glint::testing::binDir() + "/glint-record", "--lcm-url", glint::testing::kTestLcmUrl, "--out", "/dev/full",
                "--summary", dir + "/record.json"},
               dir + "/record.log");
  glint::uwb_range_t m{};
  for (int k = 0; k < 2000 && record.alive(); ++k) {
    m.utime = k + 1;
    bus.publish("SOME_CHANNEL", m);
    if (k % 100 == 0) bus.spinOnce(5);
  }
  ASSERT_TRUE(awaitRecorderDetail(bus, &recorder_status, "recording stopped: disk full", 10s))
      << recorder_status.detail << "\n" << record.output();
  EXPECT_EQ(recorder_status.state, glint::status_t::STATE_DEGRADED);
  EXPECT_GT(recorder_status.dropped, 0);
  // Still running: its heartbeats go on.
  const double uptime = recorder_status.uptime_s;
  ASSERT_TRUE(glint::testing::spinUntil(bus, [&] { return recorder_status.uptime_s > uptime; }, 3000ms));
  EXPECT_TRUE(record.alive());
  record.signal(SIGINT);
  ASSERT_EQ(record.waitExit(10000ms), 0) << record.output();
  EXPECT_NE(record.output().find("the recording stopped: disk full"), std::string::npos) << record.output();
  const auto summary = glint::testing::readJson(dir + "/record.json");
  EXPECT_EQ(summary["recorded"].get<int64_t>(), 0);
  EXPECT_EQ(summary["received"].get<int64_t>(),
            summary["dropped_stopped"].get<int64_t>() + summary["dropped_queue_full"].get<int64_t>());
  EXPECT_NE(summary["stopped_why"].get<std::string>().find("disk full"), std::string::npos);
}

// The log backend of the bus: dispatch in log order on message time, the output log a replay
// writes, loopback of what the processes publish, and a reader that survives corrupt logs.
#include <gtest/gtest.h>

#include <glint/uwb_range_t.hpp>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "runtime/log_bus.hpp"
#include "runtime/log_file.hpp"

namespace {

using glint::runtime::LogBus;
using glint::runtime::LogBusOptions;
using glint::runtime::LogReader;
using glint::runtime::LogRecord;
using glint::runtime::LogWriter;

std::string tempPath(const std::string& name) {
  return ::testing::TempDir() + "/glint_log_bus_" + std::to_string(::getpid()) + "_" + name;
}

glint::uwb_range_t range(int64_t utime, double range_m) {
  glint::uwb_range_t r{};
  r.utime = utime;
  r.initiator_id = 0;
  r.responder_id = 1;
  r.range_m = range_m;
  return r;
}

std::vector<uint8_t> encoded(const glint::uwb_range_t& r) {
  std::vector<uint8_t> buf(static_cast<size_t>(r.getEncodedSize()));
  r.encode(buf.data(), 0, static_cast<int>(buf.size()));
  return buf;
}

// n ranges on UWB_RANGE at 1 s + 0.1 s k, and one foreign event on REL_POSE_0 in the middle.
std::string writeLog(const std::string& name, int n) {
  const std::string path = tempPath(name);
  LogWriter w(path);
  for (int k = 0; k < n; ++k) {
    const auto bytes = encoded(range(1'000'000 + 100'000 * k, 1.0 + k));
    w.write(1'000'000 + 100'000 * k, "UWB_RANGE", bytes.data(), static_cast<uint32_t>(bytes.size()));
    if (k == n / 2) w.write(1'000'000 + 100'000 * k, "REL_POSE_0", bytes.data(), static_cast<uint32_t>(bytes.size()));
  }
  EXPECT_TRUE(w.good());
  return path;
}

std::vector<LogRecord> readAll(const std::string& path, int64_t* corrupt = nullptr) {
  LogReader r(path);
  std::vector<LogRecord> out;
  LogRecord rec;
  while (r.next(&rec)) out.push_back(rec);
  if (corrupt != nullptr) *corrupt = r.corruptRecords();
  return out;
}

std::string fileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// A "process" on the bus: answers every range with a doubled one on ECHO, and counts the echoes
// it hears back (loopback).
struct Echo {
  explicit Echo(glint::runtime::Bus& bus) : bus_(bus) {
    bus.subscribe<glint::uwb_range_t>("UWB_RANGE", [this](const glint::uwb_range_t& r, const std::string&) {
      ranges.push_back(r.range_m);
      bus_.publish("ECHO", range(r.utime, 2 * r.range_m));
    }, 10);
    bus.subscribe<glint::uwb_range_t>("ECHO", [this](const glint::uwb_range_t& r, const std::string&) {
      echoes.push_back(r.range_m);
    }, 10);
  }
  glint::runtime::Bus& bus_;
  std::vector<double> ranges, echoes;
};

}  // namespace

TEST(LogBus, DispatchesInLogOrderAndWritesTheReplay) {
  const std::string in = writeLog("in.lcmlog", 10), out = tempPath("out.lcmlog");
  LogBus bus(LogBusOptions{in, out, "REL_POSE_.*"});
  Echo echo(bus);
  EXPECT_EQ(bus.run(), 1);  // the end of the log ends the loop
  ASSERT_EQ(echo.ranges.size(), 10u);
  EXPECT_DOUBLE_EQ(echo.ranges[9], 10.0);
  ASSERT_EQ(echo.echoes.size(), 10u);  // own messages come back, as on LCM
  EXPECT_DOUBLE_EQ(echo.echoes[9], 20.0);
  EXPECT_EQ(bus.stats().events_in, 11);
  EXPECT_EQ(bus.stats().dropped_inputs, 1);
  EXPECT_EQ(bus.counters().published, 10);
  EXPECT_EQ(bus.counters().received, 20);
  EXPECT_EQ(bus.nowUtime(), 1'900'000);

  // The output: every kept input, each followed by the echo it caused, with its timestamp.
  const auto records = readAll(out);
  ASSERT_EQ(records.size(), 20u);
  for (int k = 0; k < 10; ++k) {
    EXPECT_EQ(records[2 * k].channel, "UWB_RANGE");
    EXPECT_EQ(records[2 * k + 1].channel, "ECHO");
    EXPECT_EQ(records[2 * k + 1].timestamp_us, records[2 * k].timestamp_us);
    EXPECT_EQ(records[2 * k + 1].event_number, 2 * k + 1);
  }
}

TEST(LogBus, SameLogGivesAByteIdenticalReplay) {
  const std::string in = writeLog("same.lcmlog", 50);
  std::string first;
  for (int run = 0; run < 2; ++run) {
    const std::string out = tempPath("same_out" + std::to_string(run) + ".lcmlog");
    LogBus bus(LogBusOptions{in, out, ""});
    Echo echo(bus);
    bus.run();
    ASSERT_TRUE(bus.outputGood());
    if (run == 0) first = fileBytes(out);
  }
  EXPECT_GT(first.size(), 1000u);
  EXPECT_TRUE(first == fileBytes(tempPath("same_out1.lcmlog"))) << "two replays of one log differ";
}

TEST(LogBus, TimersRunOnMessageTime) {
  const std::string in = writeLog("timers.lcmlog", 31);  // 1.0 .. 4.0 s
  LogBus bus(LogBusOptions{in, "", ""});
  std::vector<int64_t> fired;
  bus.addTimer(std::chrono::milliseconds(1000), [&] { fired.push_back(bus.nowUtime()); });
  bus.run();
  ASSERT_EQ(fired.size(), 3u);  // at 2, 3 and 4 s of message time
  EXPECT_EQ(fired[0], 2'000'000);
  EXPECT_EQ(fired[2], 4'000'000);
}

TEST(LogBus, MissingInputOrUnwritableOutputIsAClearError) {
  EXPECT_THROW(LogBus(LogBusOptions{"/nonexistent/x.lcmlog", "", ""}), glint::runtime::BusError);
  const std::string in = writeLog("badout.lcmlog", 2);
  EXPECT_THROW(LogBus(LogBusOptions{in, "/nonexistent/dir/out.lcmlog", ""}), glint::runtime::BusError);
}

// A record whose data length claims 2 GB, one truncated in the middle of the file, garbage
// between records and a cut-off tail: each is counted and skipped, the intact records around them
// are all read, and nothing is allocated for the claimed lengths.
TEST(LogReader, SurvivesCorruptRecords) {
  const std::string good = writeLog("good.lcmlog", 6);
  std::string bytes = fileBytes(good);
  const auto records = readAll(good);
  ASSERT_EQ(records.size(), 7u);
  const size_t record_bytes = 28 + records[0].channel.size() + records[0].data.size();
  // Record 1: data length 0x7FFFFFF0.
  std::string bad = bytes;
  bad[record_bytes + 24] = '\x7F';
  bad[record_bytes + 25] = '\xFF';
  bad[record_bytes + 26] = '\xFF';
  bad[record_bytes + 27] = '\xF0';
  // Garbage after record 2, and the last record cut in half.
  bad.insert(3 * record_bytes, std::string(37, '\x5A'));
  bad.resize(bad.size() - record_bytes / 2);
  const std::string path = tempPath("bad.lcmlog");
  std::ofstream(path, std::ios::binary) << bad;

  int64_t corrupt = 0;
  const auto got = readAll(path, &corrupt);
  EXPECT_EQ(got.size(), 5u);  // 7 minus the inflated one and the truncated tail
  EXPECT_EQ(corrupt, 2);      // the inflated record, the garbage; the cut-off last record is a tail
  for (const auto& r : got) {
    EXPECT_LE(r.data.size(), 64u);
    EXPECT_TRUE(r.channel == "UWB_RANGE" || r.channel == "REL_POSE_0") << r.channel;
  }
  EXPECT_EQ(got.front().timestamp_us, 1'000'000);

  LogBus bus(LogBusOptions{path, "", ""});
  int ranges = 0;
  bus.subscribe<glint::uwb_range_t>("UWB_RANGE", [&](const glint::uwb_range_t&, const std::string&) { ++ranges; }, 10);
  EXPECT_EQ(bus.run(), 1);
  EXPECT_EQ(ranges, 4);
  EXPECT_EQ(bus.stats().corrupt_records, corrupt);
  EXPECT_GT(bus.stats().truncated_tail_bytes, 0);
  EXPECT_LT(bus.stats().truncated_tail_bytes, static_cast<int64_t>(record_bytes));
}

TEST(LogReader, EmptyAndTinyFilesEndCleanly) {
  const std::string empty = tempPath("empty.lcmlog");
  std::ofstream(empty, std::ios::binary) << "";
  EXPECT_TRUE(readAll(empty).empty());
  const std::string tiny = tempPath("tiny.lcmlog");
  std::ofstream(tiny, std::ios::binary) << "\xED\xA1\xDA\x01\x00";
  int64_t corrupt = 0;
  EXPECT_TRUE(readAll(tiny, &corrupt).empty());
}

// A flipped byte in a channel name: the record is damaged (its lengths are no longer to be
// trusted either) and counted, the rest is read; no report ever prints a non-ASCII channel.
TEST(LogReader, ChannelNameThatIsNotPrintableIsACorruptRecord) {
  const std::string good = writeLog("channel.lcmlog", 6);
  std::string bytes = fileBytes(good);
  const auto records = readAll(good);
  ASSERT_EQ(records.size(), 7u);
  bytes[28 + 2] = '\xBA';  // the first record's channel
  const std::string path = tempPath("channel_bad.lcmlog");
  std::ofstream(path, std::ios::binary) << bytes;
  int64_t corrupt = 0;
  const auto got = readAll(path, &corrupt);
  EXPECT_EQ(got.size(), 6u);
  EXPECT_EQ(corrupt, 1);
  for (const auto& r : got)
    for (const char c : r.channel) EXPECT_TRUE(c > ' ' && c < 0x7F) << r.channel;
}

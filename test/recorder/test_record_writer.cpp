// The recorder's writer: order kept, every message either recorded or counted, rotation by size
// and by time, the disk full (/dev/full) stops the recording cleanly and counts the rest; and the
// kernel drop table parsed from /proc/net/udp's layout.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "recorder/record_writer.hpp"
#include "recorder/socket_drops.hpp"
#include "runtime/log_file.hpp"

namespace fs = std::filesystem;
using glint::recorder::RecorderConfig;
using glint::recorder::RecordWriter;

namespace {

std::string tempPath(const std::string& name) {
  const std::string dir = ::testing::TempDir() + "/glint_record_" + std::to_string(getpid());
  fs::create_directories(dir);
  return dir + "/" + name;
}

std::vector<glint::runtime::LogRecord> readAll(const std::string& path) {
  glint::runtime::LogReader reader(path);
  std::vector<glint::runtime::LogRecord> out;
  glint::runtime::LogRecord r;
  while (reader.next(&r)) out.push_back(r);
  return out;
}

std::vector<uint8_t> payload(int k, std::size_t size) {
  std::vector<uint8_t> p(size);
  for (std::size_t i = 0; i < size; ++i) p[i] = static_cast<uint8_t>(k * 31 + static_cast<int>(i));
  return p;
}

}  // namespace

TEST(RecordWriter, EveryMessageInOrderWithItsTimeAndBytes) {
  const std::string path = tempPath("order.lcmlog");
  RecorderConfig cfg;
  cfg.path = path;
  {
    RecordWriter w(cfg);
    for (int k = 0; k < 20000; ++k) {
      const auto p = payload(k, 16 + k % 200);
      w.push(1000 + k, "CH_" + std::to_string(k % 7), p.data(), static_cast<uint32_t>(p.size()));
    }
    w.stop();
    const auto c = w.counts();
    EXPECT_EQ(c.received, 20000);
    EXPECT_EQ(c.recorded, 20000);
    EXPECT_EQ(c.dropped(), 0);
    EXPECT_EQ(c.bytes, static_cast<int64_t>(fs::file_size(path)));
    EXPECT_TRUE(w.stoppedWhy().empty());
  }
  const auto records = readAll(path);
  ASSERT_EQ(records.size(), 20000u);
  for (int k = 0; k < 20000; ++k) {
    ASSERT_EQ(records[k].timestamp_us, 1000 + k);
    ASSERT_EQ(records[k].channel, "CH_" + std::to_string(k % 7));
    ASSERT_EQ(records[k].data, payload(k, 16 + k % 200)) << k;
  }
}

TEST(RecordWriter, AFullQueueCountsWhatItRefusedAndRecordsTheRest) {
  RecorderConfig cfg;
  cfg.path = tempPath("full_queue.lcmlog");
  cfg.max_queue_bytes = 4096;  // a few messages of 1000 bytes
  RecordWriter w(cfg);
  const auto p = payload(1, 1000);
  for (int k = 0; k < 5000; ++k) w.push(k, "BIG", p.data(), static_cast<uint32_t>(p.size()));
  w.stop();
  const auto c = w.counts();
  EXPECT_EQ(c.received, 5000);
  EXPECT_GT(c.dropped_queue_full, 0);
  EXPECT_LE(c.queue_peak_bytes, 4096);
  EXPECT_EQ(c.recorded + c.dropped_queue_full, 5000);
  EXPECT_EQ(static_cast<int64_t>(readAll(cfg.path).size()), c.recorded);
}

TEST(RecordWriter, RotatesBySizeAndByTimeAndLosesNothingAcrossFiles) {
  RecorderConfig by_size;
  by_size.path = tempPath("size.lcmlog");
  by_size.max_file_bytes = 100000;
  RecorderConfig by_time;
  by_time.path = tempPath("time.lcmlog");
  by_time.max_file_s = 1.0;
  for (const RecorderConfig& cfg : {by_size, by_time}) {
    RecordWriter w(cfg);
    for (int k = 0; k < 3000; ++k) {  // 3000 x ~160 B, 10 ms apart: ~480 kB over 30 s
      const auto p = payload(k, 120);
      w.push(int64_t{10000} * k, "R", p.data(), static_cast<uint32_t>(p.size()));
    }
    w.stop();
    const auto files = w.files();
    const bool sized = cfg.max_file_bytes > 0;
    EXPECT_EQ(files.size(), sized ? 5u : 30u) << cfg.path;
    EXPECT_EQ(files[1], RecordWriter::filePath(cfg.path, 1));
    std::size_t total = 0;
    int64_t next = 0;
    for (const auto& f : files) {
      if (sized) {
        EXPECT_LE(fs::file_size(f), 100000u) << f;
      }
      const auto records = readAll(f);
      if (!sized) {
        EXPECT_EQ(records.size(), 100u) << f;  // one second of records per file
      }
      for (const auto& r : records) EXPECT_EQ(r.timestamp_us, int64_t{10000} * next++);
      total += records.size();
    }
    EXPECT_EQ(total, 3000u);
    EXPECT_EQ(w.counts().recorded, 3000);
  }
  EXPECT_EQ(RecordWriter::filePath("/a/b/swarm.lcmlog", 12), "/a/b/swarm.0012.lcmlog");
}

TEST(RecordWriter, TheDiskFullStopsTheRecordingAndCountsEveryLaterMessage) {
  RecorderConfig cfg;
  cfg.path = "/dev/full";  // every write: ENOSPC
  RecordWriter w(cfg);
  const auto p = payload(3, 100);
  for (int k = 0; k < 200; ++k) w.push(k, "X", p.data(), static_cast<uint32_t>(p.size()));
  for (int wait = 0; wait < 200 && w.recording(); ++wait) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  EXPECT_FALSE(w.recording());
  for (int k = 0; k < 50; ++k) w.push(k, "X", p.data(), static_cast<uint32_t>(p.size()));
  w.stop();
  const auto c = w.counts();
  EXPECT_NE(w.stoppedWhy().find("disk full"), std::string::npos) << w.stoppedWhy();
  EXPECT_EQ(c.received, 250);
  EXPECT_EQ(c.recorded + c.dropped(), 250);
  EXPECT_EQ(c.recorded, 0);
}

TEST(RecordWriter, AnUnwritableFileIsAClearErrorAtStart) {
  RecorderConfig cfg;
  cfg.path = "/nonexistent-dir/x.lcmlog";
  try {
    RecordWriter w(cfg);
    FAIL() << "opened " << cfg.path;
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir/x.lcmlog"), std::string::npos) << e.what();
  }
}

TEST(SocketDrops, TheDropsColumnOfOurSocketsOnly) {
  const std::string table =
      "   sl  local_address rem_address   st tx_queue rx_queue tr tm->when retrnsmt   uid  timeout inode ref pointer drops\n"
      " 1234: 00000000:1DF3 00000000:0000 07 00000000:00000000 00:00000000 00000000     0        0 5001 2 0000000000000000 17\n"
      " 1235: 00000000:1DF3 00000000:0000 07 00000000:00000000 00:00000000 00000000     0        0 5002 2 0000000000000000 4\n"
      " 1236: 00000000:1DF3 00000000:0000 07 00000000:00000000 00:00000000 00000000     0        0 9999 2 0000000000000000 1000\n"
      " garbage line\n"
      " 1237: 00000000:1DF3 00000000:0000 07 00000000:00000000 00:00000000 00000000     0        0 5003 2 0000000000000000 -5\n";
  EXPECT_EQ(glint::recorder::udpDropsFromTable(table, {5001, 5002, 5003}), 21);
  EXPECT_EQ(glint::recorder::udpDropsFromTable(table, {}), 0);
  EXPECT_GE(glint::recorder::ownUdpReceiveDrops(), 0);  // this machine's /proc
}

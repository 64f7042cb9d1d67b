// Joining a run's recordings (recorder/log_join.hpp): every record once, in the order received,
// duplicates (the swarm bus recorded on two hosts) once, a corrupt region skipped and counted.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "recorder/log_join.hpp"
#include "runtime/log_file.hpp"

namespace fs = std::filesystem;

namespace {
std::string tempPath(const std::string& name) { return (fs::path(::testing::TempDir()) / ("join_" + name)).string(); }

void writeLog(const std::string& path, const std::vector<std::pair<int64_t, std::string>>& records) {
  glint::runtime::LogWriter w(path);
  for (const auto& [t, channel] : records) {
    const std::string payload = channel + "@" + std::to_string(t);
    w.write(t, channel, payload.data(), static_cast<uint32_t>(payload.size()));
  }
  ASSERT_TRUE(w.sync());
}

std::vector<std::pair<int64_t, std::string>> readAll(const std::string& path) {
  glint::runtime::LogReader r(path);
  std::vector<std::pair<int64_t, std::string>> out;
  glint::runtime::LogRecord rec;
  while (r.next(&rec)) out.emplace_back(rec.timestamp_us, rec.channel);
  return out;
}
}  // namespace

TEST(LogJoin, InterleavesByReceiveTimeAndWritesDuplicatesOnce) {
  const std::string ground = tempPath("ground.lcmlog"), air = tempPath("air.lcmlog"), out = tempPath("out.lcmlog");
  writeLog(ground, {{100, "AGENT_STATE_1"}, {300, "POSE_SUMMARY_1"}, {500, "AGENT_STATE_1"}});
  writeLog(air, {{100, "AGENT_STATE_1"}, {200, "REL_POSE_1"}, {400, "REL_POSE_1"}, {600, "REL_POSE_1"}});
  const auto c = glint::recorder::joinLogs({ground, air}, out);
  EXPECT_EQ(c.written, 6);
  EXPECT_EQ(c.duplicates, 1);  // AGENT_STATE_1 at 100 was in both
  EXPECT_EQ(c.read, (std::vector<int64_t>{3, 4}));
  const auto joined = readAll(out);
  ASSERT_EQ(joined.size(), 6u);
  for (std::size_t k = 1; k < joined.size(); ++k) EXPECT_LE(joined[k - 1].first, joined[k].first);
  EXPECT_EQ(joined[1].second, "REL_POSE_1");
  EXPECT_EQ(joined[5].second, "REL_POSE_1");
}

TEST(LogJoin, SkipsAndCountsACorruptRegion) {
  const std::string a = tempPath("a.lcmlog"), b = tempPath("b.lcmlog"), out = tempPath("out2.lcmlog");
  writeLog(a, {{10, "X"}, {20, "Y"}, {30, "Z"}});
  writeLog(b, {{15, "W"}});
  {  // garble the second record's sync word
    std::fstream f(a, std::ios::in | std::ios::out | std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(f)), {});
    const auto second = bytes.find("\xED\xA1\xDA\x01", 4);
    ASSERT_NE(second, std::string::npos);
    f.seekp(static_cast<std::streamoff>(second));
    f.write("\0\0\0\0", 4);
  }
  const auto c = glint::recorder::joinLogs({a, b}, out);
  EXPECT_EQ(c.corrupt[0], 1);
  EXPECT_EQ(c.written, 3);  // X, W, Z: Y lost with its header
  EXPECT_THROW(glint::recorder::joinLogs({tempPath("missing.lcmlog")}, out), std::runtime_error);
}

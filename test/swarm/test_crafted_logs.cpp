// Crafted logs against the log readers, glint-eval and glint-replay (the binaries): a record
// whose data length claims 2 GB, 30 % of every payload's bytes flipped, 200 flipped bytes
// anywhere, and intact records holding the 112-byte messages with inflated counts. Each must end
// without a crash, with a bounded peak RSS (measured on the child), a message saying how much
// was skipped and exit 3 — or exit 0 with --tolerate-corrupt. The clean log exits 0. A log whose
// last record is cut off (a logger killed mid-write) is a truncated tail: a warning, exit 0; the
// same cut in the middle is corruption.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <glint/agent_state_t.hpp>
#include <glint/formation_t.hpp>
#include <glint/relative_poses_t.hpp>
#include <glint/truth_t.hpp>

#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

extern char** environ;

namespace fs = std::filesystem;

namespace {

constexpr int64_t kT0 = 1'700'000'000'000'000;

struct Record {
  int64_t timestamp_us;
  std::string channel;
  std::vector<uint8_t> data;
};

template <class Msg>
std::vector<uint8_t> encode(const Msg& msg) {
  std::vector<uint8_t> b(static_cast<std::size_t>(msg.getEncodedSize()));
  msg.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}

// 20 s of a two-aircraft run: TRUTH at 50 Hz, AGENT_STATE_<i> and REL_POSE_<i> at 10 Hz,
// FORMATION at 1 Hz.
std::vector<Record> cleanRun() {
  std::vector<Record> out;
  for (int m = 0; m <= 1000; ++m) {
    const int64_t t = kT0 + 20'000LL * m;
    const double t_s = 0.02 * m;
    glint::truth_t truth{};
    truth.utime = t;
    truth.sender_id = -1;
    truth.num_agents = 2;
    truth.agent_id = {0, 1};
    truth.position_m = {{0.1 * t_s, 0, 1}, {0.1 * t_s + 2, 0, 1}};
    truth.vel_mps = {{0.1, 0, 0}, {0.1, 0, 0}};
    truth.yaw_rad = {0, 0};
    truth.frame_yaw_rad = {0, 0};
    out.push_back({t, "TRUTH", encode(truth)});
    if (m % 50 == 0) {
      glint::formation_t f{};
      f.utime = t;
      f.sender_id = -1;
      f.leader_id = 0;
      f.num_agents = 2;
      f.agent_id = {0, 1};
      f.offset_m = {{0, 0, 0}, {2, 0, 0}};
      out.push_back({t, "FORMATION", encode(f)});
    }
    if (m % 5 == 0) {
      for (int i = 0; i < 2; ++i) {
        glint::agent_state_t a{};
        a.utime = t;
        a.sender_id = i;
        a.vel_mps[0] = 0.1;
        a.height_m = 1.0;
        a.num_ranges = 1;
        a.ranges.resize(1);
        a.ranges[0].age_us = 1000;
        a.ranges[0].initiator_id = 0;
        a.ranges[0].responder_id = 1;
        a.ranges[0].range_mm = 2000;
        a.ranges[0].initiator_tag = a.ranges[0].responder_tag = -1;
        out.push_back({t, "AGENT_STATE_" + std::to_string(i), encode(a)});
        glint::relative_poses_t rp{};
        rp.utime = t;
        rp.sender_id = i;
        rp.num_poses = 1;
        rp.poses.resize(1);
        rp.poses[0].utime = t;
        rp.poses[0].sender_id = i;
        rp.poses[0].target_id = 1 - i;
        rp.poses[0].source = glint::relative_pose_t::SOURCE_UWB;
        rp.poses[0].valid = true;
        rp.poses[0].position_m[0] = i == 0 ? 2.0 : -2.0;
        out.push_back({t, "REL_POSE_" + std::to_string(i), encode(rp)});
      }
    }
  }
  return out;
}

void be(std::string& s, uint64_t v, int bytes) {
  for (int k = bytes - 1; k >= 0; --k) s.push_back(static_cast<char>(v >> (8 * k)));
}

// The lcm-logger format; offsets[k] is where record k starts.
std::string serialize(const std::vector<Record>& records, std::vector<std::size_t>* offsets = nullptr) {
  std::string s;
  int64_t n = 0;
  for (const auto& r : records) {
    if (offsets) offsets->push_back(s.size());
    be(s, 0xEDA1DA01u, 4);
    be(s, static_cast<uint64_t>(n++), 8);
    be(s, static_cast<uint64_t>(r.timestamp_us), 8);
    be(s, r.channel.size(), 4);
    be(s, r.data.size(), 4);
    s += r.channel;
    s.append(reinterpret_cast<const char*>(r.data.data()), r.data.size());
  }
  return s;
}

fs::path dir() {
  static const fs::path d = fs::temp_directory_path() / ("glint_crafted_logs_" + std::to_string(getpid()));
  fs::create_directories(d);
  return d;
}

fs::path writeFile(const std::string& name, const std::string& bytes) {
  const fs::path p = dir() / name;
  std::ofstream(p, std::ios::binary) << bytes;
  return p;
}

struct Outcome {
  int exit_code = -1;  // -1: killed by a signal
  int signal = 0;
  double peak_rss_mb = 0;
  std::string err;
};

Outcome run(const std::vector<std::string>& args) {
  const fs::path err_path = dir() / "stderr.txt";
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = -1;
  Outcome o;
  if (posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ) != 0) return o;
  posix_spawn_file_actions_destroy(&actions);
  int status = 0;
  rusage ru{};
  wait4(pid, &status, 0, &ru);
  o.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  o.signal = WIFSIGNALED(status) ? WTERMSIG(status) : 0;
  o.peak_rss_mb = ru.ru_maxrss / 1024.0;
  std::ifstream in(err_path);
  std::stringstream ss;
  ss << in.rdbuf();
  o.err = ss.str();
  return o;
}

const std::string kBin = GLINT_BIN_DIR;
constexpr double kMaxRssMb = 300;  // the unbounded readers ate 4-8 GB on these logs

Outcome eval(const fs::path& log, bool tolerate) {
  std::vector<std::string> a{kBin + "/glint-eval", log.string(), "--out", (dir() / "eval").string(), "--no-plots"};
  if (tolerate) a.push_back("--tolerate-corrupt");
  return run(a);
}
Outcome replay(const fs::path& log, bool tolerate) {
  std::vector<std::string> a{kBin + "/glint-replay", log.string(), "--out", (dir() / "replay.lcmlog").string(),
                             "--controllers", "--quiet"};
  if (tolerate) a.push_back("--tolerate-corrupt");
  return run(a);
}

// Both tools on a damaged log: exit 3 with the counts said, 0 when tolerated, never a crash.
void expectSkippedAndSaid(const fs::path& log) {
  for (bool tolerate : {false, true}) {
    const Outcome e = eval(log, tolerate);
    EXPECT_EQ(e.signal, 0) << "glint-eval crashed on " << log;
    EXPECT_EQ(e.exit_code, tolerate ? 0 : 3) << log << ": " << e.err;
    EXPECT_NE(e.err.find("corrupt records"), std::string::npos) << e.err;
    EXPECT_LT(e.peak_rss_mb, kMaxRssMb) << "glint-eval";
    const Outcome r = replay(log, tolerate);
    EXPECT_EQ(r.signal, 0) << "glint-replay crashed on " << log;
    EXPECT_EQ(r.exit_code, tolerate ? 0 : 3) << log << ": " << r.err;
    if (!tolerate) {
      EXPECT_NE(r.err.find("undecodable messages"), std::string::npos) << r.err;
    }
    EXPECT_LT(r.peak_rss_mb, kMaxRssMb) << "glint-replay";
    std::printf("[ crafted  ] %s%s: glint-eval exit %d (%.0f MB), glint-replay exit %d (%.0f MB)\n",
                log.filename().c_str(), tolerate ? " --tolerate-corrupt" : "", e.exit_code, e.peak_rss_mb,
                r.exit_code, r.peak_rss_mb);
  }
}

TEST(CraftedLogs, CleanLogExitsZero) {
  const fs::path log = writeFile("clean.lcmlog", serialize(cleanRun()));
  const Outcome e = eval(log, false);
  EXPECT_EQ(e.exit_code, 0) << e.err;
  EXPECT_EQ(e.err.find("skipped"), std::string::npos) << e.err;
  const Outcome r = replay(log, false);
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

TEST(CraftedLogs, RecordClaiming2GB) {
  std::vector<std::size_t> offsets;
  std::string bytes = serialize(cleanRun(), &offsets);
  const std::size_t at = offsets[offsets.size() / 2] + 24;  // the data length of a record mid-log
  for (int k = 0; k < 4; ++k) bytes[at + k] = static_cast<char>(k == 0 ? 0x7F : 0xFF);
  expectSkippedAndSaid(writeFile("claims_2gb.lcmlog", bytes));
}

TEST(CraftedLogs, ThirtyPercentOfPayloadBytesFlipped) {
  std::mt19937_64 rng(30);
  auto records = cleanRun();
  for (auto& r : records)
    for (auto& b : r.data)
      if (rng() % 10 < 3) b ^= static_cast<uint8_t>(1 + rng() % 255);
  expectSkippedAndSaid(writeFile("flipped_30pct.lcmlog", serialize(records)));
}

TEST(CraftedLogs, TwoHundredFlippedBytes) {
  std::mt19937_64 rng(200);
  std::string bytes = serialize(cleanRun());
  for (int k = 0; k < 200; ++k) bytes[rng() % bytes.size()] ^= static_cast<char>(1 + rng() % 255);
  const fs::path log = writeFile("flipped_200.lcmlog", bytes);
  expectSkippedAndSaid(log);
}

TEST(CraftedLogs, InflatedCountsInIntactRecords) {
  auto records = cleanRun();
  auto hostile = [](int64_t hash, std::size_t count_at, int32_t count) {
    std::vector<uint8_t> b(112, 0);
    for (int k = 0; k < 8; ++k) b[k] = static_cast<uint8_t>(static_cast<uint64_t>(hash) >> (56 - 8 * k));
    for (int k = 0; k < 4; ++k) b[count_at + k] = static_cast<uint8_t>(static_cast<uint32_t>(count) >> (24 - 8 * k));
    return b;
  };
  const int64_t t = kT0 + 5'000'000;
  records.insert(records.begin() + 300, {t, "FORMATION", hostile(glint::formation_t::getHash(), 24, 1 << 29)});
  records.insert(records.begin() + 301, {t, "TRUTH", hostile(glint::truth_t::getHash(), 20, 1 << 29)});
  records.insert(records.begin() + 302, {t, "AGENT_STATE_1", hostile(glint::agent_state_t::getHash(), 68, 20'000'000)});
  const fs::path log = writeFile("inflated_counts.lcmlog", serialize(records));
  for (bool tolerate : {false, true}) {
    const Outcome e = eval(log, tolerate);
    EXPECT_EQ(e.signal, 0);
    EXPECT_EQ(e.exit_code, tolerate ? 0 : 3) << e.err;
    EXPECT_NE(e.err.find("0 corrupt records and 2 undecodable messages"), std::string::npos) << e.err;  // TRUTH, FORMATION
    EXPECT_LT(e.peak_rss_mb, kMaxRssMb);
    const Outcome r = replay(log, tolerate);
    EXPECT_EQ(r.signal, 0);
    EXPECT_EQ(r.exit_code, tolerate ? 0 : 3) << r.err;
    EXPECT_LT(r.peak_rss_mb, kMaxRssMb);
  }
}

nlohmann::json summary() {
  std::ifstream in(dir() / "eval" / "summary.json");
  return nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
}

// A logger killed mid-write leaves its last record cut off: inside the header, the channel name
// or the payload. Both tools read everything before it, warn, and exit 0; summary.json says how
// many bytes were cut off and counts no corrupt record.
TEST(CraftedLogs, CutOffLastRecordIsATruncatedTail) {
  std::vector<std::size_t> offsets;
  const std::string bytes = serialize(cleanRun(), &offsets);
  const std::size_t last = offsets.back(), last_size = bytes.size() - last;
  ASSERT_GT(last_size, 40u);
  ASSERT_EQ(eval(writeFile("whole.lcmlog", bytes), false).exit_code, 0);
  const auto whole = summary();
  for (const std::size_t keep : {std::size_t{3}, std::size_t{17}, std::size_t{30}, last_size - 1}) {
    const fs::path log = writeFile("cut.lcmlog", bytes.substr(0, last + keep));
    const Outcome e = eval(log, false);
    EXPECT_EQ(e.signal, 0);
    EXPECT_EQ(e.exit_code, 0) << "cut " << keep << " bytes into the last record: " << e.err;
    EXPECT_NE(e.err.find("ends with a truncated record (" + std::to_string(keep) + " bytes"), std::string::npos)
        << e.err;
    const auto s = summary();
    ASSERT_TRUE(s.is_object());
    EXPECT_EQ(s["truncated_tail_bytes"], keep);
    EXPECT_EQ(s["corrupt_log_records"], 0);
    // Every record before the cut is read: the last one (a REL_POSE_1) alone is missing.
    EXPECT_EQ(s["messages"]["REL_POSE_1"].get<int>(), whole["messages"]["REL_POSE_1"].get<int>() - 1);
    EXPECT_EQ(s["messages"]["TRUTH"], whole["messages"]["TRUTH"]);
    const Outcome r = replay(log, false);
    EXPECT_EQ(r.signal, 0);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("ends with a truncated record"), std::string::npos) << r.err;
  }
  EXPECT_EQ(whole["truncated_tail_bytes"], 0);
}

// The same cut record with intact records after it is damage in the middle: exit 3 (0 tolerated).
TEST(CraftedLogs, CutRecordInTheMiddleIsCorruption) {
  std::vector<std::size_t> offsets;
  const std::string bytes = serialize(cleanRun(), &offsets);
  const std::size_t k = offsets.size() / 2, cut_at = offsets[k] + (offsets[k + 1] - offsets[k]) / 2;
  const fs::path log = writeFile("cut_middle.lcmlog", bytes.substr(0, cut_at) + bytes.substr(offsets[k + 1]));
  expectSkippedAndSaid(log);
  ASSERT_EQ(eval(log, false).exit_code, 3);
  const auto s = summary();
  EXPECT_EQ(s["corrupt_log_records"], 1);
  EXPECT_EQ(s["truncated_tail_bytes"], 0);
  // Garbage shorter than a header at the end (not the start of a record) is damage too.
  const fs::path junk = writeFile("junk_tail.lcmlog", bytes + std::string("\x13\x37junk", 6));
  EXPECT_EQ(eval(junk, false).exit_code, 3);
  EXPECT_EQ(summary()["corrupt_log_records"], 1);
}

}  // namespace

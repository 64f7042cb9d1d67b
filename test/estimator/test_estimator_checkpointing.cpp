// EstimatorProcess's warm restart (estimator/estimator_checkpointing.cpp) over a memq:// bus, in
// one process: the checkpoint written on the first own broadcast and then once per period of
// message time (only on own broadcasts), the period grown with the checkpoint's size; a
// checkpoint found at start resumed when the first message is at most checkpoint_max_age_s after
// it, refused when older, from the future or corrupt (then the estimator bootstraps, still
// marked restarted, and the next checkpoint replaces the bad file); no folder to write in costs
// the checkpoint, never the estimates.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <glint/agent_state_t.hpp>
#include <glint/relative_poses_t.hpp>

#include "estimator/checkpoint.hpp"
#include "estimator/estimator_process.hpp"
#include "runtime/bus.hpp"

namespace fs = std::filesystem;
namespace ge = glint::estimator;
using glint::runtime::LcmBus;

namespace {

constexpr int kSelf = 2;

fs::path freshDir(const std::string& name) {
  const fs::path d = fs::path(::testing::TempDir()) / ("glint_ckpt_" + std::to_string(getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

glint::agent_state_t stateOf(int id, int64_t utime) {
  glint::agent_state_t s{};
  s.utime = utime;
  s.sender_id = id;
  s.height_m = 1.0f;
  return s;
}

void deliver(LcmBus& bus, int id, int64_t utime) {
  bus.publish("AGENT_STATE_" + std::to_string(id), stateOf(id, utime));
  while (bus.spinOnce(0) > 0) {
  }
}

// The utime of the checkpoint in dir (-1: none readable).
int64_t checkpointUtime(const fs::path& dir) {
  std::string why;
  const auto w = ge::readCheckpoint(ge::checkpointPath(dir.string(), kSelf), kSelf, &why);
  return w ? w->utime : -1;
}

ge::EstimatorSettings settingsIn(const fs::path& dir) {
  ge::EstimatorSettings s;
  s.checkpoint_dir = dir.string();
  s.checkpoint_period_s = 0.5;
  s.checkpoint_max_age_s = 5.0;
  return s;
}

// A checkpoint of aircraft 2 at 2 s: its own and neighbour 1's velocity tracks over 1..2 s, and
// neighbour 1's joint solution (what SwarmEstimator::warmStart applies).
ge::WarmState warmState() {
  ge::WarmState w;
  w.self_id = kSelf;
  w.utime = 2'000'000;
  for (int id : {1, kSelf}) {
    ge::WarmTrack t{id, {}};
    for (int k = 0; k < 10; ++k)
      t.segments.push_back(ge::WarmSegment{1'000'000 + k * 100'000, 1'100'000 + k * 100'000, Eigen::Vector3d(0.1, 0, 0), 1.0});
    w.tracks.push_back(t);
  }
  w.neighbours.push_back(ge::WarmNeighbour{1, 1'500'000, Eigen::Vector3d(1, 0, 0), 0.0, Eigen::Vector2d::Zero()});
  return w;
}

const ge::SwarmEstimator& swarmOf(const ge::EstimatorProcess& p) { return p.node().localizer().uwb().swarm(); }

}  // namespace

TEST(EstimatorCheckpointing, WrittenOnTheFirstOwnBroadcastThenOncePerPeriod) {
  for (const double period_s : {0.5, 1.0}) {
    const fs::path dir = freshDir("period");
    ge::EstimatorSettings settings = settingsIn(dir);
    settings.checkpoint_period_s = period_s;
    LcmBus bus("memq://");
    ge::EstimatorProcess process(bus, kSelf, settings);
    EXPECT_FALSE(swarmOf(process).resuming());  // an empty folder: a cold start, not a restart
    EXPECT_EQ(checkpointUtime(dir), -1);
    std::vector<int64_t> written;
    for (int k = 0; k <= 30; ++k) {
      deliver(bus, kSelf, 10'000'000 + 100'000LL * k);  // own states at 10 Hz, 10..13 s
      const int64_t u = checkpointUtime(dir);
      if (written.empty() || written.back() != u) written.push_back(u);
    }
    std::vector<int64_t> expected;
    const int64_t period_us = static_cast<int64_t>(period_s * 1e6);
    for (int64_t u = 10'000'000; u <= 13'000'000; u += period_us) expected.push_back(u);
    EXPECT_EQ(written, expected) << "period " << period_s << " s";
    // A neighbour's state is no own broadcast: no checkpoint from it, even past the period.
    deliver(bus, 3, 13'000'000 + period_us + 100'000);
    EXPECT_EQ(checkpointUtime(dir), 13'000'000);
  }
}

// A large state (many ranges in the joint window): the period grows to the checkpoint's bytes
// over 800 kB per second of message time, capped at half the oldest age a resume accepts.
TEST(EstimatorCheckpointing, ThePeriodGrowsWithTheCheckpointsSize) {
  const fs::path dir = freshDir("size");
  const ge::EstimatorSettings settings = settingsIn(dir);
  LcmBus bus("memq://");
  ge::EstimatorProcess process(bus, kSelf, settings);
  const std::string path = ge::checkpointPath(dir.string(), kSelf);
  int64_t last_write = -1;
  std::uintmax_t last_bytes = 0;
  int writes = 0, longer = 0;
  for (int k = 0; k <= 80; ++k) {  // 8 s of own states, each with 400 ranges to four neighbours
    const int64_t utime = 10'000'000 + 100'000LL * k;
    glint::agent_state_t s = stateOf(kSelf, utime);
    for (int r = 0; r < 400; ++r) {
      glint::carried_range_t c{};
      c.age_us = 99'000 - 240 * r;  // spread over the broadcast period
      c.initiator_id = kSelf;
      c.responder_id = static_cast<int16_t>(1 + r % 4);
      c.range_mm = 5000 + r;
      c.initiator_tag = c.responder_tag = -1;
      s.ranges.push_back(c);
    }
    s.num_ranges = static_cast<int32_t>(s.ranges.size());
    bus.publish("AGENT_STATE_2", s);
    while (bus.spinOnce(0) > 0) {
    }
    const int64_t u = checkpointUtime(dir);
    if (u == last_write) continue;
    ASSERT_EQ(u, utime);
    if (last_write >= 0) {
      // Written at the first own broadcast at least the period after the last one.
      const double period_s = std::max(0.5, std::min(static_cast<double>(last_bytes) / 800e3, 2.5));
      EXPECT_GE(utime - last_write, static_cast<int64_t>(period_s * 1e6)) << "write " << writes;
      EXPECT_LT(utime - last_write - 100'000, static_cast<int64_t>(period_s * 1e6)) << "write " << writes;
      if (period_s > 0.5) ++longer;
    }
    last_write = u;
    last_bytes = fs::file_size(path);
    ++writes;
  }
  std::printf("checkpoints: %d written, the last %ju bytes, %d after a period over 0.5 s\n", writes, last_bytes, longer);
  EXPECT_GT(longer, 0) << "the state never grew past 400 kB: the size rule is untested";
}

TEST(EstimatorCheckpointing, AFreshCheckpointIsResumedOnTheFirstMessage) {
  const fs::path dir = freshDir("fresh");
  std::string why;
  ASSERT_TRUE(ge::writeCheckpoint(ge::checkpointPath(dir.string(), kSelf), warmState(), &why)) << why;
  LcmBus bus("memq://");
  ge::EstimatorProcess process(bus, kSelf, settingsIn(dir));
  EXPECT_TRUE(swarmOf(process).resuming());  // a checkpoint in the folder: a restart within the run
  EXPECT_EQ(swarmOf(process).warmStartsApplied(), 0);  // judged on the first message, not before
  deliver(bus, kSelf, 2'100'000);  // 0.1 s after the checkpoint
  EXPECT_EQ(swarmOf(process).warmStartsApplied(), 1);
  EXPECT_EQ(checkpointUtime(dir), 2'100'000);  // and its own checkpoint replaces it
}

TEST(EstimatorCheckpointing, OldFutureOrForeignCheckpointsBootstrapCold) {
  struct Case {
    const char* what;
    int64_t first_utime;
    int checkpoint_self;
  };
  for (const Case c : {Case{"5.5 s old, over the 5 s allowed", 7'500'000, kSelf},
                       Case{"1 s in the future", 1'000'000, kSelf},
                       Case{"another aircraft's", 2'100'000, kSelf + 1}}) {
    const fs::path dir = freshDir("refused");
    ge::WarmState w = warmState();
    w.self_id = c.checkpoint_self;
    std::string why;
    ASSERT_TRUE(ge::writeCheckpoint(ge::checkpointPath(dir.string(), kSelf), w, &why)) << why;
    LcmBus bus("memq://");
    ge::EstimatorProcess process(bus, kSelf, settingsIn(dir));
    EXPECT_TRUE(swarmOf(process).resuming()) << c.what;  // restarted all the same
    deliver(bus, kSelf, c.first_utime);
    EXPECT_EQ(swarmOf(process).warmStartsApplied(), 0) << c.what;
    EXPECT_EQ(checkpointUtime(dir), c.first_utime) << c.what;
  }
  // 4.9 s old is still resumed: the limit is the settings'.
  const fs::path dir = freshDir("limit");
  std::string why;
  ASSERT_TRUE(ge::writeCheckpoint(ge::checkpointPath(dir.string(), kSelf), warmState(), &why)) << why;
  LcmBus bus("memq://");
  ge::EstimatorProcess process(bus, kSelf, settingsIn(dir));
  deliver(bus, kSelf, 6'900'000);
  EXPECT_EQ(swarmOf(process).warmStartsApplied(), 1);
}

TEST(EstimatorCheckpointing, ACorruptCheckpointIsRefusedAndReplaced) {
  const fs::path dir = freshDir("corrupt");
  const std::string path = ge::checkpointPath(dir.string(), kSelf);
  std::string bytes = ge::encodeCheckpoint(warmState());
  bytes[bytes.size() / 2] ^= 0x20;  // one flipped bit in the payload: the checksum fails
  std::ofstream(path, std::ios::binary) << bytes;
  std::string why;
  ASSERT_FALSE(ge::readCheckpoint(path, kSelf, &why).has_value());
  LcmBus bus("memq://");
  ge::EstimatorProcess process(bus, kSelf, settingsIn(dir));
  EXPECT_TRUE(swarmOf(process).resuming());
  deliver(bus, kSelf, 2'100'000);
  EXPECT_EQ(swarmOf(process).warmStartsApplied(), 0);
  EXPECT_EQ(checkpointUtime(dir), 2'100'000);
}

TEST(EstimatorCheckpointing, NoFolderToWriteInCostsTheCheckpointNotTheEstimates) {
  const fs::path dir = freshDir("blocked");
  const fs::path blocker = dir / "not-a-folder";
  std::ofstream(blocker) << "a file where the folder should be";
  LcmBus bus("memq://");
  int published = 0;
  bus.subscribe<glint::relative_poses_t>(
      "REL_POSE_2", [&](const glint::relative_poses_t&, const std::string&) { ++published; }, 100);
  ge::EstimatorProcess process(bus, kSelf, settingsIn(blocker));
  for (int k = 0; k < 12; ++k) deliver(bus, kSelf, 1'000'000 + 100'000LL * k);
  EXPECT_EQ(published, 12);  // every own broadcast answered
  EXPECT_TRUE(fs::is_regular_file(blocker));
  EXPECT_FALSE(fs::exists(ge::checkpointPath(blocker.string(), kSelf)));
}

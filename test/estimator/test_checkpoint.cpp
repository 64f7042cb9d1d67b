// The estimator's checkpoint (estimator/checkpoint.hpp): an exact round trip; every corrupt,
// truncated, foreign, old or future checkpoint refused with its reason; atomic replacement (a
// reader racing a writer only ever sees a whole checkpoint, a writer killed mid-way leaves the
// old one).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include <nlohmann/json.hpp>

#include "estimator/checkpoint.hpp"

namespace fs = std::filesystem;
using namespace glint::estimator;

namespace {

WarmState sample(int self_id = 2, int64_t utime = 30'000'000) {
  WarmState w;
  w.self_id = self_id;
  w.utime = utime;
  for (int id : {0, 1, 3, 4}) {
    if (id == self_id) continue;
    w.neighbours.push_back(WarmNeighbour{id, utime - 100'000, Eigen::Vector3d(1.0 / 3 + id, -2.0 / 7, 0.1 * id),
                                         0.1 + id * 1.234567890123, Eigen::Vector2d(0.01 * id, -0.003)});
    if (id == 3) {  // one neighbour with a heading prior, the others without
      w.neighbours.back().heading_prior_yaw_rad = 1.0 / 7;
      w.neighbours.back().heading_prior_info_per_rad2 = 250.0 / 3;
      w.neighbours.back().heading_prior_utime = utime - 600'000;
    }
  }
  for (int id : {0, 1, 2, 3, 4}) {
    WarmTrack t{id, {}};
    for (int k = 0; k < 3; ++k)
      t.segments.push_back(WarmSegment{utime - (4 - k) * 100'000, utime - (3 - k) * 100'000,
                                       Eigen::Vector3d(0.1 * id, -0.2, std::sqrt(2.0) / 100), 1.0 + 0.01 * k});
    w.tracks.push_back(t);
  }
  w.ranges.push_back(WarmRange{utime - 150'000, 0, 2, -1, -1, 1.0 / 3});
  w.ranges.push_back(WarmRange{utime - 140'000, 1, 4, 0, 1, 2.5});  // between two antennas
  return w;
}

std::string refusal(const std::string& bytes, int self_id = 2) {
  std::string why;
  EXPECT_FALSE(decodeCheckpoint(bytes, self_id, &why).has_value()) << "accepted: " << bytes.substr(0, 200);
  return why;
}

// A checkpoint whose payload is `payload`, with a correct header (so only the payload's checks apply).
std::string withHeader(const std::string& payload) {
  // Take a valid encoding's checksum function by round-tripping through encode's format.
  uint64_t h = 1469598103934665603ULL;
  for (const unsigned char c : payload) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  char header[96];
  std::snprintf(header, sizeof(header), "GLINTCKPT 2 %zu %016llx\n", payload.size(), static_cast<unsigned long long>(h));
  return header + payload;
}

std::string payloadOf(const std::string& bytes) { return bytes.substr(bytes.find('\n') + 1); }

// The first `from` after `anchor` replaced (keys are sorted: "agents" comes before "neighbours").
std::string replacedAfter(std::string s, const std::string& anchor, const std::string& from, const std::string& to) {
  const size_t pos = s.find(from, s.find(anchor));
  EXPECT_NE(pos, std::string::npos) << from;
  if (pos != std::string::npos) s.replace(pos, from.size(), to);
  return s;
}

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  const size_t pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  if (pos != std::string::npos) s.replace(pos, from.size(), to);
  return s;
}

}  // namespace

TEST(Checkpoint, RoundTripIsExact) {
  const WarmState w = sample();
  std::string why;
  const auto back = decodeCheckpoint(encodeCheckpoint(w), 2, &why);
  ASSERT_TRUE(back) << why;
  EXPECT_EQ(back->self_id, 2);
  EXPECT_EQ(back->utime, w.utime);
  ASSERT_EQ(back->neighbours.size(), w.neighbours.size());
  for (size_t k = 0; k < w.neighbours.size(); ++k) {
    EXPECT_EQ(back->neighbours[k].id, w.neighbours[k].id);
    EXPECT_EQ(back->neighbours[k].utime, w.neighbours[k].utime);
    EXPECT_EQ(back->neighbours[k].p_m, w.neighbours[k].p_m);  // bit for bit
    EXPECT_EQ(back->neighbours[k].yaw_rad, w.neighbours[k].yaw_rad);
    EXPECT_EQ(back->neighbours[k].bias_mps, w.neighbours[k].bias_mps);
    EXPECT_EQ(back->neighbours[k].heading_prior_yaw_rad, w.neighbours[k].heading_prior_yaw_rad);
    EXPECT_EQ(back->neighbours[k].heading_prior_info_per_rad2, w.neighbours[k].heading_prior_info_per_rad2);
    EXPECT_EQ(back->neighbours[k].heading_prior_utime, w.neighbours[k].heading_prior_utime);
  }
  ASSERT_EQ(back->tracks.size(), 5u);
  ASSERT_EQ(back->tracks[4].segments.size(), 3u);
  EXPECT_EQ(back->tracks[4].segments[2].vel_mps, w.tracks[4].segments[2].vel_mps);
  EXPECT_EQ(back->tracks[4].segments[2].end_utime, w.tracks[4].segments[2].end_utime);
  EXPECT_EQ(back->tracks[4].segments[1].height_m, w.tracks[4].segments[1].height_m);
  ASSERT_EQ(back->ranges.size(), 2u);
  EXPECT_EQ(back->ranges[0].range_m, 1.0 / 3);
  EXPECT_EQ(back->ranges[1].id_hi, 4);
  EXPECT_EQ(back->ranges[1].tag_lo, 0);
  EXPECT_EQ(back->ranges[1].tag_hi, 1);
  EXPECT_EQ(back->ranges[0].tag_lo, -1);
}

// The payload is written as text, not through a JSON document: it must be the document the
// state makes, number for number (awkward values included), and read back bit for bit.
TEST(Checkpoint, PayloadIsTheStatesJsonDocument) {
  WarmState w = sample();
  w.neighbours[0].yaw_rad = 1e-4;  // spelled 1e-04 here, 0.0001 by json::dump: the same number
  w.neighbours[0].p_m = Eigen::Vector3d(-0.0, 987.125, 1e-300);
  w.tracks[0].segments[0].height_m = 2.0;  // whole: still a real
  w.ranges[0].range_m = 0.1 + 0.2;
  const std::string bytes = encodeCheckpoint(w);
  const nlohmann::json got = nlohmann::json::parse(bytes.substr(bytes.find('\n') + 1));
  nlohmann::json want;
  want["self_id"] = w.self_id;
  want["utime"] = w.utime;
  want["neighbours"] = nlohmann::json::array();
  for (const auto& n : w.neighbours) {
    nlohmann::json nj = {{"id", n.id}, {"utime", n.utime}, {"p_m", {n.p_m.x(), n.p_m.y(), n.p_m.z()}},
                         {"yaw_rad", n.yaw_rad}, {"bias_mps", {n.bias_mps.x(), n.bias_mps.y()}}};
    if (n.heading_prior_info_per_rad2 > 0)
      nj["heading_prior"] = {{"yaw_rad", n.heading_prior_yaw_rad}, {"info_per_rad2", n.heading_prior_info_per_rad2},
                             {"utime", n.heading_prior_utime}};
    want["neighbours"].push_back(nj);
  }
  want["tracks"] = nlohmann::json::array();
  for (const auto& t : w.tracks) {
    nlohmann::json segs = nlohmann::json::array();
    for (const auto& g : t.segments)
      segs.push_back({g.start_utime, g.end_utime, g.vel_mps.x(), g.vel_mps.y(), g.vel_mps.z(), g.height_m});
    want["tracks"].push_back({{"id", t.id}, {"segments", segs}});
  }
  want["ranges"] = nlohmann::json::array();
  for (const auto& r : w.ranges) want["ranges"].push_back({r.utime, r.id_lo, r.id_hi, r.tag_lo, r.tag_hi, r.range_m});
  EXPECT_EQ(got, want);
  EXPECT_TRUE(got["tracks"][0]["segments"][0][5].is_number_float());
  EXPECT_EQ(got.dump(), want.dump());  // the keys in the same order, every number the same
  std::string why;
  const auto back = decodeCheckpoint(bytes, 2, &why);
  ASSERT_TRUE(back) << why;
  EXPECT_EQ(back->neighbours[0].yaw_rad, 1e-4);
  EXPECT_EQ(back->neighbours[0].p_m, w.neighbours[0].p_m);
  EXPECT_TRUE(std::signbit(back->neighbours[0].p_m.x()));
  EXPECT_EQ(back->ranges[0].range_m, 0.1 + 0.2);
}

TEST(Checkpoint, CorruptTruncatedAndForeignAreRefusedWithAReason) {
  const std::string good = encodeCheckpoint(sample());
  EXPECT_NE(refusal(good.substr(0, good.size() - 7)).find("truncated"), std::string::npos);
  EXPECT_NE(refusal(good.substr(0, 10)).find("header"), std::string::npos);
  EXPECT_NE(refusal("").find("header"), std::string::npos);
  std::string flipped = good;
  flipped[good.size() / 2] ^= 0x04;
  EXPECT_NE(refusal(flipped).find("checksum"), std::string::npos);
  EXPECT_NE(refusal(replaced(good, "GLINTCKPT 2 ", "GLINTCKPT 7 ")).find("version 7"), std::string::npos);
  EXPECT_NE(refusal(replaced(good, "GLINTCKPT", "PNGFOOBAR")).find("not a checkpoint"), std::string::npos);
  EXPECT_NE(refusal(good, 3).find("aircraft 2's, not 3's"), std::string::npos);
  EXPECT_NE(refusal(std::string(kMaxCheckpointBytes + 1, 'x')).find("larger"), std::string::npos);
}

TEST(Checkpoint, ValuesAreCheckedAsHostileInput) {
  const std::string payload = payloadOf(encodeCheckpoint(sample()));
  EXPECT_NE(refusal(withHeader(replaced(payload, "\"info_per_rad2\":83.33", "\"info_per_rad2\":-83.33")))
                .find("heading_prior.info_per_rad2: negative"),
            std::string::npos);
  EXPECT_NE(refusal(withHeader(replaced(payload, "\"info_per_rad2\":83", "\"info_per_rad2\":8300000000"))).find("beyond"),
            std::string::npos);
  EXPECT_NE(refusal(withHeader(replaced(payload, "\"utime\":29400000", "\"utime\":39400000"))).find("later than"),
            std::string::npos);
  // A checksum over garbage is easy to forge: the fields are checked too.
  EXPECT_NE(refusal(withHeader("{\"self_id\": 2")).find("parse"), std::string::npos);
  EXPECT_NE(refusal(withHeader(replaced(payload, "\"yaw_rad\":1.334567890123", "\"yaw_rad\":1e999"))).size(), 0u);
  EXPECT_NE(refusal(withHeader(replaced(payload, "\"yaw_rad\":1.334567890123", "\"yaw_rad\":null"))).find("not a number"),
            std::string::npos);
  EXPECT_NE(refusal(withHeader(replaced(payload, "\"p_m\":[1.3333333333333333", "\"p_m\":[1e6"))).find("beyond"),
            std::string::npos);
  EXPECT_NE(refusal(withHeader(replaced(payload, "\"p_m\":[1.3333333333333333,", "\"p_m\":["))).find("expected 3"),
            std::string::npos);
  EXPECT_NE(refusal(withHeader(replaced(payload, "\"bias_mps\":[0.01", "\"bias_mps\":[5.0"))).find("beyond"),
            std::string::npos);
  EXPECT_NE(refusal(withHeader(replacedAfter(payload, "\"neighbours\"", "\"id\":1,", "\"id\":3,"))).find("duplicate"), std::string::npos);
  EXPECT_NE(refusal(withHeader(replacedAfter(payload, "\"neighbours\"", "\"id\":1,", "\"id\":2,"))).find("observer itself"), std::string::npos);
  EXPECT_NE(refusal(withHeader(replacedAfter(payload, "\"neighbours\"", "\"id\":1,", "\"id\":5000,"))).find("out of [0, 1023]"), std::string::npos);
  EXPECT_NE(refusal(withHeader(replaced(payload, "\"utime\":30000000", "\"utime\":-5"))).find("time"), std::string::npos);
  EXPECT_NE(refusal(withHeader(replaced(payload, "\"utime\":29900000", "\"utime\":31000000"))).find("later than"),
            std::string::npos);
  EXPECT_NE(refusal(withHeader(replaced(payload, "\"neighbours\":[", "\"neighbours\":{\"a\":1},\"x\":["))).find("not a list"),
            std::string::npos);
  // Segments out of order, a range between an aircraft and itself, a velocity of 1e20 m/s.
  EXPECT_NE(refusal(withHeader(replaced(payload, "[29600000,29700000,", "[29700000,29600000,"))).find("out of order"),
            std::string::npos);
  EXPECT_NE(refusal(withHeader(replaced(payload, "[29850000,0,2,", "[29850000,2,2,"))).find("ascending"), std::string::npos);
  EXPECT_NE(refusal(withHeader(replaced(payload, "[29600000,29700000,0.0,", "[29600000,29700000,1e20,"))).find("beyond"),
            std::string::npos);
  std::string many = "{\"self_id\":2,\"utime\":1,\"tracks\":[],\"ranges\":[],\"neighbours\":[";
  for (int k = 0; k <= kMaxCheckpointEntries; ++k) many += std::string(k ? "," : "") + "{}";
  EXPECT_NE(refusal(withHeader(many + "]}")).find("more than"), std::string::npos);
}

TEST(Checkpoint, AgeIsJudgedAgainstTheFirstMessage) {
  const WarmState w = sample(2, 30'000'000);
  EXPECT_EQ(checkAge(w, 30'800'000, 5.0), "");
  EXPECT_EQ(checkAge(w, 29'700'000, 5.0), "");  // reordering tolerance
  EXPECT_NE(checkAge(w, 36'000'000, 5.0).find("6.0"), std::string::npos);
  EXPECT_NE(checkAge(w, 36'000'000, 5.0).find("old"), std::string::npos);
  EXPECT_NE(checkAge(w, 1'000'000, 5.0).find("later than the first message"), std::string::npos);  // another run
}

TEST(Checkpoint, WriteReplacesAtomically) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("ckpt_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const std::string path = checkpointPath(dir.string(), 2);
  std::string why;
  ASSERT_TRUE(writeCheckpoint(path, sample(2, 1'000'000), &why)) << why;
  // A writer rewriting as fast as it can, a reader reading meanwhile: never a partial file.
  const pid_t writer = fork();
  ASSERT_GE(writer, 0);
  if (writer == 0) {
    for (int64_t k = 2;; ++k) writeCheckpoint(path, sample(2, k * 1'000'000), nullptr);
  }
  int reads = 0, good = 0;
  int64_t last_utime = 0;
  // Until the writer has replaced it a few times (a loaded machine may start it late), at most 20 s.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  for (; reads < 500 || (last_utime < 5'000'000 && std::chrono::steady_clock::now() < deadline); ++reads) {
    std::string why_read;
    const auto c = readCheckpoint(path, 2, &why_read);
    EXPECT_TRUE(c) << why_read;
    if (!c) break;
    ++good;
    EXPECT_GE(c->utime, last_utime);  // rename: the newest or an older whole one
    last_utime = c->utime;
  }
  kill(writer, SIGKILL);  // killed wherever it was, perhaps mid-write
  waitpid(writer, nullptr, 0);
  EXPECT_EQ(good, reads);
  EXPECT_GT(last_utime, 1'000'000);
  const auto after = readCheckpoint(path, 2, &why);
  ASSERT_TRUE(after) << why;  // the writer's death left a whole checkpoint
  EXPECT_GE(after->utime, last_utime);
  // A temporary file left by a killed writer is not the checkpoint.
  std::ofstream(path + ".tmp.99999") << "GLINTCKPT 2 9999 00";
  EXPECT_TRUE(readCheckpoint(path, 2, &why)) << why;
  // Nowhere to write: refused with a reason, the old one stays.
  EXPECT_FALSE(writeCheckpoint((dir / "missing" / "x.ckpt").string(), sample(), &why));
  EXPECT_NE(why.find("cannot"), std::string::npos);
  fs::remove_all(dir);
}

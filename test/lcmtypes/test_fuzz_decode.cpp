// The pre-decode check (lcmtypes/check.hpp) under fuzzing, for every message type:
//  - hostile inputs (random bytes, fingerprint + garbage, truncations, inflated counts, bit
//    flips), at least 10^4 per type: whatever passes the check decodes, and the decoder then
//    allocates no more than a small multiple of the bytes present (counted by this binary's
//    operator new); every inflated count is refused before decoding;
//  - 10^4 random valid messages per type: none refused, each decodes to the same encoding;
//  - the crafted messages that crashed the processes: FORMATION and TRUTH with a count of 2^29
//    and AGENT_STATE with 2*10^7 ranges, each in 112 bytes.
// The benchmark program bench_fuzz_decode runs 10^6 cases per type.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <new>

#include "fuzz_cases.hpp"

// Bytes allocated while counting is on (this thread only: the test is single-threaded).
namespace {
bool g_counting = false;
std::size_t g_allocated = 0;
}  // namespace

// GCC cannot see that this operator new is malloc as well.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  if (g_counting) g_allocated += n;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace {

using namespace glint;
using fuzz::Kind;

constexpr int kCasesPerType = 10000;
constexpr int kValidPerType = 10000;

// What a decode of `size` checked bytes may allocate: the decoded elements are at most a few
// times their encoding (vector headers of 2-D arrays, struct padding), plus a constant.
std::size_t allocationBound(std::size_t size) { return 4 * size + 4096; }

struct FuzzTally {
  int64_t cases = 0, passed = 0, rejected = 0, inflated = 0, inflated_rejected = 0;
  std::size_t worst_allocated = 0, worst_size = 0;
};

template <class Msg>
FuzzTally fuzzType(uint64_t seed, int cases) {
  fuzz::CaseGenerator<Msg> gen(seed);
  FuzzTally t;
  std::vector<uint8_t> bytes;
  for (int k = 0; k < cases; ++k) {
    const Kind kind = gen.next(&bytes);
    ++t.cases;
    std::string why;
    const bool ok = lcmtypes::checkEncoded<Msg>(bytes.data(), bytes.size(), &why);
    if (kind == Kind::kInflatedCount) {
      ++t.inflated;
      if (!ok) ++t.inflated_rejected;
    }
    if (!ok) {
      ++t.rejected;
      EXPECT_FALSE(why.empty());
      continue;
    }
    ++t.passed;
    Msg msg;
    g_allocated = 0;
    g_counting = true;
    const int decoded = msg.decode(bytes.data(), 0, static_cast<int>(bytes.size()));
    g_counting = false;
    EXPECT_GE(decoded, 0) << Msg::getTypeName() << ": passed the check but did not decode";
    EXPECT_LE(g_allocated, allocationBound(bytes.size())) << Msg::getTypeName() << " case " << k;
    if (g_allocated > t.worst_allocated) {
      t.worst_allocated = g_allocated;
      t.worst_size = bytes.size();
    }
  }
  return t;
}

template <class Msg>
void validRoundTrips(uint64_t seed, int n) {
  fuzz::Rng rng(seed);
  int refused = 0, differ = 0;
  for (int k = 0; k < n; ++k) {
    Msg in{};
    fuzz::randomize(in, rng);
    const auto bytes = fuzz::encode(in);
    std::string why;
    Msg out;
    if (!lcmtypes::decodeChecked(bytes.data(), bytes.size(), &out, &why)) {
      if (++refused <= 3) ADD_FAILURE() << Msg::getTypeName() << " valid message refused: " << why;
      continue;
    }
    if (fuzz::encode(out) != bytes) ++differ;
  }
  EXPECT_EQ(refused, 0) << Msg::getTypeName();
  EXPECT_EQ(differ, 0) << Msg::getTypeName();
}

template <class Msg>
class FuzzDecode : public ::testing::Test {};
using AllTypes = ::testing::Types<agent_state_t, blob_observation_t, blob_t, dataset_info_t, formation_t, image_t, odometry_t, pose_summary_t,
                                  relative_pose_t, relative_poses_t, status_t, truth_t, uwb_range_t, velocity_cmd_t>;
TYPED_TEST_SUITE(FuzzDecode, AllTypes);

TYPED_TEST(FuzzDecode, HostileInputsNeverDecodeBeyondTheBytesPresent) {
  const FuzzTally t = fuzzType<TypeParam>(0x5eed0000u + std::hash<std::string>{}(TypeParam::getTypeName()), kCasesPerType);
  EXPECT_EQ(t.cases, kCasesPerType);
  EXPECT_EQ(t.passed + t.rejected, t.cases);
  EXPECT_GT(t.rejected, t.cases / 5);  // random bytes alone are a fifth: almost never the fingerprint
  EXPECT_EQ(t.inflated_rejected, t.inflated) << "an inflated count passed the check";
  EXPECT_LE(t.worst_allocated, allocationBound(t.worst_size));
  std::printf("[ fuzz     ] %-20s %lld cases: %lld passed, %lld refused (%lld inflated counts, all refused); "
              "worst decode %zu bytes allocated for %zu bytes\n",
              TypeParam::getTypeName(), static_cast<long long>(t.cases), static_cast<long long>(t.passed),
              static_cast<long long>(t.rejected), static_cast<long long>(t.inflated), t.worst_allocated, t.worst_size);
}

TYPED_TEST(FuzzDecode, EveryTruncationOfAValidEncodingIsRefused) {
  fuzz::CaseGenerator<TypeParam> gen(77);
  int64_t truncations = 0;
  for (std::size_t m = 0; m < 8; ++m) {
    const auto& valid = gen.pool()[m];
    ASSERT_TRUE(lcmtypes::checkEncoded<TypeParam>(valid.data(), valid.size()));
    for (std::size_t len = 0; len < valid.size(); ++len, ++truncations)
      ASSERT_FALSE(lcmtypes::checkEncoded<TypeParam>(valid.data(), len)) << TypeParam::getTypeName() << " cut at " << len;
  }
  EXPECT_GT(truncations, 8 * 20);
}

TYPED_TEST(FuzzDecode, RandomValidMessagesAlwaysPassAndRoundTrip) {
  validRoundTrips<TypeParam>(0xa11ce + std::hash<std::string>{}(TypeParam::getTypeName()), kValidPerType);
}

// ---- the crafted messages of the attack, 112 bytes each

// Big-endian writer for crafted encodings.
struct Crafted {
  std::vector<uint8_t> bytes;
  void i64(int64_t v) {
    for (int k = 7; k >= 0; --k) bytes.push_back(static_cast<uint8_t>(static_cast<uint64_t>(v) >> (8 * k)));
  }
  void i32(int32_t v) {
    for (int k = 3; k >= 0; --k) bytes.push_back(static_cast<uint8_t>(static_cast<uint32_t>(v) >> (8 * k)));
  }
  void padTo(std::size_t n) { bytes.resize(n, 0x11); }
};

TEST(CraftedMessages, FormationWithCount2Pow29IsRefusedNamingTheField) {
  Crafted c;
  c.i64(formation_t::getHash());
  c.i64(1000);
  c.i32(-1);
  c.i32(0);
  c.i32(1 << 29);  // num_agents: 4 * 2^29 wraps LCM's int length check
  c.padTo(112);
  std::string why;
  EXPECT_FALSE(lcmtypes::checkEncoded<formation_t>(c.bytes.data(), c.bytes.size(), &why));
  EXPECT_NE(why.find("formation_t.num_agents"), std::string::npos) << why;
  EXPECT_NE(why.find("exceeds the maximum"), std::string::npos) << why;
}

TEST(CraftedMessages, TruthWithCount2Pow29IsRefused) {
  Crafted c;
  c.i64(truth_t::getHash());
  c.i64(1000);
  c.i32(-1);
  c.i32(1 << 29);
  c.padTo(112);
  std::string why;
  EXPECT_FALSE(lcmtypes::checkEncoded<truth_t>(c.bytes.data(), c.bytes.size(), &why));
  EXPECT_NE(why.find("truth_t.num_agents"), std::string::npos) << why;
}

TEST(CraftedMessages, CountWithinTheMaximumButBeyondTheBytesIsRefused) {
  Crafted c;
  c.i64(truth_t::getHash());
  c.i64(1000);
  c.i32(-1);
  c.i32(1000);  // allowed count, but 1000 agents need 68 kB
  c.padTo(112);
  std::string why;
  EXPECT_FALSE(lcmtypes::checkEncoded<truth_t>(c.bytes.data(), c.bytes.size(), &why));
  EXPECT_NE(why.find("bytes left"), std::string::npos) << why;
}

TEST(CraftedMessages, AgentStateWith2e7RangesIsRefused) {
  Crafted c;
  c.i64(agent_state_t::getHash());
  c.i64(1000);
  c.i32(2);
  c.padTo(8 + 8 + 4 + 6 * 4);  // fingerprint, utime, sender, six floats
  c.i32(20000000);  // num_ranges
  c.padTo(112);
  std::string why;
  EXPECT_FALSE(lcmtypes::checkEncoded<agent_state_t>(c.bytes.data(), c.bytes.size(), &why));
  EXPECT_NE(why.find("agent_state_t.num_ranges"), std::string::npos) << why;
}

TEST(CraftedMessages, StringsAreCheckedForLengthMaximumAndNul) {
  status_t s{};
  s.process = "glint-estimator";
  s.detail = "ok";
  auto bytes = fuzz::encode(s);
  ASSERT_TRUE(lcmtypes::checkEncoded<status_t>(bytes.data(), bytes.size()));
  const std::size_t len_at = 8 + 8 + 4;  // fingerprint, utime, sender_id
  std::string why;
  auto bad = bytes;
  bad[len_at] = 0x7f;  // a length of 2 GB
  EXPECT_FALSE(lcmtypes::checkEncoded<status_t>(bad.data(), bad.size(), &why));
  EXPECT_NE(why.find("status_t.process"), std::string::npos) << why;
  bad = bytes;
  bad[len_at + 3] = 0;  // length 0: not even the NUL
  EXPECT_FALSE(lcmtypes::checkEncoded<status_t>(bad.data(), bad.size(), &why));
  bad = bytes;
  bad[len_at + 4 + s.process.size()] = 'x';  // the NUL overwritten
  EXPECT_FALSE(lcmtypes::checkEncoded<status_t>(bad.data(), bad.size(), &why));
  EXPECT_NE(why.find("NUL"), std::string::npos) << why;
}

TEST(CraftedMessages, ForeignFingerprintAndTrailingBytes) {
  odometry_t o{};
  auto bytes = fuzz::encode(o);
  std::string why;
  EXPECT_FALSE(lcmtypes::checkEncoded<uwb_range_t>(bytes.data(), bytes.size(), &why));
  EXPECT_NE(why.find("not a uwb_range_t"), std::string::npos) << why;
  // The decoder ignores bytes after the encoding (room for a trailer, e.g. a signature).
  std::size_t used = 0;
  bytes.resize(bytes.size() + 40, 0xab);
  EXPECT_TRUE(lcmtypes::checkEncoded<odometry_t>(bytes.data(), bytes.size(), &why, &used));
  EXPECT_EQ(used, bytes.size() - 40);
}

// Last in this file: the peak RSS of the whole fuzz run, printed for the record.
TEST(FuzzDecodeSummary, PeakRss) {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  std::printf("[ fuzz     ] peak RSS %.1f MB\n", ru.ru_maxrss / 1024.0);
  EXPECT_LT(ru.ru_maxrss, 200 * 1024);
}

}  // namespace

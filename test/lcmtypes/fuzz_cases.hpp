// The decoding fuzzer shared by the test (test_fuzz_decode.cpp, 10^4 cases per type) and the
// benchmark (bench_fuzz_decode.cpp, 10^6 per type): random valid messages of every type, and the
// hostile inputs made from them — random bytes, the right fingerprint followed by garbage, every
// truncation of a valid encoding, each count member inflated to huge or negative values, random
// bit flips. Everything is seeded: a failure reproduces. The random messages' makers are generated
// from the .lcm files, as the checkers are: a new field or type is fuzzed by the next build.
#pragma once

#include <glint/agent_state_t.hpp>
#include <glint/blob_observation_t.hpp>
#include <glint/blob_t.hpp>
#include <glint/dataset_info_t.hpp>
#include <glint/formation_t.hpp>
#include <glint/image_t.hpp>
#include <glint/odometry_t.hpp>
#include <glint/pose_summary_t.hpp>
#include <glint/relative_pose_t.hpp>
#include <glint/relative_poses_t.hpp>
#include <glint/status_t.hpp>
#include <glint/truth_t.hpp>
#include <glint/uwb_range_t.hpp>
#include <glint/velocity_cmd_t.hpp>

#include <array>
#include <cstdint>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "lcmtypes/check.hpp"

namespace glint::fuzz {

using Rng = std::mt19937_64;
namespace lim = glint::lcmtypes::limits;

// Any bit pattern: NaN, infinities and denormals are valid encodings too.
inline double anyDouble(Rng& rng) {
  const uint64_t bits = rng();
  double d;
  std::memcpy(&d, &bits, sizeof d);
  return d;
}
inline int32_t anyInt32(Rng& rng) { return static_cast<int32_t>(rng()); }
inline int64_t anyInt64(Rng& rng) { return static_cast<int64_t>(rng()); }
inline int8_t anyInt8(Rng& rng) { return static_cast<int8_t>(rng()); }
// Mostly small counts, now and then up to min(max, cap), rarely exactly max.
inline int32_t anyCount(Rng& rng, int64_t max, int64_t cap = 4096) {
  const uint64_t pick = rng() % 100;
  const int64_t top = std::min(max, cap);
  if (pick == 0) return static_cast<int32_t>(top);
  if (pick < 10) return static_cast<int32_t>(rng() % static_cast<uint64_t>(top + 1));
  return static_cast<int32_t>(rng() % static_cast<uint64_t>(std::min<int64_t>(top, 8) + 1));
}
inline std::string anyString(Rng& rng, int64_t max_bytes) {
  const auto n = static_cast<std::size_t>(rng() % static_cast<uint64_t>(std::min<int64_t>(max_bytes, 64)));
  std::string s(n, ' ');
  for (auto& c : s) c = static_cast<char>(1 + rng() % 255);  // LCM strings end at their NUL
  if (rng() % 50 == 0) s.assign(static_cast<std::size_t>(max_bytes - 1), 'x');  // at the maximum
  return s;
}

inline float anyFloat(Rng& rng) {
  const auto bits = static_cast<uint32_t>(rng());
  float f;
  std::memcpy(&f, &bits, sizeof f);
  return f;
}

// randomize(T&, Rng&) for every message type, generated from lcmtypes/*.lcm
// (test/lcmtypes/gen_fuzz_makers.py): every field, counts and strings within their maxima.
#include <glint/fuzz_makers.hpp>

template <class Msg>
std::vector<uint8_t> encode(const Msg& msg) {
  std::vector<uint8_t> bytes(static_cast<std::size_t>(msg.getEncodedSize()));
  msg.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  return bytes;
}

enum class Kind { kRandomBytes, kFingerprintGarbage, kTruncated, kInflatedCount, kBitFlips };
inline constexpr int kNumKinds = 5;

// Hostile inputs for Msg, cycling through the kinds. Truncations walk every length of each valid
// encoding in turn; inflated counts walk every count member and every hostile value.
template <class Msg>
class CaseGenerator {
 public:
  explicit CaseGenerator(uint64_t seed, int pool_size = 32) : rng_(seed) {
    for (int k = 0; k < pool_size; ++k) {
      Msg m{};
      randomize(m, rng_);
      pool_.push_back(encode(m));
    }
  }

  // The next case into *out; returns its kind.
  Kind next(std::vector<uint8_t>* out) {
    const auto kind = static_cast<Kind>(turn_++ % kNumKinds);
    switch (kind) {
      case Kind::kRandomBytes: {
        out->resize(rng_() % 257);
        for (auto& b : *out) b = static_cast<uint8_t>(rng_());
        break;
      }
      case Kind::kFingerprintGarbage: {
        out->resize(8 + rng_() % 257);
        const uint64_t hash = static_cast<uint64_t>(Msg::getHash());
        for (int k = 0; k < 8; ++k) (*out)[k] = static_cast<uint8_t>(hash >> (56 - 8 * k));
        for (std::size_t k = 8; k < out->size(); ++k) (*out)[k] = static_cast<uint8_t>(rng_());
        break;
      }
      case Kind::kTruncated: {
        const auto& valid = pool_[trunc_msg_ % pool_.size()];
        out->assign(valid.begin(), valid.begin() + static_cast<std::ptrdiff_t>(trunc_len_));
        if (++trunc_len_ >= valid.size()) {  // every shorter length of this one, then the next
          trunc_len_ = 0;
          ++trunc_msg_;
        }
        break;
      }
      case Kind::kInflatedCount: {
        // Types without counts get random bit flips instead.
        const auto& valid = pool_[inflate_msg_ % pool_.size()];
        const auto fields = lcmtypes::countFields<Msg>(valid.data(), valid.size());
        *out = valid;
        if (fields.empty()) {
          flipBits(out);
          return Kind::kBitFlips;
        }
        const auto& f = fields[inflate_field_ % fields.size()];
        const int64_t value = kHostileCounts[inflate_value_ % kHostileCounts.size()];
        for (int k = 0; k < f.bytes; ++k)
          (*out)[f.offset + static_cast<std::size_t>(k)] = static_cast<uint8_t>(static_cast<uint64_t>(value) >> (8 * (f.bytes - 1 - k)));
        if (++inflate_value_ % kHostileCounts.size() == 0 && ++inflate_field_ % fields.size() == 0) ++inflate_msg_;
        break;
      }
      case Kind::kBitFlips:
        *out = pool_[rng_() % pool_.size()];
        flipBits(out);
        break;
    }
    return kind;
  }
  const std::vector<std::vector<uint8_t>>& pool() const { return pool_; }
  Rng& rng() { return rng_; }

  // Counts no valid encoding of a glint message can carry: each exceeds every declared maximum
  // or is negative. 2^29 and more wrap LCM's int length check; 2*10^7 was the memory attack.
  static constexpr std::array<int64_t, 8> kHostileCounts = {
      int64_t{1} << 29, (int64_t{1} << 29) + 1, 20000000, INT32_MAX, -1, INT32_MIN, -(int64_t{1} << 29),
      lcmtypes::limits::image_t_size_bytes + 1};

 private:
  void flipBits(std::vector<uint8_t>* out) {
    if (out->empty()) return;
    const int flips = 1 + static_cast<int>(rng_() % 8);
    for (int k = 0; k < flips; ++k) (*out)[rng_() % out->size()] ^= static_cast<uint8_t>(1u << (rng_() % 8));
  }

  Rng rng_;
  std::vector<std::vector<uint8_t>> pool_;
  uint64_t turn_ = 0;
  std::size_t trunc_msg_ = 0, trunc_len_ = 0;
  std::size_t inflate_msg_ = 0, inflate_field_ = 0, inflate_value_ = 0;
};

}  // namespace glint::fuzz

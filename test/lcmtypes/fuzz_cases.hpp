// The decoding fuzzer shared by the test (test_fuzz_decode.cpp, 10^4 cases per type) and the
// benchmark (bench_fuzz_decode.cpp, 10^6 per type): random valid messages of every type, and the
// hostile inputs made from them — random bytes, the right fingerprint followed by garbage, every
// truncation of a valid encoding, each count member inflated to huge or negative values, random
// bit flips. Everything is seeded: a failure reproduces.
#pragma once

#include <glint/agent_state_t.hpp>
#include <glint/blob_observation_t.hpp>
#include <glint/blob_t.hpp>
#include <glint/dataset_info_t.hpp>
#include <glint/formation_t.hpp>
#include <glint/image_t.hpp>
#include <glint/odometry_t.hpp>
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

inline void randomize(glint::uwb_range_t& m, Rng& rng) {
  m.utime = anyInt64(rng);
  m.sender_id = anyInt32(rng);
  m.initiator_id = anyInt32(rng);
  m.responder_id = anyInt32(rng);
  m.range_m = anyDouble(rng);
  m.initiator_tag = anyInt32(rng);
  m.responder_tag = anyInt32(rng);
}
inline void randomize(glint::odometry_t& m, Rng& rng) {
  m.utime = anyInt64(rng);
  m.sender_id = anyInt32(rng);
  for (double& v : m.vel_mps) v = anyDouble(rng);
  m.height_m = anyDouble(rng);
  m.roll_rad = anyDouble(rng);
  m.pitch_rad = anyDouble(rng);
  m.yaw_rad = anyDouble(rng);
  m.yaw_rate_radps = anyDouble(rng);
}
inline void randomize(glint::agent_state_t& m, Rng& rng) {
  m.utime = anyInt64(rng);
  m.sender_id = anyInt32(rng);
  for (double& v : m.vel_mps) v = anyDouble(rng);
  m.height_m = anyDouble(rng);
  m.yaw_rad = anyDouble(rng);
  m.yaw_rate_radps = anyDouble(rng);
  m.num_ranges = anyCount(rng, lim::agent_state_t_num_ranges);
  m.ranges.resize(static_cast<std::size_t>(m.num_ranges));
  for (auto& r : m.ranges) randomize(r, rng);
  m.num_tags = anyCount(rng, lim::agent_state_t_num_tags);
  m.tag_id.resize(static_cast<std::size_t>(m.num_tags));
  // The encoder reads three numbers per tag whatever the inner vector holds: size them.
  m.tag_offset_m.assign(static_cast<std::size_t>(m.num_tags), std::vector<double>(3));
  for (auto& t : m.tag_id) t = anyInt32(rng);
  for (auto& o : m.tag_offset_m)
    for (double& x : o) x = anyDouble(rng);
}
inline void randomize(glint::dataset_info_t& m, Rng& rng) {
  m.utime = anyInt64(rng);
  m.sender_id = anyInt32(rng);
  m.format = anyString(rng, lim::dataset_info_t_format);
  m.source = anyString(rng, lim::dataset_info_t_source);
  m.odometry_kind = anyInt8(rng);
  m.odometry = anyString(rng, lim::dataset_info_t_odometry);
  m.odometry_noise_mps = anyDouble(rng);
  m.height_kind = anyInt8(rng);
  m.height = anyString(rng, lim::dataset_info_t_height);
  m.note = anyString(rng, lim::dataset_info_t_note);
}
inline void randomize(glint::blob_t& m, Rng& rng) {
  m.row_px = anyDouble(rng);
  m.col_px = anyDouble(rng);
  m.area_px = anyInt32(rng);
  m.box_row_px = anyInt32(rng);
  m.box_col_px = anyInt32(rng);
  m.box_height_px = anyInt32(rng);
  m.box_width_px = anyInt32(rng);
  m.blob_class = anyInt8(rng);
  m.transmitter_id = anyInt32(rng);
  m.extent_v_px = anyDouble(rng);
  m.extent_h_px = anyDouble(rng);
}
inline void randomize(glint::blob_observation_t& m, Rng& rng) {
  m.utime = anyInt64(rng);
  m.sender_id = anyInt32(rng);
  m.camera_id = anyInt32(rng);
  m.image_height_px = anyInt32(rng);
  m.image_width_px = anyInt32(rng);
  m.threshold = anyInt32(rng);
  m.height_m = anyDouble(rng);
  m.roll_rad = anyDouble(rng);
  m.pitch_rad = anyDouble(rng);
  m.num_blobs = anyCount(rng, lim::blob_observation_t_num_blobs);
  m.blobs.resize(static_cast<std::size_t>(m.num_blobs));
  for (auto& b : m.blobs) randomize(b, rng);
}
inline void randomize(glint::formation_t& m, Rng& rng) {
  m.utime = anyInt64(rng);
  m.sender_id = anyInt32(rng);
  m.leader_id = anyInt32(rng);
  m.num_agents = anyCount(rng, lim::formation_t_num_agents);
  m.agent_id.resize(static_cast<std::size_t>(m.num_agents));
  m.offset_m.assign(static_cast<std::size_t>(m.num_agents), std::vector<double>(3));
  for (auto& id : m.agent_id) id = anyInt32(rng);
  for (auto& o : m.offset_m)
    for (double& v : o) v = anyDouble(rng);
}
inline void randomize(glint::image_t& m, Rng& rng) {
  m.utime = anyInt64(rng);
  m.sender_id = anyInt32(rng);
  m.camera_id = anyInt32(rng);
  m.width_px = anyInt32(rng);
  m.height_px = anyInt32(rng);
  m.row_stride_bytes = anyInt32(rng);
  m.pixel_format = anyInt8(rng);
  m.size_bytes = anyCount(rng, lim::image_t_size_bytes, 65536);
  m.data.resize(static_cast<std::size_t>(m.size_bytes));
  for (auto& b : m.data) b = static_cast<uint8_t>(rng());
}
inline void randomize(glint::relative_pose_t& m, Rng& rng) {
  m.utime = anyInt64(rng);
  m.sender_id = anyInt32(rng);
  m.target_id = anyInt32(rng);
  m.source = anyInt8(rng);
  m.valid = anyInt8(rng);
  m.stale = anyInt8(rng);
  for (double& v : m.position_m) v = anyDouble(rng);
  m.yaw_rad = anyDouble(rng);
  for (double& v : m.covariance) v = anyDouble(rng);
  m.cost = anyDouble(rng);
  m.heading_margin = anyDouble(rng);
  m.num_measurements = anyInt32(rng);
  m.age_s = anyDouble(rng);
  m.sources = static_cast<int16_t>(rng());
}
inline void randomize(glint::relative_poses_t& m, Rng& rng) {
  m.utime = anyInt64(rng);
  m.sender_id = anyInt32(rng);
  m.num_poses = anyCount(rng, lim::relative_poses_t_num_poses);
  m.poses.resize(static_cast<std::size_t>(m.num_poses));
  for (auto& p : m.poses) randomize(p, rng);
}
inline void randomize(glint::status_t& m, Rng& rng) {
  m.utime = anyInt64(rng);
  m.sender_id = anyInt32(rng);
  m.process = anyString(rng, lim::status_t_process);
  m.state = anyInt8(rng);
  m.uptime_s = anyDouble(rng);
  m.last_message_utime = anyInt64(rng);
  m.messages_received = anyInt64(rng);
  m.messages_published = anyInt64(rng);
  m.decode_errors = anyInt64(rng);
  m.rejected_inputs = anyInt64(rng);
  m.dropped = anyInt64(rng);
  m.receive_rate_hz = anyDouble(rng);
  m.publish_rate_hz = anyDouble(rng);
  m.detail = anyString(rng, lim::status_t_detail);
}
inline void randomize(glint::truth_t& m, Rng& rng) {
  m.utime = anyInt64(rng);
  m.sender_id = anyInt32(rng);
  m.num_agents = anyCount(rng, lim::truth_t_num_agents);
  const auto n = static_cast<std::size_t>(m.num_agents);
  m.agent_id.resize(n);
  m.position_m.assign(n, std::vector<double>(3));
  m.vel_mps.assign(n, std::vector<double>(3));
  m.yaw_rad.resize(n);
  m.frame_yaw_rad.resize(n);
  for (auto& id : m.agent_id) id = anyInt32(rng);
  for (auto& p : m.position_m)
    for (double& v : p) v = anyDouble(rng);
  for (auto& p : m.vel_mps)
    for (double& v : p) v = anyDouble(rng);
  for (double& v : m.yaw_rad) v = anyDouble(rng);
  for (double& v : m.frame_yaw_rad) v = anyDouble(rng);
}
inline void randomize(glint::velocity_cmd_t& m, Rng& rng) {
  m.utime = anyInt64(rng);
  m.sender_id = anyInt32(rng);
  m.target_id = anyInt32(rng);
  m.mode = anyInt8(rng);
  for (double& v : m.vel_mps) v = anyDouble(rng);
  m.yaw_rate_radps = anyDouble(rng);
}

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

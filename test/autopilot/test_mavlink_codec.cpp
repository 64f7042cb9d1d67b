// The MAVLink codec against the specification's rules: frame layout, truncation and zero
// extension, CRC_EXTRA, v1 frames, the resynchronising parser (garbage, split reads, damaged
// frames), unknown ids, signing and replay refusal.
#include <gtest/gtest.h>

#include <random>

#include "autopilot/mavlink_codec.hpp"

namespace mav = glint::mavlink;

namespace {

struct Collector {
  std::vector<mav::Frame> frames;
  mav::Parser parser{[this](const mav::Frame& f) { frames.push_back(f); }};
  void feed(const std::vector<uint8_t>& bytes) { parser.feed(bytes.data(), bytes.size()); }
};

mav::Attitude sampleAttitude() {
  mav::Attitude a;
  a.time_boot_ms = 123456;
  a.roll = 0.1f; a.pitch = -0.2f; a.yaw = 3.0f;
  a.rollspeed = 0.01f; a.pitchspeed = -0.02f; a.yawspeed = 0.5f;
  return a;
}

}  // namespace

TEST(MavlinkCodec, CrcIsMcrf4xx) {
  // CRC-16/MCRF4XX check value of "123456789" is 0x6F91.
  uint16_t crc = mav::kCrcInit;
  for (char c : std::string("123456789")) crc = mav::crcAccumulate(static_cast<uint8_t>(c), crc);
  EXPECT_EQ(crc, 0x6F91);
}

TEST(MavlinkCodec, HeartbeatFrameLayout) {
  mav::Encoder enc(7, 1);
  mav::Heartbeat hb;
  hb.type = mav::mav_type::kQuadrotor;
  hb.autopilot = mav::mav_autopilot::kPx4;
  hb.base_mode = 0x81;
  hb.custom_mode = 0x00060000;
  hb.system_status = mav::mav_state::kActive;
  const auto f = enc.encode(hb);
  ASSERT_EQ(f.size(), 10u + 9u + 2u);
  EXPECT_EQ(f[0], 0xFD);
  EXPECT_EQ(f[1], 9);   // payload length: mavlink_version (3) is the last byte, not truncated
  EXPECT_EQ(f[2], 0);   // incompat
  EXPECT_EQ(f[3], 0);   // compat
  EXPECT_EQ(f[4], 0);   // seq
  EXPECT_EQ(f[5], 7);   // sysid
  EXPECT_EQ(f[6], 1);   // compid
  EXPECT_EQ(f[7], 0); EXPECT_EQ(f[8], 0); EXPECT_EQ(f[9], 0);
  // custom_mode first (uint32 sorts before the uint8 fields), little-endian.
  EXPECT_EQ(f[10], 0x00); EXPECT_EQ(f[11], 0x00); EXPECT_EQ(f[12], 0x06); EXPECT_EQ(f[13], 0x00);
  EXPECT_EQ(f[14], mav::mav_type::kQuadrotor);
  EXPECT_EQ(f[15], mav::mav_autopilot::kPx4);
  EXPECT_EQ(f[16], 0x81);
  EXPECT_EQ(f[17], mav::mav_state::kActive);
  EXPECT_EQ(f[18], 3);
  // The sequence number advances per frame.
  EXPECT_EQ(enc.encode(hb)[4], 1);
}

TEST(MavlinkCodec, TrailingZerosTruncatedAndZeroExtended) {
  mav::Encoder enc(1, 1);
  mav::CommandAck ack;  // extensions all zero, result zero: only "command" is left
  ack.command = mav::mav_cmd::kDoSetMode;
  const auto f = enc.encode(ack);
  EXPECT_EQ(f[1], 1);  // 176 = 0xB0 0x00 -> the high byte truncated too
  Collector c;
  c.feed(f);
  ASSERT_EQ(c.frames.size(), 1u);
  const auto back = c.frames[0].as<mav::CommandAck>();
  EXPECT_EQ(back.command, mav::mav_cmd::kDoSetMode);
  EXPECT_EQ(back.result, 0);
  EXPECT_EQ(back.target_system, 0);
  // An all-zero payload keeps its first byte.
  const auto z = enc.encode(mav::ExtendedSysState{});
  EXPECT_EQ(z[1], 1);
}

TEST(MavlinkCodec, RoundTripEveryMessage) {
  std::mt19937_64 rng(1);
  mav::Encoder enc(42, 200);
  int checked = 0;
  mav::forEachMessageType([&](auto proto) {
    using Msg = decltype(proto);
    for (int trial = 0; trial < 50; ++trial) {
      Msg m{};
      uint8_t raw[256];
      for (auto& b : raw) b = static_cast<uint8_t>(rng());
      if (trial % 5 == 0) std::fill(raw + Msg::kBaseLength / 2, raw + 256, 0);  // exercise truncation
      m = mav::decodePayload<Msg>(raw, Msg::kLength);
      Collector c;
      c.feed(enc.encode(m));
      ASSERT_EQ(c.frames.size(), 1u) << Msg::kName;
      EXPECT_EQ(c.frames[0].msgid, Msg::kId);
      uint8_t a[256] = {}, b[256] = {};
      mav::encodePayload(m, a);
      mav::encodePayload(c.frames[0].template as<Msg>(), b);
      EXPECT_EQ(0, std::memcmp(a, b, Msg::kLength)) << Msg::kName;
      ++checked;
    }
  });
  EXPECT_EQ(checked, 11 * 50);
}

TEST(MavlinkCodec, ReadsV1Frames) {
  mav::Encoder enc(3, 1);
  const auto a = sampleAttitude();
  const auto f = enc.encodeV1(a);
  ASSERT_EQ(f[0], 0xFE);
  ASSERT_EQ(f.size(), 6u + 28u + 2u);
  Collector c;
  c.feed(f);
  ASSERT_EQ(c.frames.size(), 1u);
  EXPECT_EQ(c.frames[0].version, 1);
  EXPECT_EQ(c.frames[0].sysid, 3);
  EXPECT_FLOAT_EQ(c.frames[0].as<mav::Attitude>().yaw, 3.0f);
  EXPECT_EQ(c.parser.counts().frames_v1, 1u);
}

TEST(MavlinkCodec, SplitAtEveryOffsetAndGarbageBetween) {
  mav::Encoder enc(1, 1);
  std::vector<uint8_t> stream;
  const std::vector<uint8_t> garbage = {0x00, 0xFD, 0x05, 0x12, 0xFE, 0x33, 0x44};
  for (int k = 0; k < 3; ++k) {
    auto f = enc.encode(sampleAttitude());
    stream.insert(stream.end(), f.begin(), f.end());
    stream.insert(stream.end(), garbage.begin(), garbage.end());
  }
  for (std::size_t split = 0; split <= stream.size(); ++split) {
    Collector c;
    c.parser.feed(stream.data(), split);
    c.parser.feed(stream.data() + split, stream.size() - split);
    c.parser.flush();  // the last garbage starts a frame that never completes
    EXPECT_EQ(c.frames.size(), 3u) << "split at " << split;
  }
  // Byte by byte.
  Collector c;
  for (uint8_t b : stream) c.parser.feed(&b, 1);
  c.parser.flush();
  EXPECT_EQ(c.frames.size(), 3u);
  EXPECT_GT(c.parser.counts().bytes_skipped, 0u);
}

TEST(MavlinkCodec, DamagedFrameCountedAndNextOneRead) {
  mav::Encoder enc(1, 1);
  auto bad = enc.encode(sampleAttitude());
  bad[12] ^= 0x40;
  auto good = enc.encode(sampleAttitude());
  Collector c;
  c.feed(bad);
  c.feed(good);
  EXPECT_EQ(c.frames.size(), 1u);
  EXPECT_EQ(c.parser.counts().crc_errors, 1u);
}

TEST(MavlinkCodec, UnknownIdsCountedAndSkipped) {
  mav::Encoder enc(1, 1);
  const uint8_t payload[4] = {1, 2, 3, 4};
  auto unknown = enc.frameV2(12345, 0x11, payload, 4);
  auto good = enc.encode(sampleAttitude());
  Collector c;
  c.feed(unknown);
  c.feed(good);
  EXPECT_EQ(c.frames.size(), 1u);
  EXPECT_EQ(c.parser.counts().unknown_ids, 1u);
  // A false start whose id is unknown does not swallow the real frame behind it.
  Collector g;
  const std::vector<uint8_t> false_start = {0xFD, 0x20, 0x00, 0x00, 0x01, 0x01, 0x01, 0x39, 0x30, 0x00};
  g.feed(false_start);
  g.feed(enc.encode(sampleAttitude()));
  EXPECT_EQ(g.frames.size(), 1u);
  EXPECT_EQ(c.parser.counts().seq_lost, 0u);
}

TEST(MavlinkCodec, SequenceGapsCounted) {
  mav::Encoder enc(1, 1);
  Collector c;
  c.feed(enc.encode(sampleAttitude()));
  enc.encode(sampleAttitude());
  enc.encode(sampleAttitude());
  c.feed(enc.encode(sampleAttitude()));
  EXPECT_EQ(c.parser.counts().seq_lost, 2u);
}

TEST(MavlinkCodec, SignedFramesVerifiedAndReplaysRefused) {
  mav::SigningKey key{};
  for (std::size_t k = 0; k < key.size(); ++k) key[k] = static_cast<uint8_t>(k * 7 + 1);
  mav::Encoder enc(5, 1);
  uint64_t clock = 1000;
  enc.enableSigning({key, 3});
  enc.setSigningClock([&] { return clock; });
  const auto f1 = enc.encode(sampleAttitude());
  ASSERT_EQ(f1[2] & mav::kIncompatSigned, mav::kIncompatSigned);
  ASSERT_EQ(f1.size(), 10u + 28u + 2u + 13u);
  EXPECT_EQ(f1[10 + 28 + 2], 3);  // link id
  const auto f2 = enc.encode(sampleAttitude());

  Collector c;
  c.parser.enableVerification({key, true, nullptr});
  c.feed(f1);
  c.feed(f2);
  ASSERT_EQ(c.frames.size(), 2u);
  EXPECT_TRUE(c.frames[0].is_signed);
  EXPECT_EQ(c.frames[0].link_id, 3);
  EXPECT_EQ(c.frames[0].sign_timestamp, 1000u);
  EXPECT_EQ(c.frames[1].sign_timestamp, 1001u);  // never repeats, though the clock stood still
  c.feed(f1);  // a replay
  EXPECT_EQ(c.parser.counts().replayed, 1u);
  auto forged = f2;
  forged[forged.size() - 1] ^= 1;
  c.feed(forged);
  EXPECT_EQ(c.parser.counts().signature_failures, 1u);
  mav::Encoder plain(5, 1);
  c.feed(plain.encode(sampleAttitude()));
  EXPECT_EQ(c.parser.counts().unsigned_refused, 1u);
  EXPECT_EQ(c.frames.size(), 2u);

  mav::SigningKey other = key;
  other[0] ^= 0xFF;
  Collector wrong;
  wrong.parser.enableVerification({other, true, nullptr});
  wrong.feed(f1);
  EXPECT_EQ(wrong.frames.size(), 0u);
  EXPECT_EQ(wrong.parser.counts().signature_failures, 1u);
}

TEST(MavlinkCodec, NewSignedStreamMustBeWithinAMinute) {
  mav::SigningKey key{};
  key.fill(9);
  mav::Encoder enc(5, 1);
  enc.enableSigning({key, 0});
  enc.setSigningClock([] { return uint64_t{100}; });
  const auto f = enc.encode(sampleAttitude());
  Collector c;
  c.parser.enableVerification({key, true, [] { return uint64_t{100} + 61ull * 100000; }});
  c.feed(f);
  EXPECT_EQ(c.frames.size(), 0u);
  EXPECT_EQ(c.parser.counts().replayed, 1u);
}

TEST(MavlinkCodec, StatusTextNotTerminatedWhenFull) {
  mav::StatusText t;
  t.setText(std::string(60, 'x'));
  EXPECT_EQ(t.textView().size(), 50u);
  t.setText("Offboard");
  EXPECT_EQ(t.textView(), "Offboard");
}

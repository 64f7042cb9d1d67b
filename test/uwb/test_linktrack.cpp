// The LinkTrack (NLink) NodeFrame2/3 codec against the documented byte layout (uwb/README.md):
// frames built here byte by byte from that layout, not with the encoder, decode to the right
// values at every field's bounds; the stream parser under split reads, garbage, wrong checksums,
// frames cut short, other frame types, bad lengths; nothing allocated while parsing; the encoder
// against the same hand-built bytes, and encoder <-> parser over random frames.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <random>
#include <stdexcept>

#include "uwb/linktrack.hpp"

namespace lt = glint::linktrack;

// Every allocation in this test binary is counted (alloc_count.cpp), to show that parsing
// allocates nothing.
extern uint64_t g_linktrack_test_allocations;

namespace {

// ---- frames by hand, in the documented field order (no library constants) ----

struct Bytes {
  std::vector<uint8_t> v;
  void u8(uint32_t x) { v.push_back(static_cast<uint8_t>(x)); }
  void u16(uint32_t x) { u8(x); u8(x >> 8); }
  void u32(uint32_t x) { u16(x); u16(x >> 16); }
  void i24(int32_t x) { const auto u = static_cast<uint32_t>(x); u8(u); u8(u >> 8); u8(u >> 16); }
  void fill(std::size_t n, uint8_t b) { v.insert(v.end(), n, b); }
  // The length field (bytes 2..3) and the checksum (sum of all before it, mod 256), last.
  std::vector<uint8_t> sealed() {
    const std::size_t n = v.size() + 1;
    v[2] = static_cast<uint8_t>(n);
    v[3] = static_cast<uint8_t>(n >> 8);
    uint8_t sum = 0;
    for (uint8_t b : v) sum = static_cast<uint8_t>(sum + b);
    v.push_back(sum);
    return v;
  }
};

struct RawNode {
  uint8_t role = 1, id = 0;
  int32_t dis_mm = 0;
  uint8_t fp = 0, rx = 0;
  uint32_t time_ms = 0;  // NodeFrame2 only
};

struct RawFrame {
  uint8_t role = 2, id = 0;
  uint32_t system_ms = 0, local_ms = 0;
  uint16_t voltage_mv = 0;
  int32_t pos_mm[3] = {0, 0, 0};
  int32_t vel[3] = {0, 0, 0};  // m/s x 10000
  std::vector<RawNode> nodes;
  // The fields glint does not decode: zero, or noise to show they are skipped at the right offsets.
  bool noise = true;
};

std::vector<uint8_t> handNodeFrame2(const RawFrame& f) {
  Bytes b;
  const uint8_t n = f.noise ? 0xA5 : 0;
  b.u8(0x55); b.u8(0x04); b.u16(0);             // 0 header, 1 mark, 2..3 length
  b.u8(f.role); b.u8(f.id);                     // 4 role, 5 id
  b.u32(f.system_ms);                           // 6..9 system time
  b.fill(3, n);                                 // 10..12 eop x, y, z
  for (int32_t p : f.pos_mm) b.i24(p);          // 13..21 position
  for (int32_t v : f.vel) b.i24(v);             // 22..30 velocity
  b.fill(9, n);                                 // 31..39 reserved
  b.fill(12, n); b.fill(12, n);                 // 40..51 gyro, 52..63 acc (floats)
  b.fill(12, n);                                // 64..75 reserved
  b.fill(6, n);                                 // 76..81 angles (int16 x 3)
  b.fill(16, n);                                // 82..97 quaternion (floats)
  b.fill(4, n);                                 // 98..101 reserved
  b.u32(f.local_ms);                            // 102..105 local time
  b.fill(10, n);                                // 106..115 reserved
  b.u16(f.voltage_mv);                          // 116..117 voltage
  EXPECT_EQ(b.v.size(), 118u);
  b.u8(static_cast<uint32_t>(f.nodes.size()));  // 118 valid node count
  for (const RawNode& r : f.nodes) {            // 13 bytes each
    b.u8(r.role); b.u8(r.id); b.i24(r.dis_mm); b.u8(r.fp); b.u8(r.rx); b.u32(r.time_ms);
    b.fill(2, n);
  }
  return b.sealed();
}

std::vector<uint8_t> handNodeFrame3(const RawFrame& f) {
  Bytes b;
  const uint8_t n = f.noise ? 0x5A : 0;
  b.u8(0x55); b.u8(0x05); b.u16(0);             // 0 header, 1 mark, 2..3 length
  b.u8(f.role); b.u8(f.id);                     // 4 role, 5 id
  b.u32(f.local_ms);                            // 6..9 local time (first here)
  b.u32(f.system_ms);                           // 10..13 system time
  b.fill(4, n);                                 // 14..17 reserved
  b.u16(f.voltage_mv);                          // 18..19 voltage
  EXPECT_EQ(b.v.size(), 20u);
  b.u8(static_cast<uint32_t>(f.nodes.size()));  // 20 valid node count
  for (const RawNode& r : f.nodes) {            // 7 bytes each
    b.u8(r.role); b.u8(r.id); b.i24(r.dis_mm); b.u8(r.fp); b.u8(r.rx);
  }
  return b.sealed();
}

// Another function mark with a length field and a checksum (a NodeFrame0/1-like frame).
std::vector<uint8_t> handOtherFrame(uint8_t mark, std::size_t payload, uint8_t fill) {
  Bytes b;
  b.u8(0x55); b.u8(mark); b.u16(0);
  b.fill(payload, fill);
  return b.sealed();
}

struct Collector {
  std::vector<lt::LinkTrackFrame> frames;
  lt::LinkTrackParser parser{[this](const lt::LinkTrackFrame& f) { frames.push_back(f); }};
  void feed(const std::vector<uint8_t>& bytes) { parser.feed(bytes); }
  const lt::LinkTrackCounts& c() const { return parser.counts(); }
};

std::vector<uint8_t> cat(std::initializer_list<std::vector<uint8_t>> parts) {
  std::vector<uint8_t> out;
  for (const auto& p : parts) out.insert(out.end(), p.begin(), p.end());
  return out;
}

void expectAccounted(const lt::LinkTrackCounts& c) {
  EXPECT_EQ(c.bytes, c.frame_bytes + c.other_bytes + c.bytes_skipped);
}

RawFrame sampleFrame(int nodes) {
  RawFrame f;
  f.role = lt::role::kTag;
  f.id = 7;
  f.system_ms = 123456;
  f.local_ms = 654321;
  f.voltage_mv = 4987;
  f.pos_mm[0] = 1500; f.pos_mm[1] = -2500; f.pos_mm[2] = 300;
  f.vel[0] = 12345; f.vel[1] = -1; f.vel[2] = 0;
  for (int k = 0; k < nodes; ++k) {
    RawNode r;
    r.role = lt::role::kNode;
    r.id = static_cast<uint8_t>(k + 1);
    r.dis_mm = 1000 * (k + 1) + 17;
    r.fp = static_cast<uint8_t>(150 + k);
    r.rx = static_cast<uint8_t>(140 + k);
    r.time_ms = 123400u + static_cast<uint32_t>(k);
    f.nodes.push_back(r);
  }
  return f;
}

}  // namespace

// ---- decoding: every field, at its bounds ----

TEST(LinkTrackDecode, NodeFrame2EveryFieldAtItsBounds) {
  RawFrame f;
  f.role = lt::role::kTag;
  f.id = 255;
  f.system_ms = 0xFFFFFFFFu;
  f.local_ms = 0;
  f.voltage_mv = 0xFFFF;
  f.pos_mm[0] = lt::kInt24Min; f.pos_mm[1] = lt::kInt24Max; f.pos_mm[2] = -1;
  f.vel[0] = lt::kInt24Max; f.vel[1] = lt::kInt24Min; f.vel[2] = 1;
  f.nodes = {
      {lt::role::kAnchor, 0, lt::kInt24Min, 0, 255, 0},
      {lt::role::kNode, 255, lt::kInt24Max, 255, 0, 0xFFFFFFFFu},
      {lt::role::kMonitor, 128, -1, 1, 254, 1},
      {0xFF, 1, 0, 200, 100, 0x80000000u},  // an undocumented role value: reported as it is
  };
  const auto bytes = handNodeFrame2(f);
  ASSERT_EQ(bytes.size(), 119u + 4 * 13 + 1);
  lt::LinkTrackFrame d;
  ASSERT_TRUE(lt::decodeFrame(bytes.data(), bytes.size(), d));
  EXPECT_EQ(d.type, lt::FrameType::kNodeFrame2);
  EXPECT_EQ(d.role, lt::role::kTag);
  EXPECT_EQ(d.id, 255);
  EXPECT_EQ(d.system_time_ms, 0xFFFFFFFFu);
  EXPECT_EQ(d.local_time_ms, 0u);
  EXPECT_DOUBLE_EQ(d.supply_voltage_v, 65.535);
  EXPECT_DOUBLE_EQ(d.position_m[0], -8388.608);
  EXPECT_DOUBLE_EQ(d.position_m[1], 8388.607);
  EXPECT_DOUBLE_EQ(d.position_m[2], -0.001);
  EXPECT_DOUBLE_EQ(d.velocity_m_s[0], 838.8607);
  EXPECT_DOUBLE_EQ(d.velocity_m_s[1], -838.8608);
  EXPECT_DOUBLE_EQ(d.velocity_m_s[2], 0.0001);
  ASSERT_EQ(d.nodes.size(), 4u);
  EXPECT_EQ(d.nodes[0].role, lt::role::kAnchor);
  EXPECT_EQ(d.nodes[0].id, 0);
  EXPECT_DOUBLE_EQ(d.nodes[0].distance_m, -8388.608);  // negative: reported, not refused
  EXPECT_EQ(d.nodes[0].fp_rssi_dbm, 0.0);
  EXPECT_FALSE(std::signbit(d.nodes[0].fp_rssi_dbm));  // +0, not -0
  EXPECT_DOUBLE_EQ(d.nodes[0].rx_rssi_dbm, -127.5);
  EXPECT_EQ(d.nodes[0].system_time_ms, 0u);
  EXPECT_EQ(d.nodes[1].id, 255);
  EXPECT_DOUBLE_EQ(d.nodes[1].distance_m, 8388.607);
  EXPECT_DOUBLE_EQ(d.nodes[1].fp_rssi_dbm, -127.5);
  EXPECT_EQ(d.nodes[1].rx_rssi_dbm, 0.0);
  EXPECT_EQ(d.nodes[1].system_time_ms, 0xFFFFFFFFu);
  EXPECT_DOUBLE_EQ(d.nodes[2].distance_m, -0.001);
  EXPECT_DOUBLE_EQ(d.nodes[2].fp_rssi_dbm, -0.5);
  EXPECT_DOUBLE_EQ(d.nodes[2].rx_rssi_dbm, -127.0);
  EXPECT_EQ(d.nodes[2].system_time_ms, 1u);
  EXPECT_EQ(d.nodes[3].role, 0xFF);
  EXPECT_EQ(d.nodes[3].distance_m, 0.0);
  EXPECT_DOUBLE_EQ(d.nodes[3].fp_rssi_dbm, -100.0);
  EXPECT_DOUBLE_EQ(d.nodes[3].rx_rssi_dbm, -50.0);
  EXPECT_EQ(d.nodes[3].system_time_ms, 0x80000000u);
}

TEST(LinkTrackDecode, NodeFrame3EveryFieldAtItsBounds) {
  RawFrame f;
  f.role = lt::role::kNode;
  f.id = 0;
  f.system_ms = 0;
  f.local_ms = 0xFFFFFFFFu;
  f.voltage_mv = 0;
  f.nodes = {
      {lt::role::kNode, 255, lt::kInt24Min, 255, 0, 0},
      {lt::role::kNode, 0, lt::kInt24Max, 0, 255, 0},
      {lt::role::kAnchor, 9, -250, 77, 78, 0},
  };
  const auto bytes = handNodeFrame3(f);
  ASSERT_EQ(bytes.size(), 21u + 3 * 7 + 1);
  lt::LinkTrackFrame d;
  ASSERT_TRUE(lt::decodeFrame(bytes.data(), bytes.size(), d));
  EXPECT_EQ(d.type, lt::FrameType::kNodeFrame3);
  EXPECT_EQ(d.role, lt::role::kNode);
  EXPECT_EQ(d.id, 0);
  EXPECT_EQ(d.system_time_ms, 0u);             // bytes 10..13
  EXPECT_EQ(d.local_time_ms, 0xFFFFFFFFu);     // bytes 6..9
  EXPECT_EQ(d.supply_voltage_v, 0.0);
  EXPECT_EQ(d.position_m, (std::array<double, 3>{}));
  ASSERT_EQ(d.nodes.size(), 3u);
  EXPECT_EQ(d.nodes[0].id, 255);
  EXPECT_DOUBLE_EQ(d.nodes[0].distance_m, -8388.608);
  EXPECT_DOUBLE_EQ(d.nodes[0].fp_rssi_dbm, -127.5);
  EXPECT_EQ(d.nodes[0].rx_rssi_dbm, 0.0);
  EXPECT_EQ(d.nodes[1].id, 0);
  EXPECT_DOUBLE_EQ(d.nodes[1].distance_m, 8388.607);
  EXPECT_DOUBLE_EQ(d.nodes[2].distance_m, -0.25);
  EXPECT_DOUBLE_EQ(d.nodes[2].fp_rssi_dbm, -38.5);
  EXPECT_DOUBLE_EQ(d.nodes[2].rx_rssi_dbm, -39.0);
  for (const auto& n : d.nodes) EXPECT_EQ(n.system_time_ms, 0u);  // NodeFrame3 has no node time
}

TEST(LinkTrackDecode, ZeroAndMaximumNodeCounts) {
  for (int count : {0, 255}) {
    RawFrame f = sampleFrame(0);
    for (int k = 0; k < count; ++k)
      f.nodes.push_back({lt::role::kNode, static_cast<uint8_t>(k), k * 1000 - 127'000, static_cast<uint8_t>(k),
                         static_cast<uint8_t>(255 - k), static_cast<uint32_t>(k) * 16'777'259u});
    for (int type = 0; type < 2; ++type) {
      const auto bytes = type == 0 ? handNodeFrame2(f) : handNodeFrame3(f);
      EXPECT_EQ(bytes.size(), type == 0 ? 120u + 13u * count : 22u + 7u * count);
      Collector c;
      c.feed(bytes);
      ASSERT_EQ(c.frames.size(), 1u) << "count " << count << " type " << type;
      const auto& d = c.frames[0];
      ASSERT_EQ(d.nodes.size(), static_cast<std::size_t>(count));
      for (int k = 0; k < count; ++k) {
        EXPECT_EQ(d.nodes[k].id, k);
        EXPECT_DOUBLE_EQ(d.nodes[k].distance_m, (k * 1000 - 127'000) / 1000.0);
        EXPECT_DOUBLE_EQ(d.nodes[k].rx_rssi_dbm, -(255 - k) / 2.0);
        EXPECT_EQ(d.nodes[k].system_time_ms, type == 0 ? static_cast<uint32_t>(k) * 16'777'259u : 0u);
      }
      EXPECT_EQ(c.c().ranges, static_cast<uint64_t>(count));
      EXPECT_EQ(c.c().bytes_skipped, 0u);
    }
  }
}

TEST(LinkTrackDecode, DecodeFrameRefusesWhatDoesNotAddUp) {
  auto bytes = handNodeFrame2(sampleFrame(2));
  lt::LinkTrackFrame d;
  ASSERT_TRUE(lt::decodeFrame(bytes.data(), bytes.size(), d));
  EXPECT_FALSE(lt::decodeFrame(bytes.data(), bytes.size() - 1, d));  // length field disagrees
  auto bad = bytes;
  bad.back() ^= 1;
  EXPECT_FALSE(lt::decodeFrame(bad.data(), bad.size(), d));           // checksum
  bad = bytes;
  bad[118] = 3;                                                       // node count vs length
  bad.back() = static_cast<uint8_t>(bad.back() + 1);
  EXPECT_FALSE(lt::decodeFrame(bad.data(), bad.size(), d));
  bad = bytes;
  bad[1] = 0x03;                                                      // another function mark
  bad.back() = static_cast<uint8_t>(bad.back() - 1);
  EXPECT_FALSE(lt::decodeFrame(bad.data(), bad.size(), d));
  EXPECT_FALSE(lt::decodeFrame(bytes.data(), 3, d));
}

// Frames of two other types (function marks 0x02 and 0x03, as NodeFrame0 and NodeFrame1 are),
// built here from the common framing: the length field counts the whole frame and the checksum is
// the plain sum, as for NodeFrame2/3. The parser skips them whole and reads the frame behind.
TEST(LinkTrackParser, FramesOfOtherTypesAreSkippedWhole) {
  std::vector<uint8_t> stream;
  std::size_t other_bytes = 0;
  for (const auto& f : {handOtherFrame(0x02, 0x42 - 5, 0x33), handOtherFrame(0x03, 0x44 - 5, 0x55)}) {
    other_bytes += f.size();
    stream.insert(stream.end(), f.begin(), f.end());
  }
  EXPECT_EQ(other_bytes, 0x42u + 0x44u);
  const auto good = handNodeFrame2(sampleFrame(2));
  stream.insert(stream.end(), good.begin(), good.end());
  Collector c;
  c.feed(stream);
  ASSERT_EQ(c.frames.size(), 1u);
  EXPECT_EQ(c.frames[0].nodes.size(), 2u);
  EXPECT_EQ(c.c().other_types, 2u);
  EXPECT_EQ(c.c().other_bytes, other_bytes);
  EXPECT_EQ(c.c().bytes_skipped, 0u);
  EXPECT_EQ(c.c().resyncs, 0u);
}

// ---- the stream parser ----

TEST(LinkTrackParser, SplitAtEveryByteOffset) {
  const auto a = handNodeFrame2(sampleFrame(3));
  const auto b = handNodeFrame3(sampleFrame(2));
  const auto other = handOtherFrame(0x03, 40, 0x11);
  const auto stream = cat({a, other, b, handNodeFrame2(sampleFrame(0))});
  Collector whole;
  whole.feed(stream);
  ASSERT_EQ(whole.frames.size(), 3u);
  for (std::size_t split = 0; split <= stream.size(); ++split) {
    Collector c;
    c.parser.feed(stream.data(), split);
    c.parser.feed(stream.data() + split, stream.size() - split);
    ASSERT_EQ(c.frames, whole.frames) << "split at " << split;
    EXPECT_EQ(c.c().other_types, 1u);
    EXPECT_EQ(c.c().bytes_skipped, 0u);
  }
  Collector bytewise;
  for (uint8_t byte : stream) bytewise.parser.feed(&byte, 1);
  EXPECT_EQ(bytewise.frames, whole.frames);
  expectAccounted(bytewise.c());
}

TEST(LinkTrackParser, GarbageBetweenFramesIsSkippedAndCounted) {
  const auto a = handNodeFrame2(sampleFrame(2));
  const auto b = handNodeFrame3(sampleFrame(1));
  const std::vector<uint8_t> g1 = {0x00, 0x55, 0x55, 0x13, 0x55, 0x04, 0xFF, 0xFF, 0x55, 0x05, 0x02, 0x00, 0x55};
  const std::vector<uint8_t> g2 = {0x55, 0x04, 0x78, 0x00, 0x01, 0x02};  // a plausible NodeFrame2 start, cut
  const std::vector<uint8_t> g3 = {0x55};                                // a lone header byte at the end
  const auto stream = cat({g1, a, g2, b, a, g3});
  Collector c;
  c.feed(stream);
  c.parser.flush();
  ASSERT_EQ(c.frames.size(), 3u);
  EXPECT_EQ(c.frames[0].type, lt::FrameType::kNodeFrame2);
  EXPECT_EQ(c.frames[1].type, lt::FrameType::kNodeFrame3);
  EXPECT_EQ(c.frames[2], c.frames[0]);
  EXPECT_EQ(c.c().bytes_skipped, g1.size() + g2.size() + g3.size());
  EXPECT_EQ(c.c().resyncs, 3u);  // once per run of garbage
  EXPECT_GE(c.c().length_errors, 1u);
  EXPECT_EQ(c.c().cut_short, 1u);  // g2: a start with a frame (b) inside its span
  expectAccounted(c.c());
}

TEST(LinkTrackParser, WrongChecksumsAreCountedAndTheNextFrameRead) {
  const auto a = handNodeFrame2(sampleFrame(3));
  const auto b = handNodeFrame3(sampleFrame(2));
  auto bad_sum = a;
  bad_sum.back() ^= 0x40;
  auto bad_payload = b;
  bad_payload[12] ^= 0x01;  // a changed system-time byte: the sum no longer matches
  Collector c;
  c.feed(cat({bad_sum, b, bad_payload, a}));
  ASSERT_EQ(c.frames.size(), 2u);
  EXPECT_EQ(c.frames[0].type, lt::FrameType::kNodeFrame3);
  EXPECT_EQ(c.frames[1].type, lt::FrameType::kNodeFrame2);
  EXPECT_EQ(c.c().checksum_failures, 2u);
  EXPECT_EQ(c.c().cut_short, 0u);
  EXPECT_EQ(c.c().length_errors, 0u);
  EXPECT_EQ(c.c().bytes_skipped, bad_sum.size() + bad_payload.size());
  c.parser.flush();
  expectAccounted(c.c());
}

TEST(LinkTrackParser, AFrameCutShortThenGoodOnes) {
  const auto a = handNodeFrame2(sampleFrame(3));
  const auto b = handNodeFrame3(sampleFrame(2));
  const auto d = handNodeFrame2(sampleFrame(1));
  // From 4 bytes on the stated length is there, so the start is known to be a NodeFrame2 (at 2
  // or 3 bytes the length is half the next frame's bytes: a length error instead).
  for (std::size_t cut = 4; cut < a.size(); ++cut) {
    std::vector<uint8_t> partial(a.begin(), a.begin() + static_cast<std::ptrdiff_t>(cut));
    Collector c;
    c.feed(cat({partial, b, d}));
    ASSERT_EQ(c.frames.size(), 2u) << "cut at " << cut;
    EXPECT_EQ(c.frames[0].type, lt::FrameType::kNodeFrame3);
    EXPECT_EQ(c.frames[1].nodes.size(), 1u);
    EXPECT_EQ(c.c().cut_short, 1u) << "cut at " << cut;
    EXPECT_EQ(c.c().checksum_failures, 0u) << "cut at " << cut;
    EXPECT_EQ(c.c().length_errors, 0u) << "cut at " << cut;
    EXPECT_EQ(c.c().bytes_skipped, cut);
  }
  for (std::size_t cut : {std::size_t{2}, std::size_t{3}}) {
    Collector c;
    c.feed(cat({std::vector<uint8_t>(a.begin(), a.begin() + cut), b, d}));
    EXPECT_EQ(c.frames.size(), 2u);
    EXPECT_EQ(c.c().length_errors + c.c().cut_short, 1u);
  }
}

TEST(LinkTrackParser, AFrameCutByTheEndOfTheInputIsCountedAtFlush) {
  const auto a = handNodeFrame2(sampleFrame(4));
  const auto b = handNodeFrame3(sampleFrame(1));
  for (std::size_t cut : {std::size_t{2}, std::size_t{4}, std::size_t{50}, std::size_t{119}, std::size_t{120}, a.size() - 1}) {
    Collector c;
    c.feed(cat({b, std::vector<uint8_t>(a.begin(), a.begin() + static_cast<std::ptrdiff_t>(cut))}));
    EXPECT_EQ(c.frames.size(), 1u);
    EXPECT_EQ(c.c().cut_short, 0u);  // it may still come
    c.parser.flush();
    EXPECT_EQ(c.c().cut_short, 1u) << "cut at " << cut;
    EXPECT_EQ(c.c().bytes_skipped, cut);
    expectAccounted(c.c());
    // The parser is empty again: a new input reads from its first byte.
    c.feed(b);
    EXPECT_EQ(c.frames.size(), 2u);
  }
}

TEST(LinkTrackParser, OtherFrameTypesAreSkippedByTheirLength) {
  const auto good = handNodeFrame3(sampleFrame(2));
  std::vector<uint8_t> tag0(128, 0x21);  // TagFrame0: 0x55 0x01, fixed 128 bytes, checksum
  tag0[0] = 0x55; tag0[1] = 0x01;
  uint8_t sum = 0;
  for (std::size_t i = 0; i + 1 < tag0.size(); ++i) sum = static_cast<uint8_t>(sum + tag0[i]);
  tag0.back() = sum;
  std::vector<uint8_t> anchor0(896, 0x33);  // AnchorFrame0: 0x55 0x00, fixed 896 bytes, last 0xEE
  anchor0[0] = 0x55; anchor0[1] = 0x00; anchor0.back() = 0xEE;
  const auto node0 = handOtherFrame(0x02, 30, 0x55);  // payload of header bytes: stepped over whole
  const auto node6 = handOtherFrame(0x09, 3000, 0x04);
  Collector c;
  c.feed(cat({tag0, good, anchor0, good, node0, good, node6, good}));
  EXPECT_EQ(c.frames.size(), 4u);
  EXPECT_EQ(c.c().other_types, 4u);
  EXPECT_EQ(c.c().other_bytes, tag0.size() + anchor0.size() + node0.size() + node6.size());
  EXPECT_EQ(c.c().bytes_skipped, 0u);
  EXPECT_EQ(c.c().length_errors, 0u);

  // One whose check fails is garbage; one whose length is implausible too.
  auto damaged = handOtherFrame(0x03, 20, 0x01);
  damaged.back() ^= 1;
  Collector d;
  d.feed(cat({damaged, good, {0x55, 0x07, 0xFF, 0xFF, 0x00}, good}));
  EXPECT_EQ(d.frames.size(), 2u);
  EXPECT_EQ(d.c().other_types, 0u);
  EXPECT_EQ(d.c().bytes_skipped, damaged.size() + 5);
}

// A false start in garbage that looks like another type and passes its 8-bit check by chance
// (1 in 256) must not swallow the good frames inside its stated span.
TEST(LinkTrackParser, AFalseOtherFrameDoesNotSwallowAGoodFrame) {
  const auto good = handNodeFrame2(sampleFrame(2));
  const std::size_t span = 4 + good.size() + 10;
  std::vector<uint8_t> stream = {0x55, 0x03, static_cast<uint8_t>(span), static_cast<uint8_t>(span >> 8)};
  stream.insert(stream.end(), good.begin(), good.end());
  stream.insert(stream.end(), 9, 0x00);
  uint8_t sum = 0;
  for (uint8_t x : stream) sum = static_cast<uint8_t>(sum + x);
  stream.push_back(sum);  // the false frame's "checksum" holds
  ASSERT_EQ(stream.size(), span);
  Collector c;
  c.feed(cat({stream, good}));
  EXPECT_EQ(c.frames.size(), 2u);
  EXPECT_EQ(c.c().other_types, 0u);
  EXPECT_EQ(c.c().bytes_skipped, 4u + 10u);
}

TEST(LinkTrackParser, LengthsOutOfBoundsAreCountedBeforeAnythingIsBelieved) {
  const auto good = handNodeFrame3(sampleFrame(1));
  auto withLength = [](std::vector<uint8_t> f, std::size_t length) {
    f[2] = static_cast<uint8_t>(length);
    f[3] = static_cast<uint8_t>(length >> 8);
    return f;
  };
  const auto nf2 = handNodeFrame2(sampleFrame(2));  // 146 bytes
  const std::vector<std::vector<uint8_t>> bad = {
      withLength(nf2, 119),     // below the fixed part
      withLength(nf2, 3436),    // above 255 nodes
      withLength(nf2, 0xFFFF),  // far above
      withLength(nf2, 147),     // not a whole number of nodes
      withLength(nf2, 133),     // a whole number of nodes (1), but not the node count (2: 146)
  };
  for (std::size_t k = 0; k < bad.size(); ++k) {
    Collector c;
    c.feed(cat({bad[k], good}));
    ASSERT_EQ(c.frames.size(), 1u) << k;
    EXPECT_EQ(c.frames[0].type, lt::FrameType::kNodeFrame3);
    c.parser.flush();
    EXPECT_EQ(c.c().length_errors, 1u) << k;
    EXPECT_EQ(c.c().checksum_failures + c.c().cut_short, 0u) << k;
    expectAccounted(c.c());
  }
  // A stated length whose span covers the next frame's start: a frame cut short, by the only
  // evidence there is (the next frame starts inside its span).
  Collector covering;
  covering.feed(cat({withLength(nf2, 159), good}));
  EXPECT_EQ(covering.frames.size(), 1u);
  EXPECT_EQ(covering.c().cut_short, 1u);
  EXPECT_EQ(covering.c().length_errors, 0u);
  // A count of 255 with a small length: refused from the header alone, without waiting.
  auto huge_count = handNodeFrame3(sampleFrame(0));
  huge_count[20] = 255;
  Collector c;
  c.feed(cat({huge_count, good}));
  EXPECT_EQ(c.frames.size(), 1u);
  EXPECT_EQ(c.c().length_errors, 1u);
}

TEST(LinkTrackParser, ParsingAllocatesNothing) {
  std::vector<uint8_t> stream;
  for (int k = 0; k < 50; ++k) {
    const auto f = k % 2 ? handNodeFrame2(sampleFrame(k % 12)) : handNodeFrame3(sampleFrame(255 - k));
    stream.insert(stream.end(), f.begin(), f.end());
    stream.insert(stream.end(), {0x55, 0x04, 0x01, 0x02, 0x55, 0x09, 0x10});
  }
  uint64_t frames = 0, ranges = 0;
  lt::LinkTrackParser parser([&](const lt::LinkTrackFrame& f) { ++frames; ranges += f.nodes.size(); });
  const uint64_t before = g_linktrack_test_allocations;
  for (std::size_t at = 0; at < stream.size(); at += 97) parser.feed(stream.data() + at, std::min<std::size_t>(97, stream.size() - at));
  parser.flush();
  EXPECT_EQ(g_linktrack_test_allocations, before);
  EXPECT_EQ(frames, 50u);
  EXPECT_GT(ranges, 5000u);
}

// ---- the encoder ----

TEST(LinkTrackEncode, MatchesTheHandBuiltBytes) {
  RawFrame raw = sampleFrame(3);
  raw.noise = false;  // the encoder writes the undecoded fields as zeros
  raw.nodes[1].dis_mm = -42;
  raw.nodes[2].fp = 0; raw.nodes[2].rx = 255;
  for (int type = 0; type < 2; ++type) {
    const auto hand = type == 0 ? handNodeFrame2(raw) : handNodeFrame3(raw);
    lt::LinkTrackFrame f;
    ASSERT_TRUE(lt::decodeFrame(hand.data(), hand.size(), f));
    EXPECT_EQ(lt::encodeFrame(f), hand) << "type " << type;
  }
}

TEST(LinkTrackEncode, RefusesWhatTheFormatCannotCarry) {
  lt::LinkTrackFrame f;
  f.nodes.resize(1);
  EXPECT_NO_THROW(lt::encodeNodeFrame2(f));
  auto with = [&](auto change) { lt::LinkTrackFrame g = f; change(g); return g; };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<lt::LinkTrackFrame> bad = {
      with([](lt::LinkTrackFrame& g) { g.nodes.resize(256); }),
      with([&](lt::LinkTrackFrame& g) { g.nodes[0].distance_m = nan; }),
      with([](lt::LinkTrackFrame& g) { g.nodes[0].distance_m = 8388.608; }),
      with([](lt::LinkTrackFrame& g) { g.nodes[0].distance_m = -8388.609; }),
      with([](lt::LinkTrackFrame& g) { g.nodes[0].fp_rssi_dbm = 0.5; }),
      with([](lt::LinkTrackFrame& g) { g.nodes[0].rx_rssi_dbm = -128.0; }),
      with([](lt::LinkTrackFrame& g) { g.supply_voltage_v = -0.001; }),
      with([](lt::LinkTrackFrame& g) { g.supply_voltage_v = 65.536; }),
      with([](lt::LinkTrackFrame& g) { g.position_m[2] = 1e9; }),
      with([](lt::LinkTrackFrame& g) { g.velocity_m_s[0] = std::numeric_limits<double>::infinity(); }),
  };
  for (std::size_t k = 0; k < bad.size(); ++k) {
    EXPECT_THROW(lt::encodeNodeFrame2(bad[k]), std::invalid_argument) << k;
    if (k < 8) {
      EXPECT_THROW(lt::encodeNodeFrame3(bad[k]), std::invalid_argument) << k;
    }
  }
  EXPECT_NO_THROW(lt::encodeNodeFrame3(bad[8]));  // NodeFrame3 carries no position
  // Rounding to the format's steps: 1 mm, 0.5 dB.
  f.nodes[0].distance_m = 1.2344;
  f.nodes[0].fp_rssi_dbm = -80.2;
  const auto bytes = lt::encodeNodeFrame3(f);
  lt::LinkTrackFrame d;
  ASSERT_TRUE(lt::decodeFrame(bytes.data(), bytes.size(), d));
  EXPECT_DOUBLE_EQ(d.nodes[0].distance_m, 1.234);
  EXPECT_DOUBLE_EQ(d.nodes[0].fp_rssi_dbm, -80.0);
}

TEST(LinkTrackEncode, RoundTripOverRandomFrames) {
  std::mt19937_64 rng(424242);
  auto grid = [&](int32_t lo, int32_t hi, double scale) {
    return static_cast<int32_t>(lo + static_cast<int64_t>(rng() % (static_cast<uint64_t>(hi - lo) + 1))) / scale;
  };
  std::vector<lt::LinkTrackFrame> sent;
  std::vector<uint8_t> stream;
  for (int n = 0; n < 2000; ++n) {
    lt::LinkTrackFrame f;
    f.type = rng() % 2 ? lt::FrameType::kNodeFrame2 : lt::FrameType::kNodeFrame3;
    f.role = static_cast<uint8_t>(rng());
    f.id = static_cast<uint8_t>(rng());
    f.system_time_ms = static_cast<uint32_t>(rng());
    f.local_time_ms = static_cast<uint32_t>(rng());
    f.supply_voltage_v = static_cast<double>(rng() % 65536) / 1000.0;
    const bool nf2 = f.type == lt::FrameType::kNodeFrame2;
    for (int k = 0; k < 3 && nf2; ++k) {
      f.position_m[k] = grid(lt::kInt24Min, lt::kInt24Max, 1000.0);
      f.velocity_m_s[k] = grid(lt::kInt24Min, lt::kInt24Max, 10000.0);
    }
    f.nodes.resize(n % 100 == 0 ? 255 : rng() % 16);
    for (auto& node : f.nodes) {
      node.role = static_cast<uint8_t>(rng());
      node.id = static_cast<uint8_t>(rng());
      node.distance_m = grid(lt::kInt24Min, lt::kInt24Max, 1000.0);
      node.fp_rssi_dbm = 0.0 - 0.5 * static_cast<double>(rng() % 256);
      node.rx_rssi_dbm = 0.0 - 0.5 * static_cast<double>(rng() % 256);
      node.system_time_ms = nf2 ? static_cast<uint32_t>(rng()) : 0;
    }
    const auto bytes = lt::encodeFrame(f);
    stream.insert(stream.end(), bytes.begin(), bytes.end());
    sent.push_back(std::move(f));
  }
  Collector c;
  std::size_t at = 0;
  while (at < stream.size()) {
    const std::size_t piece = std::min<std::size_t>(stream.size() - at, 1 + rng() % 5000);
    c.parser.feed(stream.data() + at, piece);
    at += piece;
  }
  c.parser.flush();
  ASSERT_EQ(c.frames.size(), sent.size());
  for (std::size_t k = 0; k < sent.size(); ++k) ASSERT_EQ(c.frames[k], sent[k]) << "frame " << k;
  EXPECT_EQ(c.c().bytes_skipped, 0u);
  EXPECT_EQ(c.c().frame_bytes, stream.size());
}

TEST(LinkTrackBounds, DistanceWithinBounds) {
  EXPECT_FALSE(lt::distanceWithinBounds(0.0));
  EXPECT_FALSE(lt::distanceWithinBounds(-0.001));
  EXPECT_FALSE(lt::distanceWithinBounds(-8388.608));
  EXPECT_TRUE(lt::distanceWithinBounds(0.001));
  EXPECT_TRUE(lt::distanceWithinBounds(1000.0));
  EXPECT_FALSE(lt::distanceWithinBounds(1000.001));
  EXPECT_FALSE(lt::distanceWithinBounds(std::numeric_limits<double>::quiet_NaN()));
  EXPECT_FALSE(lt::distanceWithinBounds(std::numeric_limits<double>::infinity()));
}

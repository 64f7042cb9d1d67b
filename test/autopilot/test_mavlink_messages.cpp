// autopilot/mavlink_messages.hpp: for every message glint knows, the fields() walk covers exactly
// kLength bytes, the base fields (the first kBaseLength bytes) run largest type first, payloads
// round trip byte for byte, a short payload is zero-extended and a long one cut (MAVLink 2
// truncation); findMessage's table agrees with the structs; crcExtra's parsing (spaces, array
// lengths) and the CRC-16/MCRF4XX check value; STATUSTEXT's text; the velocity type mask.
#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "autopilot/mavlink_messages.hpp"

namespace mav = glint::mavlink;

namespace {
// Per field: its element size and count, in wire order.
struct Layout {
  std::vector<std::pair<std::size_t, std::size_t>> fields;
  template <class T> void operator()(const char*, const T&) { fields.emplace_back(sizeof(T), 1); }
  template <class T, std::size_t N> void operator()(const char*, const std::array<T, N>&) {
    fields.emplace_back(sizeof(T), N);
  }
};
// Fills every field with bytes from rng.
struct Filler {
  std::mt19937* rng;
  template <class T> void operator()(const char*, T& v) {
    uint8_t b[sizeof(T)];
    for (auto& x : b) x = static_cast<uint8_t>((*rng)());
    std::memcpy(&v, b, sizeof(T));
  }
  template <class T, std::size_t N> void operator()(const char* n, std::array<T, N>& a) {
    for (auto& x : a) (*this)(n, x);
  }
};
}  // namespace

TEST(MavlinkMessages, FieldsCoverTheLengthsLargestFirst) {
  mav::forEachMessageType([](auto msg) {
    using Msg = decltype(msg);
    Layout l;
    msg.fields(l);
    std::size_t total = 0, prev_size = 8;
    bool in_base = true;
    for (const auto& [size, count] : l.fields) {
      if (in_base) {
        EXPECT_LE(size, prev_size) << Msg::kName << ": base fields sorted by type size";
        prev_size = size;
      }
      total += size * count;
      if (total == Msg::kBaseLength) in_base = false;
      EXPECT_FALSE(in_base && total > Msg::kBaseLength) << Msg::kName << ": a field straddles the base length";
    }
    EXPECT_EQ(total, Msg::kLength) << Msg::kName;
    EXPECT_LE(Msg::kBaseLength, Msg::kLength) << Msg::kName;
    EXPECT_FALSE(in_base) << Msg::kName << ": the base fields end at kBaseLength";
  });
}

TEST(MavlinkMessages, PayloadRoundTripAndTruncation) {
  std::mt19937 rng(12);
  mav::forEachMessageType([&](auto msg) {
    using Msg = decltype(msg);
    Filler fill{&rng};
    msg.fields(fill);
    uint8_t buf[256] = {};
    ASSERT_EQ(mav::encodePayload(msg, buf), Msg::kLength);
    // Full length: the same bytes again.
    uint8_t again[256] = {};
    mav::encodePayload(mav::decodePayload<Msg>(buf, Msg::kLength), again);
    EXPECT_EQ(std::memcmp(buf, again, Msg::kLength), 0) << Msg::kName;
    // Every shorter length: the prefix, then zeros.
    for (std::size_t n = 0; n < Msg::kLength; ++n) {
      uint8_t cut[256] = {};
      mav::encodePayload(mav::decodePayload<Msg>(buf, n), cut);
      EXPECT_EQ(std::memcmp(buf, cut, n), 0) << Msg::kName << " " << n;
      for (std::size_t k = n; k < Msg::kLength; ++k) ASSERT_EQ(cut[k], 0) << Msg::kName << " " << n << " " << k;
    }
    // Longer than the message (255 bytes of which the tail is junk): cut to the message.
    uint8_t longer[255];
    std::memset(longer, 0xAB, sizeof longer);
    std::memcpy(longer, buf, Msg::kLength);
    uint8_t back[256] = {};
    mav::encodePayload(mav::decodePayload<Msg>(longer, sizeof longer), back);
    EXPECT_EQ(std::memcmp(buf, back, Msg::kLength), 0) << Msg::kName;
  });
}

TEST(MavlinkMessages, TableAgreesWithTheStructs) {
  int n = 0;
  mav::forEachMessageType([&](auto msg) {
    using Msg = decltype(msg);
    const mav::MessageInfo* info = mav::findMessage(Msg::kId);
    ASSERT_NE(info, nullptr) << Msg::kName;
    EXPECT_STREQ(info->name, Msg::kName);
    EXPECT_EQ(info->crc_extra, Msg::kCrcExtra) << Msg::kName;
    EXPECT_EQ(info->base_length, Msg::kBaseLength) << Msg::kName;
    EXPECT_EQ(info->length, Msg::kLength) << Msg::kName;
    ++n;
  });
  EXPECT_EQ(n, 11);
  for (uint32_t id : {2u, 31u, 75u, 331u + 1, 0xFFFFFFu}) EXPECT_EQ(mav::findMessage(id), nullptr) << id;
}

TEST(MavlinkMessages, CrcExtraParsing) {
  // CRC-16/MCRF4XX check value.
  uint16_t crc = mav::kCrcInit;
  for (char c : std::string("123456789")) crc = mav::crcAccumulate(static_cast<uint8_t>(c), crc);
  EXPECT_EQ(crc, 0x6F91);
  // Extra spaces between pairs change nothing; the array length does.
  constexpr uint8_t a = mav::crcExtra("STATUSTEXT", "uint8_t severity char[50] text");
  constexpr uint8_t b = mav::crcExtra("STATUSTEXT", "  uint8_t severity   char[50] text  ");
  static_assert(a == 83 && b == 83);
  EXPECT_NE(mav::crcExtra("STATUSTEXT", "uint8_t severity char[51] text"), a);
  EXPECT_NE(mav::crcExtra("STATUSTEXT", "uint8_t severity char text"), a);
  EXPECT_NE(mav::crcExtra("STATUSTEX", "uint8_t severity char[50] text"), a);
  // By hand: CRC of "X " then "uint8_t y " folded to 8 bits.
  uint16_t h = mav::kCrcInit;
  for (char c : std::string("X uint8_t y ")) h = mav::crcAccumulate(static_cast<uint8_t>(c), h);
  EXPECT_EQ(mav::crcExtra("X", "uint8_t y"), static_cast<uint8_t>((h & 0xFF) ^ (h >> 8)));
  // An array adds its length as one byte after the name.
  uint16_t g = mav::kCrcInit;
  for (char c : std::string("X float z ")) g = mav::crcAccumulate(static_cast<uint8_t>(c), g);
  g = mav::crcAccumulate(4, g);
  EXPECT_EQ(mav::crcExtra("X", "float[4] z"), static_cast<uint8_t>((g & 0xFF) ^ (g >> 8)));
}

TEST(MavlinkMessages, StatusTextIsCutAtFiftyAndNulTerminatedWhenShorter) {
  mav::StatusText t;
  t.setText("ready");
  EXPECT_EQ(t.textView(), "ready");
  EXPECT_EQ(t.text[5], '\0');
  const std::string long_text(80, 'x');
  t.setText(long_text);
  EXPECT_EQ(t.textView(), std::string(50, 'x'));  // all 50 used: no terminator
  t.setText("");
  EXPECT_EQ(t.textView(), "");
  t.setText("abc");  // a shorter text after a longer one leaves no tail
  EXPECT_EQ(t.textView(), "abc");
  EXPECT_EQ(t.text[49], '\0');
}

TEST(MavlinkMessages, VelocityTypeMask) {
  // Ignore position, acceleration and yaw; use velocity and yaw rate.
  EXPECT_EQ(mav::position_target_mask::kVelocityAndYawRate, 1 + 2 + 4 + 64 + 128 + 256 + 1024);
  EXPECT_EQ(mav::position_target_mask::kVelocityAndYawRate &
                (mav::position_target_mask::kIgnoreVx | mav::position_target_mask::kIgnoreVy |
                 mav::position_target_mask::kIgnoreVz | mav::position_target_mask::kIgnoreYawRate),
            0);
}

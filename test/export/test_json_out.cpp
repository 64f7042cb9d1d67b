// export/json_out.hpp: the JSON text of each field kind -- integers of every width, bool, doubles
// that read back to the same value (NaN and inf as null), escaped strings (quotes, backslash,
// control characters as \u00XX, UTF-8 kept), vectors and fixed arrays (nested), LCM booleans,
// and base64 byte arrays against the RFC 4648 test vectors.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "export/json_out.hpp"

namespace json = glint::exporter::json;

namespace {
template <class T>
std::string text(const T& v) {
  std::string out;
  json::writeValue(out, v);
  return out;
}
std::string base64(const std::string& s) {
  std::string out;
  json::writeBase64(out, reinterpret_cast<const uint8_t*>(s.data()), s.size());
  return out;
}
}  // namespace

TEST(JsonOut, Integers) {
  EXPECT_EQ(text(int8_t{-128}), "-128");
  EXPECT_EQ(text(uint8_t{255}), "255");
  EXPECT_EQ(text(int16_t{-32768}), "-32768");
  EXPECT_EQ(text(int32_t{2147483647}), "2147483647");
  EXPECT_EQ(text(std::numeric_limits<int64_t>::min()), "-9223372036854775808");
  EXPECT_EQ(text(std::numeric_limits<int64_t>::max()), "9223372036854775807");
  EXPECT_EQ(text(true), "true");
  EXPECT_EQ(text(false), "false");
}

TEST(JsonOut, DoublesReadBackExactly) {
  EXPECT_EQ(text(0.5), "0.5");
  EXPECT_EQ(text(-2.0), "-2");
  EXPECT_EQ(text(1e300), "1.0000000000000001e+300");
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1e6, 1e6);
  for (int k = 0; k < 1000; ++k) {
    const double v = u(rng) * std::pow(10.0, static_cast<int>(rng() % 40) - 20);
    EXPECT_EQ(std::strtod(text(v).c_str(), nullptr), v) << text(v);
  }
  EXPECT_EQ(std::strtod(text(std::numeric_limits<double>::denorm_min()).c_str(), nullptr),
            std::numeric_limits<double>::denorm_min());
  const float f = 0.1f;
  EXPECT_EQ(static_cast<float>(std::strtod(text(f).c_str(), nullptr)), f);
}

TEST(JsonOut, NonFiniteIsNull) {
  EXPECT_EQ(text(std::numeric_limits<double>::quiet_NaN()), "null");
  EXPECT_EQ(text(std::numeric_limits<double>::infinity()), "null");
  EXPECT_EQ(text(-std::numeric_limits<double>::infinity()), "null");
  EXPECT_EQ(text(std::numeric_limits<float>::quiet_NaN()), "null");
  EXPECT_EQ(text(std::vector<double>{1.0, NAN, 2.0}), "[1,null,2]");
}

TEST(JsonOut, StringsAreEscaped) {
  EXPECT_EQ(text(std::string("plain")), "\"plain\"");
  EXPECT_EQ(text(std::string("")), "\"\"");
  EXPECT_EQ(text(std::string("a\"b\\c")), "\"a\\\"b\\\\c\"");
  EXPECT_EQ(text(std::string("l1\nl2\r\t")), "\"l1\\nl2\\r\\t\"");
  EXPECT_EQ(text(std::string("\x01\x1f", 2)), "\"\\u0001\\u001f\"");
  EXPECT_EQ(text(std::string("\0x", 2)), "\"\\u0000x\"");
  EXPECT_EQ(text(std::string("\x7f")), "\"\x7f\"");           // DEL is not a control character in JSON
  EXPECT_EQ(text(std::string("µs → ok")), "\"µs → ok\"");  // UTF-8 as it is
  EXPECT_EQ(text(std::string("/")), "\"/\"");
}

TEST(JsonOut, ArraysAndVectorsNest) {
  EXPECT_EQ(text(std::vector<int32_t>{}), "[]");
  EXPECT_EQ(text(std::vector<int32_t>{1, -2, 3}), "[1,-2,3]");
  const double fixed[3] = {0.5, -1.0, 2.25};
  EXPECT_EQ(text(fixed), "[0.5,-1,2.25]");
  const int16_t grid[2][3] = {{1, 2, 3}, {4, 5, 6}};
  EXPECT_EQ(text(grid), "[[1,2,3],[4,5,6]]");
  const std::vector<std::vector<double>> ragged = {{}, {1.5}, {2, 3}};
  EXPECT_EQ(text(ragged), "[[],[1.5],[2,3]]");
  const std::vector<std::string> names = {"a", "b\"c"};
  EXPECT_EQ(text(names), "[\"a\",\"b\\\"c\"]");
}

TEST(JsonOut, LcmBooleans) {
  std::string out;
  json::writeBoolean(out, int8_t{0});
  out += ' ';
  json::writeBoolean(out, int8_t{1});
  out += ' ';
  json::writeBoolean(out, int8_t{-5});  // any non-zero byte is true
  EXPECT_EQ(out, "false true true");
  out.clear();
  json::writeBoolean(out, std::vector<int8_t>{1, 0, 2});
  EXPECT_EQ(out, "[true,false,true]");
  out.clear();
  const int8_t fixed[2][2] = {{0, 1}, {1, 0}};
  json::writeBoolean(out, fixed);
  EXPECT_EQ(out, "[[false,true],[true,false]]");
}

TEST(JsonOut, Base64Rfc4648Vectors) {
  EXPECT_EQ(base64(""), "\"\"");
  EXPECT_EQ(base64("f"), "\"Zg==\"");
  EXPECT_EQ(base64("fo"), "\"Zm8=\"");
  EXPECT_EQ(base64("foo"), "\"Zm9v\"");
  EXPECT_EQ(base64("foob"), "\"Zm9vYg==\"");
  EXPECT_EQ(base64("fooba"), "\"Zm9vYmE=\"");
  EXPECT_EQ(base64("foobar"), "\"Zm9vYmFy\"");
  // The two last letters of the alphabet and all-ones bytes.
  EXPECT_EQ(base64(std::string("\xfb\xff\xbf", 3)), "\"+/+/\"");
  EXPECT_EQ(base64(std::string("\xff\xff\xff\xff", 4)), "\"/////w==\"");
  EXPECT_EQ(base64(std::string("\0\0\0", 3)), "\"AAAA\"");
}

TEST(JsonOut, Base64RoundTripsThroughADecoder) {
  // A brute-force decoder of the alphabet as the oracle, on random lengths 0..64.
  const std::string alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::mt19937 rng(11);
  for (int n = 0; n <= 64; ++n) {
    std::vector<uint8_t> data(n);
    for (auto& b : data) b = static_cast<uint8_t>(rng());
    std::string out;
    json::writeBytes(out, data);
    ASSERT_GE(out.size(), 2u);
    const std::string body = out.substr(1, out.size() - 2);
    ASSERT_EQ(body.size(), static_cast<std::size_t>((n + 2) / 3 * 4)) << n;
    std::vector<uint8_t> back;
    uint32_t acc = 0;
    int bits = 0;
    for (char c : body) {
      if (c == '=') break;
      const auto pos = alphabet.find(c);
      ASSERT_NE(pos, std::string::npos) << c;
      acc = (acc << 6) | static_cast<uint32_t>(pos);
      bits += 6;
      if (bits >= 8) {
        bits -= 8;
        back.push_back(static_cast<uint8_t>(acc >> bits));
      }
    }
    EXPECT_EQ(back, data) << n;
  }
}

TEST(JsonOut, BytesOfMoreDimensions) {
  std::string out;
  const uint8_t fixed[2] = {'h', 'i'};
  json::writeBytes(out, fixed);
  EXPECT_EQ(out, "\"aGk=\"");
  out.clear();
  json::writeBytes(out, std::vector<std::vector<uint8_t>>{{'f'}, {}, {'f', 'o', 'o'}});
  EXPECT_EQ(out, "[\"Zg==\",\"\",\"Zm9v\"]");
}

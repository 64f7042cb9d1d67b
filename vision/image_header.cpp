#include "vision/image_header.hpp"

#include <cctype>
#include <cstring>
#include <fstream>
#include <vector>

namespace glint::vision {

namespace {

std::uint32_t be32(const unsigned char* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) | p[3];
}
std::uint16_t be16(const unsigned char* p) { return static_cast<std::uint16_t>((p[0] << 8) | p[1]); }
std::int32_t le32(const unsigned char* p) {
  return static_cast<std::int32_t>(std::uint32_t{p[0]} | (std::uint32_t{p[1]} << 8) | (std::uint32_t{p[2]} << 16) |
                                   (std::uint32_t{p[3]} << 24));
}
std::uint16_t le16(const unsigned char* p) { return static_cast<std::uint16_t>(p[0] | (p[1] << 8)); }

std::optional<ImageHeader> fail(std::string* why, const std::string& text) {
  if (why) *why = text;
  return std::nullopt;
}

std::optional<ImageHeader> png(const unsigned char* b, std::size_t n, std::string* why) {
  // Signature, then the IHDR chunk first: length 13, "IHDR", width, height, depth, colour type.
  if (n < 29 || std::memcmp(b + 12, "IHDR", 4) != 0) return fail(why, "PNG without an IHDR chunk first");
  ImageHeader h;
  h.format = "png";
  h.width = be32(b + 16);
  h.height = be32(b + 20);
  h.bits = b[24];
  switch (b[25]) {
    case 0: h.channels = 1; break;
    case 2: h.channels = 3; break;
    case 3: h.channels = 3; h.bits = 8; break;  // palette: decoded to colour
    case 4: h.channels = 2; break;
    case 6: h.channels = 4; break;
    default: return fail(why, "PNG with an unknown colour type " + std::to_string(b[25]));
  }
  return h;
}

std::optional<ImageHeader> bmp(const unsigned char* b, std::size_t n, std::string* why) {
  if (n < 30) return fail(why, "truncated BMP header");
  ImageHeader h;
  h.format = "bmp";
  const std::int64_t w = le32(b + 18), hh = le32(b + 22);
  h.width = w;
  h.height = hh < 0 ? -hh : hh;  // negative: stored top-down
  const int bpp = le16(b + 28);
  h.bits = 8;
  h.channels = bpp <= 8 ? 3 : bpp / 8;  // palette images decode to colour
  if (h.channels < 1 || h.channels > 4) return fail(why, "BMP with " + std::to_string(bpp) + " bits per pixel");
  return h;
}

std::optional<ImageHeader> pnm(const unsigned char* b, std::size_t n, std::string* why) {
  // P2/P5 grey, P3/P6 colour (P1/P4 bitmaps: grey): "Pk w h [maxval]" with blanks and # comments.
  const char kind = static_cast<char>(b[1]);
  std::int64_t v[3] = {0, 0, 1};
  const int want = (kind == '1' || kind == '4') ? 2 : 3;
  std::size_t i = 2;
  for (int k = 0; k < want; ++k) {
    while (i < n && (std::isspace(b[i]) || b[i] == '#')) {
      if (b[i] == '#')
        while (i < n && b[i] != '\n') ++i;
      else
        ++i;
    }
    if (i >= n || !std::isdigit(b[i])) return fail(why, "malformed PNM header");
    std::int64_t x = 0;
    while (i < n && std::isdigit(b[i]) && x < (std::int64_t{1} << 40)) x = x * 10 + (b[i++] - '0');
    v[k] = x;
  }
  ImageHeader h;
  h.format = "pnm";
  h.width = v[0];
  h.height = v[1];
  h.channels = (kind == '3' || kind == '6') ? 3 : 1;
  h.bits = v[2] > 255 ? 16 : 8;
  return h;
}

std::optional<ImageHeader> jpeg(std::ifstream& in, std::string* why) {
  // Segments: FF marker, 2-byte length (including itself). The frame header SOFn (C0-CF but C4
  // DHT, C8 JPG, CC DAC) holds precision, height, width, components. Bounded: 4096 segments.
  in.clear();
  in.seekg(2);
  for (int seg = 0; seg < 4096; ++seg) {
    unsigned char m[4];
    if (!in.read(reinterpret_cast<char*>(m), 2)) break;
    if (m[0] != 0xFF) return fail(why, "malformed JPEG (no marker where one belongs)");
    while (m[1] == 0xFF)  // fill bytes
      if (!in.read(reinterpret_cast<char*>(m + 1), 1)) return fail(why, "truncated JPEG");
    const unsigned char marker = m[1];
    if (marker == 0xD8 || (marker >= 0xD0 && marker <= 0xD7) || marker == 0x01) continue;  // no length
    if (marker == 0xD9 || marker == 0xDA) break;  // end, or scan data before any frame header
    if (!in.read(reinterpret_cast<char*>(m + 2), 2)) break;
    const std::uint16_t len = be16(m + 2);
    if (len < 2) return fail(why, "malformed JPEG segment length");
    if (marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC) {
      unsigned char f[6];
      if (len < 8 || !in.read(reinterpret_cast<char*>(f), 6)) return fail(why, "truncated JPEG frame header");
      ImageHeader h;
      h.format = "jpeg";
      h.bits = f[0];
      h.height = be16(f + 1);
      h.width = be16(f + 3);
      h.channels = f[5];
      return h;
    }
    in.seekg(len - 2, std::ios::cur);
  }
  return fail(why, "JPEG without a frame header");
}

}  // namespace

std::optional<ImageHeader> readImageHeader(const std::string& path, std::string* why) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return fail(why, "cannot open");
  unsigned char b[512];
  in.read(reinterpret_cast<char*>(b), sizeof(b));
  const auto n = static_cast<std::size_t>(in.gcount());
  static const unsigned char kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  if (n >= 8 && std::memcmp(b, kPng, 8) == 0) return png(b, n, why);
  if (n >= 3 && b[0] == 0xFF && b[1] == 0xD8 && b[2] == 0xFF) return jpeg(in, why);
  if (n >= 2 && b[0] == 'B' && b[1] == 'M') return bmp(b, n, why);
  if (n >= 2 && b[0] == 'P' && b[1] >= '1' && b[1] <= '6') return pnm(b, n, why);
  return fail(why, "not a PNG, JPEG, BMP or PGM/PPM file");
}

}  // namespace glint::vision

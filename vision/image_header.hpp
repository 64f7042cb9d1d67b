// The size an image file declares, read from its header without decoding it: a decoder allocates
// width x height x channels before it knows the pixels are there, so a 74-byte PNG that declares
// 100000 x 100000 pixels costs 10 GB (or aborts). Reads at most a few kilobytes of PNG, BMP,
// PGM/PPM headers and walks a JPEG's segments up to its frame header (SOF), bounded.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

namespace glint::vision {

struct ImageHeader {
  std::string format;       // "png", "jpeg", "bmp", "pnm"
  std::int64_t width = 0;
  std::int64_t height = 0;
  int channels = 0;         // 1 grey, 2 grey+alpha, 3 colour, 4 colour+alpha
  int bits = 0;             // per channel sample: 8 or 16 (1..16 for PNG/PNM)
};

// The header of the image file at path; nullopt with *why set when the file cannot be read, is
// not one of the formats above or its header is malformed.
std::optional<ImageHeader> readImageHeader(const std::string& path, std::string* why);

}  // namespace glint::vision

// glint-detect [--threshold T] [--calib FILE] [--roll R --pitch P] IMAGE...
// Each image on its own (no history): static binarization (lit when value > T), connected
// components with 8-connectivity, no minimum area unless --min-area; classes by the single-frame
// rules of vision/detector.hpp (size and sun for background, geometric pairing for
// reflections; without ids). stdout CSV: image,row,col,area,class.
//
// Input it refuses or converts, each said on stderr:
// - a file larger than --max-file-mb, or whose header (read without decoding: PNG, JPEG, BMP,
//   PGM/PPM) declares more than --max-pixels pixels: refused before anything is decoded;
// - colour (and palette) images: converted to grey (OpenCV's BGR to grey, ITU-R BT.601 luma);
// - 16-bit images: scaled to 8 bits by dropping the low bits (--bits B: the sensor's significant
//   bits, so that its full range maps to 0..255); one whose brightest pixel does not exceed the
//   threshold after scaling is said to be dark (nothing can be lit);
// - frames with more than --max-blobs blobs: the largest are kept, the count dropped is said.
// Exit codes: 0 every image was read; 1 some image was refused or unreadable (the others are
// still detected); 2 a rejected command line or calibration.
#include <CLI/CLI.hpp>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "runtime/cli_checks.hpp"
#include "vision/detector.hpp"
#include "vision/image_header.hpp"
#include "vision/ocam_model.hpp"

namespace {

std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) {
    if (c == '"') q += '"';
    q += c;
  }
  return q + "\"";
}

struct Limits {
  double max_pixels = 4096.0 * 4096.0;
  double max_file_mb = 64.0;
  int bits = 16;
  int threshold = 40;  // the detector's, for the dark-image note
};

// The image as mono8, or empty with *why set. Nothing is decoded before the file's size and its
// header's declared size are inside the limits.
cv::Mat readMono8(const std::string& path, const Limits& lim, std::string* why, std::string* note) {
  std::error_code ec;
  const auto bytes = std::filesystem::file_size(path, ec);
  if (ec) {
    *why = "cannot read: " + ec.message();
    return {};
  }
  if (static_cast<double>(bytes) > lim.max_file_mb * 1e6) {
    *why = std::to_string(bytes) + " bytes: larger than --max-file-mb";
    return {};
  }
  const auto header = glint::vision::readImageHeader(path, why);
  if (!header) return {};
  const double pixels = static_cast<double>(header->width) * static_cast<double>(header->height);
  if (header->width <= 0 || header->height <= 0) {
    *why = "declares an empty image";
    return {};
  }
  if (pixels > lim.max_pixels) {
    *why = "declares " + std::to_string(header->width) + "x" + std::to_string(header->height) +
           " pixels: more than --max-pixels";
    return {};
  }
  cv::Mat img;
  try {
    img = cv::imread(path, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    *why = std::string("cannot decode: ") + e.what();
    return {};
  }
  if (img.empty()) {
    *why = "cannot decode";
    return {};
  }
  if (static_cast<double>(img.total()) > lim.max_pixels) {  // a header that lied
    *why = "decodes to more than --max-pixels";
    return {};
  }
  if (img.channels() == 3 || img.channels() == 4) {
    cv::Mat grey;
    cv::cvtColor(img, grey, img.channels() == 3 ? cv::COLOR_BGR2GRAY : cv::COLOR_BGRA2GRAY);
    img = grey;
    *note = "colour image converted to grey";
  } else if (img.channels() == 2) {
    std::vector<cv::Mat> planes;
    cv::split(img, planes);
    img = planes[0];
    *note = "grey+alpha image: alpha ignored";
  } else if (img.channels() != 1) {
    *why = std::to_string(img.channels()) + " channels: not grey or colour";
    return {};
  }
  if (img.depth() == CV_16U) {
    double max_value = 0.0;
    cv::minMaxLoc(img, nullptr, &max_value);
    const int shift = lim.bits - 8;
    cv::Mat out;
    img.convertTo(out, CV_8U, 1.0 / static_cast<double>(1 << shift));
    std::string n = "16-bit image scaled to 8 bits (--bits " + std::to_string(lim.bits) + ")";
    const int max8 = static_cast<int>(std::min(255.0, std::round(max_value / static_cast<double>(1 << shift))));
    if (max8 <= lim.threshold)
      n += "; its brightest pixel " + std::to_string(static_cast<int>(max_value)) + " becomes " +
           std::to_string(max8) + ", not above the threshold " + std::to_string(lim.threshold) +
           ": nothing can be lit (give --bits)";
    *note = note->empty() ? n : *note + "; " + n;
    return out;
  }
  if (img.depth() != CV_8U) {
    *why = "unsupported sample type (8 or 16 bits only)";
    return {};
  }
  return img;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Blob detection on mono8 UV images: CSV image,row,col,area,class"};
  using glint::runtime::cli::InRange;
  glint::vision::DetectorConfig cfg;
  Limits lim;
  std::vector<std::string> images;
  std::string calib;
  double roll = 0.0, pitch = 0.0;
  app.add_option("--threshold,-t", cfg.threshold, "binarization threshold (lit when value > T)")
      ->check(InRange(0, 254))
      ->capture_default_str();
  app.add_option("--min-area", cfg.min_area_px, "smallest blob kept, px")->check(InRange(1, 1e8))->capture_default_str();
  app.add_option("--max-blobs", cfg.max_blobs, "blobs kept per image (the largest)")
      ->check(InRange(1, 100000))
      ->capture_default_str();
  app.add_option("--max-pixels", lim.max_pixels, "largest image accepted, pixels (checked before decoding)")
      ->check(InRange(1, 1e9))
      ->capture_default_str();
  app.add_option("--max-file-mb", lim.max_file_mb, "largest image file accepted, MB")
      ->check(InRange(0.001, 4096))
      ->capture_default_str();
  app.add_option("--bits", lim.bits, "16-bit images: the sensor's significant bits (scaled to 8)")
      ->check(InRange(8, 16))
      ->capture_default_str();
  app.add_option("--calib", calib, "OCamCalib file: pair reflections by gravity-frame azimuth")
      ->check(CLI::ExistingFile);
  app.add_option("--roll", roll, "observer roll, rad (with --calib)")->check(InRange(-M_PI, M_PI));
  app.add_option("--pitch", pitch, "observer pitch, rad (with --calib)")->check(InRange(-M_PI_2, M_PI_2));
  app.add_option("IMAGE", images, "images (grey; colour and 16-bit are converted)")->required();
  if (const int code = glint::runtime::cli::parse(app, argc, argv); code >= 0) return code;
  lim.threshold = cfg.threshold;

  std::unique_ptr<glint::vision::OcamModel> model;
  if (!calib.empty()) {
    try {
      model = std::make_unique<glint::vision::OcamModel>(glint::vision::OcamModel::fromFile(calib));
    } catch (const std::exception& e) {
      std::cerr << "glint-detect: " << e.what() << "\n";
      return 2;
    }
  }
  int bad = 0;
  std::printf("image,row,col,area,class\n");
  for (const auto& path : images) {
    std::string why, note;
    const cv::Mat img = readMono8(path, lim, &why, &note);
    if (img.empty()) {
      std::cerr << "glint-detect: '" << path << "' refused: " << why << "\n";
      ++bad;
      continue;
    }
    if (!note.empty()) std::cerr << "glint-detect: '" << path << "': " << note << "\n";
    int capped = 0;
    const auto blobs = glint::vision::detectSingleFrame(img, cfg, model.get(), roll, pitch, &capped);
    if (capped > 0)
      std::cerr << "glint-detect: '" << path << "': " << blobs.size() + static_cast<std::size_t>(capped)
                << " blobs, more than --max-blobs " << cfg.max_blobs << ": the largest kept, " << capped
                << " dropped\n";
    const std::string name = csvField(path);
    for (const auto& b : blobs)
      std::printf("%s,%.3f,%.3f,%d,%s\n", name.c_str(), b.row, b.col, b.area_px,
                  glint::vision::toString(b.cls));
  }
  std::fflush(stdout);
  return bad ? 1 : 0;
}

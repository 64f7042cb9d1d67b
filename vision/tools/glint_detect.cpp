// glint-detect [--threshold T] [--calib FILE] [--roll R --pitch P] IMAGE...
// Each image on its own (no history): static binarization (lit when value > T), connected
// components with 8-connectivity, no minimum area unless --min-area; classes by the single-frame
// rules of vision/detector.hpp (size and sun for background, geometric pairing for
// reflections; without ids). stdout CSV: image,row,col,area,class.
#include <CLI/CLI.hpp>

#include <opencv2/imgcodecs.hpp>

#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "vision/detector.hpp"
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

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Blob detection on mono8 UV images: CSV image,row,col,area,class"};
  glint::vision::DetectorConfig cfg;
  std::vector<std::string> images;
  std::string calib;
  double roll = 0.0, pitch = 0.0;
  app.add_option("--threshold,-t", cfg.threshold, "binarization threshold (lit when value > T)")
      ->check(CLI::Range(0, 254))
      ->capture_default_str();
  app.add_option("--min-area", cfg.min_area_px, "smallest blob kept, px")->capture_default_str();
  app.add_option("--calib", calib, "OCamCalib file: pair reflections by gravity-frame azimuth")
      ->check(CLI::ExistingFile);
  app.add_option("--roll", roll, "observer roll, rad (with --calib)");
  app.add_option("--pitch", pitch, "observer pitch, rad (with --calib)");
  app.add_option("IMAGE", images, "images (read as grey)")->required();
  CLI11_PARSE(app, argc, argv);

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
    const cv::Mat img = cv::imread(path, cv::IMREAD_GRAYSCALE);
    if (img.empty()) {
      std::cerr << "glint-detect: cannot read image '" << path << "'\n";
      ++bad;
      continue;
    }
    const auto blobs = glint::vision::detectSingleFrame(img, cfg, model.get(), roll, pitch);
    const std::string name = csvField(path);
    for (const auto& b : blobs)
      std::printf("%s,%.3f,%.3f,%d,%s\n", name.c_str(), b.row, b.col, b.area_px,
                  glint::vision::toString(b.cls));
  }
  std::fflush(stdout);
  return bad ? 1 : 0;
}

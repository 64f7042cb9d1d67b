// Lossless test videos for the camera driver: synthetic UV frames (blinking bright discs with the
// swarm's codes on a noisy dark frame of the shipped calibration's size) written with OpenCV's
// VideoWriter as FFV1 in Matroska (else HuffYUV or PNG in AVI), so a read back is pixel exact.
#pragma once

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "agents/detector_front_end.hpp"

namespace glint::testing {

// Frame k: dark level 6 + read noise in [0, 4), and per transmitter t (0..3) a disc of radius 3
// at a fixed place, value 200, lit when its blink code's bit k % 8 is on; transmitter 0 also has a
// dimmer reflection straight below it.
inline std::vector<cv::Mat> blinkingFrames(int n, std::uint64_t seed = 7) {
  const auto& codes = agents::swarmCodeSet();
  cv::RNG rng(seed);
  std::vector<cv::Mat> frames;
  const int spots[4][2] = {{120, 200}, {150, 420}, {200, 600}, {90, 330}};
  for (int k = 0; k < n; ++k) {
    cv::Mat m(480, 752, CV_8UC1);
    rng.fill(m, cv::RNG::UNIFORM, 6, 10);
    for (int t = 0; t < 4; ++t) {
      const auto& code = codes.code(t % static_cast<int>(codes.size()));
      if (!code[static_cast<std::size_t>(k) % code.size()]) continue;
      cv::circle(m, cv::Point(spots[t][1], spots[t][0]), 3, cv::Scalar(200), cv::FILLED);
      if (t == 0) cv::circle(m, cv::Point(spots[t][1], spots[t][0] + 140), 2, cv::Scalar(120), cv::FILLED);
    }
    frames.push_back(m);
  }
  return frames;
}

struct LosslessFormat {
  const char* fourcc;
  const char* extension;
};

// Writes frames (CV_8UC1) to path_base + extension with the first lossless format this OpenCV can
// write; returns the path ("" when none can).
inline std::string writeLosslessVideo(const std::string& path_base, const std::vector<cv::Mat>& frames, double fps,
                                      std::string* fourcc_used = nullptr) {
  const LosslessFormat formats[] = {{"FFV1", ".mkv"}, {"FFV1", ".avi"}, {"HFYU", ".avi"}, {"MPNG", ".avi"}};
  for (const auto& f : formats) {
    const std::string path = path_base + f.extension;
    cv::VideoWriter w(path, cv::CAP_FFMPEG, cv::VideoWriter::fourcc(f.fourcc[0], f.fourcc[1], f.fourcc[2], f.fourcc[3]),
                      fps, frames.at(0).size(), {cv::VIDEOWRITER_PROP_IS_COLOR, 0});
    if (!w.isOpened()) continue;
    for (const auto& m : frames) w.write(m);
    w.release();
    if (fourcc_used) *fourcc_used = f.fourcc;
    return path;
  }
  return {};
}

// A copy of the first `fraction` of the file's bytes.
inline std::string truncatedCopy(const std::string& path, double fraction) {
  std::FILE* in = std::fopen(path.c_str(), "rb");
  if (!in) throw std::runtime_error("cannot read " + path);
  std::vector<char> bytes;
  char buf[65536];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof(buf), in)) > 0;) bytes.insert(bytes.end(), buf, buf + n);
  std::fclose(in);
  const std::string out = path.substr(0, path.rfind('.')) + "_cut" + path.substr(path.rfind('.'));
  std::FILE* o = std::fopen(out.c_str(), "wb");
  std::fwrite(bytes.data(), 1, static_cast<std::size_t>(static_cast<double>(bytes.size()) * fraction), o);
  std::fclose(o);
  return out;
}

}  // namespace glint::testing

// A lossless capture of a camera's frames (glint-sim-agent --camera-capture DIR): every frame,
// in order, into DIR/camera_<id>.mkv as FFV1 (grey, read back bit-exact by OpenCV's FFmpeg
// backend) and one row per frame into the sidecar DIR/camera_<id>.csv:
//   frame_index,utime_us,height_m,roll_rad,pitch_rad
//   0,0,1.25,0.0012,-0.0031
// integers in decimal, doubles as %.17g (they read back to the same bits). glint-camera --frames
// reads the sidecar (agents/camera_driver.hpp). Plain C++/OpenCV: no bus, no logging.
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <memory>
#include <string>

namespace glint::sim {

inline constexpr const char* kCaptureCsvHeader = "frame_index,utime_us,height_m,roll_rad,pitch_rad";

struct CaptureRow {
  std::int64_t frame_index = 0;
  std::int64_t utime_us = 0;
  double height_m = 0.0, roll_rad = 0.0, pitch_rad = 0.0;
};

class CameraCapture {
 public:
  // Creates dir when missing and opens (replacing) both files; throws std::runtime_error naming
  // the file that cannot be opened.
  CameraCapture(const std::string& dir, int camera_owner_id, double frame_rate_hz, cv::Size frame_size_px);
  ~CameraCapture();  // close()
  CameraCapture(const CameraCapture&) = delete;
  CameraCapture& operator=(const CameraCapture&) = delete;

  // One frame (CV_8UC1 of the opened size) and its row. False, counted, when it cannot be
  // written (wrong size or type, after close); firstFailure() says why. A failed CSV write stops
  // the capture (every later frame counted as lost) with the CSV cut back to its last whole row.
  bool write(const cv::Mat& mono8, const CaptureRow& row);
  // Finishes both files (the video's index and trailer); false when the CSV did not close
  // cleanly. Idempotent.
  bool close();

  const std::string& videoPath() const { return video_path_; }
  const std::string& csvPath() const { return csv_path_; }
  std::int64_t framesWritten() const { return frames_written_; }
  std::int64_t writeFailures() const { return write_failures_; }
  const std::string& firstFailure() const { return first_failure_; }

  static std::string videoPathFor(const std::string& dir, int camera_owner_id);
  static std::string csvPathFor(const std::string& dir, int camera_owner_id);

 private:
  bool fail(const std::string& why);

  std::string video_path_, csv_path_;
  cv::Size size_px_;
  struct Writer;
  std::unique_ptr<Writer> writer_;
  int csv_fd_ = -1;
  std::int64_t csv_bytes_ = 0;  // the header and every whole row
  bool stopped_ = false;
  std::int64_t frames_written_ = 0, write_failures_ = 0;
  std::string first_failure_;
};

}  // namespace glint::sim

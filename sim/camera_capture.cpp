#include "sim/camera_capture.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <opencv2/videoio.hpp>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <stdexcept>

namespace glint::sim {

namespace {

// The whole buffer, or false (errno set; a short write as ENOSPC).
bool writeAll(int fd, const char* data, std::size_t n) {
  while (n > 0) {
    const ssize_t w = ::write(fd, data, n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) {
      if (w == 0) errno = ENOSPC;
      return false;
    }
    data += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

}  // namespace

struct CameraCapture::Writer {
  cv::VideoWriter video;
};

std::string CameraCapture::videoPathFor(const std::string& dir, int id) {
  return dir + "/camera_" + std::to_string(id) + ".mkv";
}

std::string CameraCapture::csvPathFor(const std::string& dir, int id) {
  return dir + "/camera_" + std::to_string(id) + ".csv";
}

CameraCapture::CameraCapture(const std::string& dir, int id, double frame_rate_hz, cv::Size frame_size_px)
    : video_path_(videoPathFor(dir, id)),
      csv_path_(csvPathFor(dir, id)),
      size_px_(frame_size_px),
      writer_(std::make_unique<Writer>()) {
  if (dir.empty()) throw std::runtime_error("camera capture: no directory");
  if (!(std::isfinite(frame_rate_hz) && frame_rate_hz > 0.0 && frame_rate_hz <= 1000.0))
    throw std::runtime_error("camera capture: frame rate " + std::to_string(frame_rate_hz) + " Hz out of (0, 1000]");
  if (size_px_.width <= 0 || size_px_.height <= 0) throw std::runtime_error("camera capture: empty frame size");
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir))
    throw std::runtime_error("camera capture: cannot create directory " + dir + (ec ? ": " + ec.message() : ""));
  csv_fd_ = ::open(csv_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (csv_fd_ < 0) throw std::runtime_error("camera capture: cannot open " + csv_path_ + ": " + std::strerror(errno));
  const std::string header = std::string(kCaptureCsvHeader) + "\n";
  if (!writeAll(csv_fd_, header.data(), header.size())) {
    const std::string why = std::strerror(errno);
    ::close(csv_fd_);
    csv_fd_ = -1;
    throw std::runtime_error("camera capture: cannot write " + csv_path_ + ": " + why);
  }
  csv_bytes_ = static_cast<std::int64_t>(header.size());
  // FFV1, grey in and grey out: exact (checked by test_sim_camera's CameraCapture tests).
  const bool ok = writer_->video.open(video_path_, cv::CAP_FFMPEG, cv::VideoWriter::fourcc('F', 'F', 'V', '1'),
                                      frame_rate_hz, size_px_, {cv::VIDEOWRITER_PROP_IS_COLOR, 0});
  if (!ok || !writer_->video.isOpened()) {
    ::close(csv_fd_);
    csv_fd_ = -1;
    throw std::runtime_error("camera capture: OpenCV cannot write FFV1 to " + video_path_ +
                             " (no FFmpeg backend, or the file cannot be created)");
  }
}

CameraCapture::~CameraCapture() { close(); }

bool CameraCapture::fail(const std::string& why) {
  if (write_failures_++ == 0) first_failure_ = why;
  return false;
}

bool CameraCapture::write(const cv::Mat& mono8, const CaptureRow& row) {
  const std::string frame = "frame " + std::to_string(row.frame_index);
  if (stopped_) return fail(frame + ": the capture stopped at a failed write");
  if (csv_fd_ < 0 || !writer_->video.isOpened()) return fail(frame + " after close");
  if (mono8.type() != CV_8UC1 || mono8.size() != size_px_)
    return fail(frame + ": " + std::to_string(mono8.cols) + "x" + std::to_string(mono8.rows) + " type " +
                std::to_string(mono8.type()) + ", the capture's " + std::to_string(size_px_.width) + "x" +
                std::to_string(size_px_.height) + " mono8");
  char line[160];
  const int n = std::snprintf(line, sizeof(line), "%lld,%lld,%.17g,%.17g,%.17g\n", static_cast<long long>(row.frame_index),
                              static_cast<long long>(row.utime_us), row.height_m, row.roll_rad, row.pitch_rad);
  if (n <= 0 || n >= static_cast<int>(sizeof(line))) return fail(frame + ": row too long");
  // OpenCV's VideoWriter::write reports no errors; the CSV's are, at once (one write per row). A
  // video frame without its row would shift every later row: the capture stops there, the CSV cut
  // back to its last whole row.
  writer_->video.write(mono8);
  if (!writeAll(csv_fd_, line, static_cast<std::size_t>(n))) {
    const std::string why = std::strerror(errno);
    stopped_ = true;
    (void)!::ftruncate(csv_fd_, static_cast<off_t>(csv_bytes_));
    return fail(frame + ": cannot write " + csv_path_ + ": " + why + "; the capture stopped");
  }
  csv_bytes_ += n;
  ++frames_written_;
  return true;
}

bool CameraCapture::close() {
  if (writer_ && writer_->video.isOpened()) writer_->video.release();
  if (csv_fd_ < 0) return true;
  const bool ok = ::close(csv_fd_) == 0;
  csv_fd_ = -1;
  if (!ok) fail("cannot finish " + csv_path_ + ": " + std::strerror(errno));
  return ok;
}

}  // namespace glint::sim

// The aircraft's camera driver (glint-camera): frames from a V4L2 device, a video file or a
// GStreamer pipeline through OpenCV's videoio, as mono8 with an exposure time on the bus clock.
// Without --detect it publishes every frame as an image_t on CAMERA_<id> (what glint-agent --camera
// reads, agents/onboard_camera.hpp); with --detect it runs the same DetectorFrontEnd in process and
// publishes BLOBS_<id> directly (no image traffic). Onboard: no simulator.
//
// Sources (--source):
//   /dev/videoN    CAP_V4L2. Fixed exposure (CAP_PROP_AUTO_EXPOSURE = 1, V4L2_EXPOSURE_MANUAL, then
//                  CAP_PROP_EXPOSURE = V4L2_CID_EXPOSURE_ABSOLUTE in its unit of 100 us), fixed gain
//                  (CAP_PROP_GAIN = V4L2_CID_GAIN, the driver's raw unit), CAP_PROP_BUFFERSIZE = 1 (no
//                  stale frames); raw control values (CAP_PROP_MODE = 0: no range normalisation). Every
//                  value is read back; what the driver did not accept is reported (mismatches).
//                  Frame time: the V4L2 buffer timestamp (CAP_PROP_POS_MSEC; CLOCK_MONOTONIC for
//                  drivers flagged V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC, as uvcvideo) plus the current
//                  offset CLOCK_REALTIME - CLOCK_MONOTONIC; a timestamp that maps further than 1 s
//                  from now is not trusted: the read time is used and counted.
//   gst:PIPELINE   CAP_GSTREAMER (the pipeline ends in appsink); frame time = read time (wall).
//   FILE           CAP_FFMPEG (else any backend); frame k at start_utime + k / fps (--fps, else the
//                  container's), read at its own pace or as fast as the bus takes them (--fast).
//   FILE + --frames CSV  the k-th frame's index, exposure utime, height and roll/pitch come from the
//                  CSV's k-th row (glint-sim-agent --camera-capture's sidecar, sim/camera_capture.hpp):
//                    frame_index,utime_us,height_m,roll_rad,pitch_rad
//                  so --detect needs neither ODOM_<id> nor --level-height (--fps, --start-utime and
//                  --level-height are refused with it); paced at the rows' times unless --fast. The
//                  whole CSV is checked at start as hostile input: the header, 5 fields per line,
//                  integers and finite decimals only, frame_index in [0, 2^53] and utime_us within
//                  sanity/bounds.hpp, both strictly increasing, height and roll/pitch within the bounds
//                  (kHeightM, kTiltRad), at most kFramesCsvMaxRows rows of kFramesCsvMaxLineBytes; the
//                  first bad line stops the process at start (exit 2) with "frames CSV PATH:LINE: why".
//                  Video frames beyond the last row are read, counted (extra_frames) and not published;
//                  rows beyond the last video frame are counted as missing_at_end. Gaps in frame_index
//                  (frames the source never delivered) count as drops.
// Grey: CV_8UC1 as is, 8-bit BGR / BGRA as cv::cvtColor to grey (exact for a mono sensor
// delivered as BGR), 16-bit grey (Y10/Y16) shifted to its top 8 bits of the used range.
//
// Counts: frames delivered, drops (timestamp gaps > 1.5 periods: V4L2 via OpenCV exposes no
// sequence numbers; also frames the process could not take in time), read failures. A device
// that disappears is counted, reported and reopened every second; a file that ends (or ends
// early: fewer frames than its container says, a truncated file) stops the process with exit 0.
#pragma once

#include <glint/blob_observation_t.hpp>
#include <glint/image_t.hpp>

#include <CLI/CLI.hpp>
#include <opencv2/core.hpp>

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "agents/camera_source.hpp"
#include "agents/detector_front_end.hpp"
#include "runtime/process.hpp"

namespace glint::agents {

enum class CameraSourceKind { kV4l2, kFile, kGstreamer };

// The kind of a --source string: /dev/video* -> V4L2, gst:... -> GStreamer, anything else a file.
CameraSourceKind cameraSourceKind(const std::string& source);

// The frames CSV (--frames): one row per video frame, in order.
inline constexpr const char* kFramesCsvHeader = "frame_index,utime_us,height_m,roll_rad,pitch_rad";
inline constexpr std::size_t kFramesCsvMaxRows = 4'000'000;  // 18.5 h at 60 Hz
inline constexpr std::size_t kFramesCsvMaxLineBytes = 256;
inline constexpr std::int64_t kFramesCsvMaxFrameIndex = std::int64_t{1} << 53;

struct FrameRow {
  std::int64_t frame_index = 0;
  std::int64_t utime_us = 0;
  double height_m = 0.0, roll_rad = 0.0, pitch_rad = 0.0;
};

// Reads and checks a whole frames CSV; throws std::runtime_error "frames CSV PATH:LINE: why" at the
// first bad line (or when it cannot be read, or has no rows).
std::vector<FrameRow> readFramesCsv(const std::string& path);

struct CameraDriverConfig {
  std::string source;
  std::string frames_csv;  // files: each frame's index, time, height and roll/pitch from this CSV
  double exposure_us = -1.0;  // < 0: leave the device's
  double gain = -1.0;         // < 0: leave the device's
  double fps = 0.0;           // 0: the device's / container's
  bool fast = false;          // files: no pacing
  int width = 0, height = 0;  // V4L2: requested (0: the device's); any source: required when > 0
  std::int64_t start_utime = -1;  // files: time of frame 0, us (-1: the wall clock at open)
  int reopen_after_failures = 3;  // V4L2 / gst: consecutive read failures before the device is reopened
};

// What the device accepted, read back after setting.
struct AcceptedSettings {
  double exposure_us = -1.0;  // -1: not readable
  double gain = -1.0;
  double auto_exposure = -1.0;
  double buffer_size = -1.0;
  double fps = 0.0;
  int width = 0, height = 0;
  std::string fourcc;
  std::string backend;  // OpenCV's videoio backend
  std::vector<std::string> mismatches;  // one line per setting the driver refused or changed
};

struct DriverFrame {
  std::int64_t index = 0;  // counts camera frames: a jump of k > 1 means k - 1 were lost
  std::int64_t utime = 0;  // exposure time, us on the bus clock
  cv::Mat mono8;           // CV_8UC1, owned
  std::optional<ExposureAttitude> attitude;  // --frames: the row's height and roll/pitch
};

struct DriverCounts {
  std::int64_t frames = 0;           // delivered
  std::int64_t drops = 0;            // lost at the device (timestamp gaps)
  std::int64_t read_failures = 0;    // reads that gave no frame (device gone, decode error)
  std::int64_t refused = 0;          // frames of the wrong size or format
  std::int64_t time_fallbacks = 0;   // V4L2 timestamps not trusted: read time used
  std::int64_t reopens = 0;
  std::int64_t missing_at_end = 0;   // files: frames the container (--frames: the CSV) announced but that never came
  std::int64_t extra_frames = 0;     // --frames: video frames beyond the CSV's rows (read, not delivered)
};

enum class ReadResult { kFrame, kEnd, kFailed, kRefused };

// The synchronous driver: opens in the constructor (throws std::runtime_error with a clear line
// when the source cannot be opened), read() blocks for one frame (files: paced unless fast).
class CameraDriver {
 public:
  explicit CameraDriver(CameraDriverConfig config);
  ~CameraDriver();
  CameraDriver(const CameraDriver&) = delete;
  CameraDriver& operator=(const CameraDriver&) = delete;

  ReadResult read(DriverFrame* out);
  // Releases and opens the source again (a device that came back); false while it is away.
  bool reopen();

  CameraSourceKind kind() const { return kind_; }
  const CameraDriverConfig& config() const { return cfg_; }
  const AcceptedSettings& accepted() const { return accepted_; }
  const DriverCounts& counts() const { return counts_; }
  double periodS() const { return period_s_; }
  std::size_t frameRows() const { return rows_.size(); }  // --frames: the CSV's rows
  std::string why() const { return why_; }  // the last failure or refusal
  int consecutiveFailures() const;

 private:
  bool open();
  void applyV4l2Settings();
  std::int64_t frameTime(std::int64_t read_wall_us);
  void advanceIndex(std::int64_t utime);

  CameraDriverConfig cfg_;
  CameraSourceKind kind_;
  struct Capture;
  std::unique_ptr<Capture> cap_;
  AcceptedSettings accepted_;
  DriverCounts counts_;
  double period_s_ = 0.0;
  double announced_frames_ = 0.0;
  std::int64_t start_utime_ = 0, start_steady_us_ = 0;
  std::int64_t next_index_ = 0, last_utime_ = -1, file_frames_ = 0;
  std::vector<FrameRow> rows_;  // --frames
  std::int64_t last_row_index_ = -1;
  int consecutive_failures_ = 0;
  std::string why_;
  cv::Mat raw_;
};

// A frame as the detector expects it (CV_8UC1): 8-bit grey as is, BGR/BGRA converted, 16-bit grey
// scaled to 8 bits. False (with why) for anything else.
bool toMono8(const cv::Mat& in, cv::Mat* out, std::string* why);
// A CLOCK_MONOTONIC time (ms, as V4L2 buffer timestamps) on the wall clock (us since the epoch),
// with the offset between CLOCK_REALTIME and CLOCK_MONOTONIC now.
std::int64_t monotonicMsToWallUs(double monotonic_ms);

struct CameraProcessSettings {
  CameraDriverConfig driver;
  int camera_id = 0;
  bool detect = false;
  std::string calib;                // --detect (and the frame size when given)
  vision::DetectorConfig detector;  // --threshold, --sigma, --camera-pitch
  double level_height_m = -1.0;     // --detect without odometry: roll = pitch = 0 at this height
                                    // (--frames: the CSV's attitude instead)
  double max_odometry_age_s = 0.2;
};

void addCameraOptions(CLI::App& app, CameraProcessSettings& settings);

// glint-camera as an object on a Process: a reader thread runs the driver and hands frames to the
// bus loop through an eventfd (the bus stays on one thread); the loop publishes CAMERA_<id> or,
// with detect, BLOBS_<id>. Heartbeat detail: the counts and the accepted exposure/gain.
class CameraProcess {
 public:
  // Opens the source (throws on failure: the process exits 2).
  CameraProcess(runtime::Process& process, CameraProcessSettings settings);
  ~CameraProcess();
  CameraProcess(const CameraProcess&) = delete;
  CameraProcess& operator=(const CameraProcess&) = delete;

  std::int64_t published() const { return published_; }
  std::int64_t noAttitude() const { return no_attitude_; }
  DriverCounts counts() const;
  std::string statusDetail() const;

 private:
  struct Shared;
  void readerLoop();
  void onReadable();
  void handle(DriverFrame& frame);

  runtime::Process& process_;
  CameraProcessSettings settings_;
  std::shared_ptr<Shared> shared_;
  std::unique_ptr<DetectorFrontEnd> front_end_;
  std::unique_ptr<OdometryHistory> odometry_;
  std::string image_channel_, blobs_channel_;
  std::int64_t published_ = 0, no_attitude_ = 0;
  std::thread reader_;
};

// main() of glint-camera.
int cameraMain(int argc, char** argv);

}  // namespace glint::agents

#include "agents/blob_publishing.hpp"
#include "agents/camera_driver.hpp"

#include <glint/odometry_t.hpp>
#include <spdlog/spdlog.h>
#include <sys/eventfd.h>
#include <sys/stat.h>
#include <unistd.h>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <stdexcept>

#include "runtime/cli_checks.hpp"
#include "runtime/data_dir.hpp"
#include "sanity/message_checks.hpp"

namespace glint::agents {

namespace {

std::int64_t steadyUs() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

std::string fourccText(double v) {
  const auto c = static_cast<std::uint32_t>(v);
  std::string s;
  for (int k = 0; k < 4; ++k) {
    const char ch = static_cast<char>((c >> (8 * k)) & 0xff);
    s.push_back(ch >= 32 && ch < 127 ? ch : '?');
  }
  return s;
}

bool pathExists(const std::string& path) {
  struct stat st{};
  return ::stat(path.c_str(), &st) == 0;
}

std::string num(double v) {
  char t[32];
  std::snprintf(t, sizeof(t), "%g", v);
  return t;
}

bool parseInt64(const std::string& field, std::int64_t* out) {
  if (field.empty() || field.size() > 20) return false;
  for (std::size_t k = 0; k < field.size(); ++k)
    if (!(std::isdigit(static_cast<unsigned char>(field[k])) || (k == 0 && field[k] == '-' && field.size() > 1)))
      return false;
  errno = 0;
  char* end = nullptr;
  const long long v = std::strtoll(field.c_str(), &end, 10);
  if (errno == ERANGE || end != field.c_str() + field.size()) return false;
  *out = v;
  return true;
}

// A decimal number (%.17g's alphabet: no hex, inf or nan), finite.
bool parseFiniteDouble(const std::string& field, double* out) {
  if (field.empty() || field.size() > 40) return false;
  for (const char c : field)
    if (!(std::isdigit(static_cast<unsigned char>(c)) || c == '-' || c == '+' || c == '.' || c == 'e' || c == 'E'))
      return false;
  char* end = nullptr;
  const double v = std::strtod(field.c_str(), &end);
  if (end != field.c_str() + field.size() || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

// A field as an error message shows it: at most 40 bytes, anything unprintable as '?'.
std::string shown(const std::string& field) {
  std::string t = field.substr(0, 40);
  for (char& c : t)
    if (c < 32 || c > 126) c = '?';
  return t;
}

std::string boundText(const sanity::Bound& b) { return "[" + num(b.lo) + ", " + num(b.hi) + "]"; }

}  // namespace

std::vector<FrameRow> readFramesCsv(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw std::runtime_error("frames CSV " + path + ": cannot open: " + std::strerror(errno));
  std::vector<FrameRow> rows;
  std::int64_t line_no = 0;
  auto error = [&](const std::string& why) {
    std::fclose(f);
    return std::runtime_error("frames CSV " + path + ":" + std::to_string(line_no) + ": " + why);
  };
  auto handle = [&](std::string& line) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line_no == 1) {
      if (line != kFramesCsvHeader) throw error("header is not \"" + std::string(kFramesCsvHeader) + "\"");
      return;
    }
    if (rows.size() >= kFramesCsvMaxRows) throw error("more than " + std::to_string(kFramesCsvMaxRows) + " rows");
    std::string fields[5];
    std::size_t n = 0, from = 0;
    for (std::size_t k = 0; k <= line.size(); ++k) {
      if (k < line.size() && line[k] != ',') continue;
      if (n == 5) throw error("more than 5 fields");
      fields[n++] = line.substr(from, k - from);
      from = k + 1;
    }
    if (n != 5) throw error(line.empty() ? "empty line" : "5 fields expected, " + std::to_string(n) + " found");
    FrameRow r;
    if (!parseInt64(fields[0], &r.frame_index)) throw error("frame_index '" + shown(fields[0]) + "' is not an integer");
    if (!parseInt64(fields[1], &r.utime_us)) throw error("utime_us '" + shown(fields[1]) + "' is not an integer");
    const char* names[3] = {"height_m", "roll_rad", "pitch_rad"};
    double* values[3] = {&r.height_m, &r.roll_rad, &r.pitch_rad};
    for (int k = 0; k < 3; ++k)
      if (!parseFiniteDouble(fields[2 + k], values[k]))
        throw error(std::string(names[k]) + " '" + shown(fields[2 + k]) + "' is not a finite number");
    if (r.frame_index < 0 || r.frame_index > kFramesCsvMaxFrameIndex)
      throw error("frame_index " + std::to_string(r.frame_index) + " out of [0, " +
                  std::to_string(kFramesCsvMaxFrameIndex) + "]");
    if (!sanity::utimeHolds(r.utime_us))
      throw error("utime_us " + std::to_string(r.utime_us) + " out of [" + std::to_string(sanity::bounds::kUtimeMinUs) +
                  ", " + std::to_string(sanity::bounds::kUtimeMaxUs) + "]");
    if (!sanity::bounds::kHeightM.holds(r.height_m))
      throw error("height_m " + num(r.height_m) + " out of " + boundText(sanity::bounds::kHeightM));
    if (!sanity::bounds::kTiltRad.holds(r.roll_rad))
      throw error("roll_rad " + num(r.roll_rad) + " out of " + boundText(sanity::bounds::kTiltRad));
    if (!sanity::bounds::kTiltRad.holds(r.pitch_rad))
      throw error("pitch_rad " + num(r.pitch_rad) + " out of " + boundText(sanity::bounds::kTiltRad));
    if (!rows.empty() && r.frame_index <= rows.back().frame_index)
      throw error("frame_index " + std::to_string(r.frame_index) + " does not increase (previous " +
                  std::to_string(rows.back().frame_index) + ")");
    if (!rows.empty() && r.utime_us <= rows.back().utime_us)
      throw error("utime_us " + std::to_string(r.utime_us) + " does not increase (previous " +
                  std::to_string(rows.back().utime_us) + ")");
    rows.push_back(r);
  };
  std::string line;
  char buf[65536];
  for (std::size_t got; (got = std::fread(buf, 1, sizeof(buf), f)) > 0;) {
    for (std::size_t k = 0; k < got; ++k) {
      if (buf[k] == '\n') {
        handle(line);
        line.clear();
      } else if (line.size() >= kFramesCsvMaxLineBytes) {
        ++line_no;
        throw error("line longer than " + std::to_string(kFramesCsvMaxLineBytes) + " bytes");
      } else {
        line.push_back(buf[k]);
      }
    }
  }
  if (std::ferror(f)) throw error("read error");
  if (!line.empty()) handle(line);  // a last line without its newline
  std::fclose(f);
  if (line_no == 0) throw std::runtime_error("frames CSV " + path + ": empty (no header)");
  if (rows.empty()) throw std::runtime_error("frames CSV " + path + ": no rows after the header");
  return rows;
}

struct CameraDriver::Capture {
  cv::VideoCapture cap;
};

CameraSourceKind cameraSourceKind(const std::string& source) {
  if (source.rfind("/dev/video", 0) == 0) return CameraSourceKind::kV4l2;
  if (source.rfind("gst:", 0) == 0) return CameraSourceKind::kGstreamer;
  return CameraSourceKind::kFile;
}

std::int64_t monotonicMsToWallUs(double monotonic_ms) {
  timespec rt{}, mono{};
  ::clock_gettime(CLOCK_REALTIME, &rt);
  ::clock_gettime(CLOCK_MONOTONIC, &mono);
  const std::int64_t offset_us = (static_cast<std::int64_t>(rt.tv_sec) - mono.tv_sec) * 1000000 +
                                 (static_cast<std::int64_t>(rt.tv_nsec) - mono.tv_nsec) / 1000;
  return static_cast<std::int64_t>(std::llround(monotonic_ms * 1000.0)) + offset_us;
}

bool toMono8(const cv::Mat& in, cv::Mat* out, std::string* why) {
  if (in.empty()) {
    *why = "empty frame";
    return false;
  }
  // Converted frames go to a fresh buffer: *out may share pixels with someone else's frame.
  cv::Mat m;
  switch (in.type()) {
    case CV_8UC1:
      *out = in.isContinuous() ? in : in.clone();
      return true;
    case CV_8UC3:
      cv::cvtColor(in, m, cv::COLOR_BGR2GRAY);
      *out = m;
      return true;
    case CV_8UC4:
      cv::cvtColor(in, m, cv::COLOR_BGRA2GRAY);
      *out = m;
      return true;
    case CV_16UC1: {
      // Y10 / Y16: the top 8 bits of the range the sensor uses (10 bits when nothing exceeds 1023).
      double hi = 0.0;
      cv::minMaxLoc(in, nullptr, &hi);
      const double scale = hi <= 1023.0 ? 255.0 / 1023.0 : 255.0 / 65535.0;
      in.convertTo(m, CV_8U, scale);
      *out = m;
      return true;
    }
    default:
      *why = "unsupported pixel type " + std::to_string(in.type()) + " (" + std::to_string(in.channels()) +
             " channels)";
      return false;
  }
}

CameraDriver::CameraDriver(CameraDriverConfig config)
    : cfg_(std::move(config)), kind_(cameraSourceKind(cfg_.source)), cap_(std::make_unique<Capture>()) {
  if (cfg_.source.empty()) throw std::runtime_error("no --source");
  if (kind_ == CameraSourceKind::kV4l2 && !pathExists(cfg_.source))
    throw std::runtime_error("camera device " + cfg_.source + " does not exist");
  if (kind_ == CameraSourceKind::kFile && !pathExists(cfg_.source))
    throw std::runtime_error("video file " + cfg_.source + " does not exist");
  // OpenCV's V4L2 backend waits up to this many seconds in select() for a frame (default 10): a
  // device that goes silent must not hold the reader longer than a second. Read once by OpenCV.
  ::setenv("OPENCV_VIDEOIO_V4L_SELECT_TIMEOUT", "1", 0);
  if (!cfg_.frames_csv.empty() && kind_ != CameraSourceKind::kFile)
    throw std::runtime_error("--frames needs a video file as --source, not " + cfg_.source);
  if (!cfg_.frames_csv.empty()) rows_ = readFramesCsv(cfg_.frames_csv);
  if (!open()) throw std::runtime_error("cannot open " + cfg_.source + (why_.empty() ? "" : ": " + why_));
  if (!rows_.empty() && announced_frames_ > 0.0 && static_cast<double>(rows_.size()) != announced_frames_)
    spdlog::warn("{}: the frames CSV has {} rows, the container announces {} frames (extra frames are not published, "
                 "missing ones counted)",
                 cfg_.source, rows_.size(), static_cast<std::int64_t>(announced_frames_));
  start_steady_us_ = steadyUs();
  start_utime_ = cfg_.start_utime >= 0 ? cfg_.start_utime : runtime::wallClockMicros();
}

CameraDriver::~CameraDriver() = default;

bool CameraDriver::open() {
  auto& cap = cap_->cap;
  cap.release();
  bool ok = false;
  switch (kind_) {
    case CameraSourceKind::kV4l2:
      ok = cap.open(cfg_.source, cv::CAP_V4L2);
      break;
    case CameraSourceKind::kGstreamer:
      ok = cap.open(cfg_.source.substr(4), cv::CAP_GSTREAMER);
      break;
    case CameraSourceKind::kFile:
      ok = cap.open(cfg_.source, cv::CAP_FFMPEG) || cap.open(cfg_.source, cv::CAP_ANY);
      break;
  }
  if (!ok || !cap.isOpened()) {
    why_ = kind_ == CameraSourceKind::kV4l2 ? "not a V4L2 capture device, busy, or no permission"
                                            : "no OpenCV backend could open it";
    return false;
  }
  accepted_ = AcceptedSettings{};
  if (kind_ == CameraSourceKind::kV4l2) applyV4l2Settings();
  accepted_.fps = cfg_.fps > 0.0 ? cfg_.fps : cap.get(cv::CAP_PROP_FPS);
  accepted_.width = static_cast<int>(cap.get(cv::CAP_PROP_FRAME_WIDTH));
  accepted_.height = static_cast<int>(cap.get(cv::CAP_PROP_FRAME_HEIGHT));
  accepted_.fourcc = fourccText(cap.get(cv::CAP_PROP_FOURCC));
  accepted_.backend = cap.getBackendName();
  if (kind_ == CameraSourceKind::kFile) {
    if (!(std::isfinite(accepted_.fps) && accepted_.fps > 0.0 && accepted_.fps <= 1000.0)) {
      why_ = "the file gives no frame rate: pass --fps";
      return false;
    }
    announced_frames_ = cap.get(cv::CAP_PROP_FRAME_COUNT);
    // FFmpeg opens nearly anything (a text file is "tty" video): a required size catches it here.
    if (cfg_.width > 0 && cfg_.height > 0 && (accepted_.width != cfg_.width || accepted_.height != cfg_.height)) {
      why_ = "frames are " + std::to_string(accepted_.width) + "x" + std::to_string(accepted_.height) + ", the calibration's " +
             std::to_string(cfg_.width) + "x" + std::to_string(cfg_.height);
      return false;
    }
  }
  period_s_ = std::isfinite(accepted_.fps) && accepted_.fps > 0.0 ? 1.0 / accepted_.fps : 0.0;
  for (const auto& m : accepted_.mismatches) spdlog::warn("camera {}: {}", cfg_.source, m);
  return true;
}

void CameraDriver::applyV4l2Settings() {
  auto& cap = cap_->cap;
  AcceptedSettings& a = accepted_;
  cap.set(cv::CAP_PROP_MODE, 0);  // raw control values, no [0, 1) normalisation
  if (cfg_.width > 0 && cfg_.height > 0) {
    cap.set(cv::CAP_PROP_FRAME_WIDTH, cfg_.width);
    cap.set(cv::CAP_PROP_FRAME_HEIGHT, cfg_.height);
  }
  if (cfg_.fps > 0.0 && !cap.set(cv::CAP_PROP_FPS, cfg_.fps)) a.mismatches.push_back("frame rate not settable");
  if (!cap.set(cv::CAP_PROP_BUFFERSIZE, 1)) a.mismatches.push_back("buffer size 1 refused");
  // A grey sensor's own bytes: no conversion to BGR and back.
  const std::string fcc = fourccText(cap.get(cv::CAP_PROP_FOURCC));
  if (fcc == "GREY" || fcc == "Y10 " || fcc == "Y16 ") cap.set(cv::CAP_PROP_CONVERT_RGB, 0);
  if (cfg_.exposure_us >= 0.0) {
    if (!cap.set(cv::CAP_PROP_AUTO_EXPOSURE, 1)) a.mismatches.push_back("manual exposure (auto_exposure=1) refused");
    // V4L2_CID_EXPOSURE_ABSOLUTE counts 100 us.
    if (!cap.set(cv::CAP_PROP_EXPOSURE, cfg_.exposure_us / 100.0)) a.mismatches.push_back("exposure refused");
  }
  if (cfg_.gain >= 0.0 && !cap.set(cv::CAP_PROP_GAIN, cfg_.gain)) a.mismatches.push_back("gain refused");
  // What the driver holds now.
  a.auto_exposure = cap.get(cv::CAP_PROP_AUTO_EXPOSURE);
  const double e = cap.get(cv::CAP_PROP_EXPOSURE);
  a.exposure_us = e >= 0.0 ? e * 100.0 : -1.0;
  a.gain = cap.get(cv::CAP_PROP_GAIN);
  a.buffer_size = cap.get(cv::CAP_PROP_BUFFERSIZE);
  if (cfg_.exposure_us >= 0.0) {
    if (a.auto_exposure != 1.0) a.mismatches.push_back("auto_exposure reads " + num(a.auto_exposure) + ", not 1 (manual)");
    if (!(std::abs(a.exposure_us - std::round(cfg_.exposure_us / 100.0) * 100.0) < 50.0))
      a.mismatches.push_back("exposure reads " + num(a.exposure_us) + " us, asked " + num(cfg_.exposure_us) + " us");
  }
  if (cfg_.gain >= 0.0 && !(std::abs(a.gain - std::round(cfg_.gain)) < 0.5))
    a.mismatches.push_back("gain reads " + num(a.gain) + ", asked " + num(cfg_.gain));
  if (a.buffer_size != 1.0) a.mismatches.push_back("buffer size reads " + num(a.buffer_size) + ", asked 1");
  const double fps = cap.get(cv::CAP_PROP_FPS);
  if (cfg_.fps > 0.0 && !(std::abs(fps - cfg_.fps) < 0.5))
    a.mismatches.push_back("frame rate reads " + num(fps) + ", asked " + num(cfg_.fps));
  const int w = static_cast<int>(cap.get(cv::CAP_PROP_FRAME_WIDTH)), h = static_cast<int>(cap.get(cv::CAP_PROP_FRAME_HEIGHT));
  if (cfg_.width > 0 && cfg_.height > 0 && (w != cfg_.width || h != cfg_.height))
    a.mismatches.push_back("frame size " + std::to_string(w) + "x" + std::to_string(h) + ", asked " +
                           std::to_string(cfg_.width) + "x" + std::to_string(cfg_.height));
}

bool CameraDriver::reopen() {
  ++counts_.reopens;
  if (!pathExists(cfg_.source) && kind_ == CameraSourceKind::kV4l2) {
    cap_->cap.release();
    why_ = cfg_.source + " is gone";
    return false;
  }
  const bool ok = open();
  if (ok) {
    consecutive_failures_ = 0;  // the gap to the next frame is the outage's: counted as drops there
  }
  return ok;
}

std::int64_t CameraDriver::frameTime(std::int64_t read_wall_us) {
  if (kind_ == CameraSourceKind::kFile)
    return start_utime_ + static_cast<std::int64_t>(std::llround(static_cast<double>(file_frames_) * 1e6 / accepted_.fps));
  if (kind_ == CameraSourceKind::kV4l2) {
    const double ms = cap_->cap.get(cv::CAP_PROP_POS_MSEC);
    if (ms > 0.0) {
      const std::int64_t t = monotonicMsToWallUs(ms);
      if (std::abs(t - read_wall_us) <= 1000000) return t;
    }
    ++counts_.time_fallbacks;
  }
  return read_wall_us;
}

void CameraDriver::advanceIndex(std::int64_t utime) {
  if (last_utime_ < 0) return;  // the first frame: index 0
  std::int64_t step = 1;
  if (kind_ != CameraSourceKind::kFile && period_s_ > 0.0) {
    const double periods = static_cast<double>(utime - last_utime_) * 1e-6 / period_s_;
    if (periods > 1.5) step = std::max<std::int64_t>(2, std::llround(periods));
  }
  counts_.drops += step - 1;
  next_index_ += step;
}

ReadResult CameraDriver::read(DriverFrame* out) {
  auto& cap = cap_->cap;
  while (true) {
    const bool with_rows = !rows_.empty();
    const bool has_row = with_rows && static_cast<std::size_t>(file_frames_) < rows_.size();
    if (kind_ == CameraSourceKind::kFile && !cfg_.fast && (!with_rows || has_row)) {
      // Paced at the container's rate, or at the sidecar's frame times.
      const double since_start_us =
          with_rows ? static_cast<double>(rows_[static_cast<std::size_t>(file_frames_)].utime_us - rows_.front().utime_us)
                    : static_cast<double>(file_frames_) * period_s_ * 1e6;
      const auto wait = start_steady_us_ + static_cast<std::int64_t>(since_start_us) - steadyUs();
      if (wait > 0) std::this_thread::sleep_for(std::chrono::microseconds(wait));
    }
    const bool ok = cap.isOpened() && cap.read(raw_);
    const std::int64_t read_wall_us = runtime::wallClockMicros();
    if (!ok || raw_.empty()) {
      if (kind_ == CameraSourceKind::kFile) {
        const auto announced = static_cast<std::int64_t>(announced_frames_ > 0.0 ? announced_frames_ : 0.0);
        const std::int64_t expected = with_rows ? static_cast<std::int64_t>(rows_.size()) : announced;
        if (file_frames_ < announced) ++counts_.read_failures;  // the container promised more: truncated
        if (file_frames_ < expected) {
          counts_.missing_at_end = expected - file_frames_;
          why_ = "file ended early (truncated?): " + std::to_string(file_frames_) + " of " + std::to_string(expected) +
                 (with_rows ? " frames in the frames CSV" : " frames");
        } else {
          why_ = "end of file after " + std::to_string(file_frames_) + " frames";
          if (counts_.extra_frames > 0)
            why_ += ", " + std::to_string(counts_.extra_frames) + " of them beyond the frames CSV's rows (not published)";
        }
        return ReadResult::kEnd;
      }
      ++counts_.read_failures;
      ++consecutive_failures_;
      why_ = "read failed (" + std::to_string(consecutive_failures_) + " in a row)";
      return ReadResult::kFailed;
    }
    consecutive_failures_ = 0;
    if (with_rows && !has_row) {
      ++file_frames_;
      ++counts_.extra_frames;  // no row: no time, height or attitude for it
      continue;
    }
    std::int64_t utime = 0;
    const FrameRow* row = nullptr;
    if (with_rows) {
      row = &rows_[static_cast<std::size_t>(file_frames_)];
      utime = row->utime_us;
      // Gaps in the sidecar's indices are frames the source never delivered.
      if (last_row_index_ >= 0) counts_.drops += row->frame_index - last_row_index_ - 1;
      last_row_index_ = row->frame_index;
    } else {
      utime = frameTime(read_wall_us);
    }
    if (kind_ == CameraSourceKind::kFile) ++file_frames_;
    if (last_utime_ >= 0 && utime <= last_utime_) utime = last_utime_ + 1;  // times strictly increase
    std::string why;
    if (!toMono8(raw_, &out->mono8, &why) ||
        (cfg_.width > 0 && cfg_.height > 0 && (out->mono8.cols != cfg_.width || out->mono8.rows != cfg_.height))) {
      ++counts_.refused;
      why_ = why.empty() ? "frame " + std::to_string(raw_.cols) + "x" + std::to_string(raw_.rows) + ", expected " +
                               std::to_string(cfg_.width) + "x" + std::to_string(cfg_.height)
                         : why;
      return ReadResult::kRefused;
    }
    if (out->mono8.data == raw_.data) out->mono8 = raw_.clone();  // raw_ is reused by the next read
    if (row) {
      next_index_ = row->frame_index;
      out->attitude = ExposureAttitude{row->height_m, row->roll_rad, row->pitch_rad};
    } else {
      advanceIndex(utime);
      out->attitude.reset();
    }
    last_utime_ = utime;
    out->index = next_index_;
    out->utime = utime;
    ++counts_.frames;
    return ReadResult::kFrame;
  }
}

int CameraDriver::consecutiveFailures() const { return consecutive_failures_; }


// ---- glint-camera: the driver as a process ----

struct CameraProcess::Shared {
  std::unique_ptr<CameraDriver> driver;
  std::mutex mutex;
  std::condition_variable cv;
  std::deque<DriverFrame> queue;
  std::size_t capacity = 2;
  bool backpressure = false;  // files: the reader waits for the bus instead of dropping
  bool stop = false, ended = false, lost = false, finished = false;
  std::int64_t queue_drops = 0;
  DriverCounts counts;
  AcceptedSettings accepted;  // a copy: the reader's driver changes its own on reopen
  std::string end_why, lost_why;
  int event_fd = -1;

  ~Shared() {
    if (event_fd >= 0) ::close(event_fd);
  }
  void signal() {
    const std::uint64_t one = 1;
    (void)!::write(event_fd, &one, sizeof(one));
  }
};

void addCameraOptions(CLI::App& app, CameraProcessSettings& s) {
  using runtime::cli::InRange;
  CameraDriverConfig& d = s.driver;
  app.add_option("--source", d.source, "/dev/videoN (V4L2) | FILE (a video) | gst:PIPELINE (ending in appsink)")
      ->required();
  app.add_option("--exposure-us", d.exposure_us, "fixed exposure, us (V4L2: manual exposure; unset: the device's)")
      ->check(InRange(1.0, 1e6));
  app.add_option("--gain", d.gain, "fixed gain, the driver's raw unit (V4L2_CID_GAIN; unset: the device's)")
      ->check(InRange(0.0, 1e6));
  app.add_option("--fps", d.fps, "frame rate, Hz (V4L2: asked of the device; files: overrides the container's)")
      ->check(InRange(1.0, 1000.0));
  app.add_option("--width", d.width, "frame width, px: asked of a V4L2 device, required of every source (default: --calib's)")
      ->check(InRange(1, 10000));
  app.add_option("--height", d.height, "frame height, px (as --width)")->check(InRange(1, 10000));
  app.add_flag("--fast", d.fast, "files: read as fast as the bus takes the frames, not at the frame rate");
  app.add_option("--start-utime", d.start_utime, "files: time of frame 0, us (default: the wall clock at start)")
      ->check(InRange(0.0, 4.1e15));
  app.add_option("--camera-id", s.camera_id, "the camera's id on this aircraft")->check(InRange(0, 255));
  app.add_flag("--detect", s.detect, "run the detector here and publish BLOBS_<id> instead of CAMERA_<id>");
  app.add_option("--calib", s.calib,
                 "OCamCalib calibration (sets the frame size the device must deliver; --detect: default the shipped one)");
  app.add_option("--threshold", s.detector.threshold, "detector binarization threshold (pixel value)")
      ->check(InRange(0, 254));
  app.add_option("--sigma", s.detector.sigma, "reflection extent threshold (pixel value)")->check(InRange(0, 254));
  app.add_option("--camera-pitch", s.detector.mount_pitch_rad, "camera mount pitch, rad down from body x")
      ->check(InRange(-M_PI_2, M_PI_2));
  auto* level = app.add_option("--level-height", s.level_height_m,
                                "--detect without odometry: every frame level (roll = pitch = 0) at this height above the surface, m")
                    ->check(InRange(0.0, 1000.0));
  app.add_option("--frames", d.frames_csv,
                 "files: a frames CSV (header frame_index,utime_us,height_m,roll_rad,pitch_rad; glint-sim-agent "
                 "--camera-capture's camera_<id>.csv): frame k's index, exposure time, height and roll/pitch from row k "
                 "instead of --fps timing and ODOM_<id>. Checked whole at start (a bad line: exit 2, naming it); video "
                 "frames beyond the rows are counted (extra_frames), not published; rows beyond the video count as "
                 "missing_at_end")
      ->excludes(level)
      ->excludes(app.get_option("--fps"))
      ->excludes(app.get_option("--start-utime"));
}

CameraProcess::CameraProcess(runtime::Process& process, CameraProcessSettings settings)
    : process_(process), settings_(std::move(settings)), shared_(std::make_shared<Shared>()) {
  if (process.id() < 0) throw std::invalid_argument("glint-camera needs --id");
  if (settings_.detect && settings_.calib.empty())
    settings_.calib = runtime::dataDir("GLINT_CONFIG_DIR", "config", GLINT_BUILD_TREE_CONFIG_DIR) +
                      "/cameras/calib_results_bf_uv_fe.txt";
  std::optional<vision::OcamModel> model;
  if (!settings_.calib.empty()) {
    model = vision::OcamModel::fromFile(settings_.calib);
    if (settings_.driver.width <= 0) settings_.driver.width = model->width();
    if (settings_.driver.height <= 0) settings_.driver.height = model->height();
  }
  shared_->driver = std::make_unique<CameraDriver>(settings_.driver);
  const CameraDriver& d = *shared_->driver;
  shared_->accepted = d.accepted();
  shared_->backpressure = d.kind() == CameraSourceKind::kFile;
  shared_->capacity = shared_->backpressure ? 4 : 2;
  image_channel_ = runtime::channel("CAMERA", process.id());
  blobs_channel_ = runtime::channel("BLOBS", process.id());
  if (settings_.detect) {
    CameraDescription desc;
    desc.model = *model;
    desc.detector = settings_.detector;
    desc.camera_id = settings_.camera_id;
    front_end_ = std::make_unique<DetectorFrontEnd>(process.id(), desc);
    odometry_ = std::make_unique<OdometryHistory>(process.id(), settings_.max_odometry_age_s);
    if (settings_.level_height_m < 0.0 && settings_.driver.frames_csv.empty())
      process.bus().subscribe<odometry_t>(
          runtime::channel("ODOM", process.id()),
          [this](const odometry_t& odom, const std::string& channel) {
            if (const char* why = sanity::check(odom); *why) return process_.bus().reject(channel, why);
            if (auto why = odometry_->add(odom); !why.empty()) process_.bus().reject(channel, why);
          },
          500);
  }
  shared_->event_fd = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  if (shared_->event_fd < 0) throw std::runtime_error("eventfd failed");
  process.bus().addReadable(shared_->event_fd, [this] { onReadable(); });
  process.setBeforeHeartbeat([this] {
    process_.setDetail(statusDetail());
    std::lock_guard<std::mutex> lock(shared_->mutex);
    process_.setDegraded(shared_->lost || !shared_->accepted.mismatches.empty());
  });
  const AcceptedSettings& a = d.accepted();
  spdlog::info("camera {} open: {}x{} {} at {} Hz, exposure {} us, gain {}; publishing {}", settings_.driver.source,
               a.width, a.height, a.fourcc, a.fps, a.exposure_us, a.gain,
               settings_.detect ? blobs_channel_ : image_channel_);
  reader_ = std::thread([this] { readerLoop(); });
}

CameraProcess::~CameraProcess() {
  std::unique_lock<std::mutex> lock(shared_->mutex);
  shared_->stop = true;
  shared_->cv.notify_all();
  // A reader stuck in a device read (at most OpenCV's select timeout) is left behind rather than
  // waited for: it holds only the shared state, which it keeps alive.
  const bool done = shared_->cv.wait_for(lock, std::chrono::milliseconds(1500), [&] { return shared_->finished; });
  lock.unlock();
  if (done) reader_.join();
  else reader_.detach();
}

void CameraProcess::readerLoop() {
  std::shared_ptr<Shared> s = shared_;  // the thread's own reference (see the destructor)
  CameraDriver& driver = *s->driver;
  while (true) {
    {
      std::lock_guard<std::mutex> lock(s->mutex);
      if (s->stop) break;
    }
    DriverFrame f;
    const ReadResult r = driver.read(&f);
    std::unique_lock<std::mutex> lock(s->mutex);
    s->counts = driver.counts();
    if (r == ReadResult::kFrame) {
      if (s->backpressure) s->cv.wait(lock, [&] { return s->stop || s->queue.size() < s->capacity; });
      if (s->stop) break;
      if (s->queue.size() >= s->capacity) {
        s->queue.pop_front();  // the oldest: a live camera's newest frame is the one worth having
        ++s->queue_drops;
      }
      s->queue.push_back(std::move(f));
      s->signal();
    } else if (r == ReadResult::kEnd) {
      s->ended = true;
      s->end_why = driver.why();
      s->signal();
      break;
    } else if (r == ReadResult::kFailed && driver.consecutiveFailures() >= driver.config().reopen_after_failures) {
      if (!s->lost) spdlog::error("camera {} lost: {}; reopening every second", driver.config().source, driver.why());
      s->lost = true;
      s->lost_why = driver.why();
      lock.unlock();
      bool back = false;
      while (!back) {
        {
          std::unique_lock<std::mutex> wait_lock(s->mutex);
          if (s->cv.wait_for(wait_lock, std::chrono::seconds(1), [&] { return s->stop; })) break;
        }
        back = driver.reopen();
      }
      lock.lock();
      s->counts = driver.counts();
      if (back) {
        s->accepted = driver.accepted();
        s->lost = false;
        spdlog::warn("camera {} back after {} reopen attempts", driver.config().source, driver.counts().reopens);
      }
    }
  }
  std::lock_guard<std::mutex> lock(s->mutex);
  s->finished = true;
  s->cv.notify_all();
}

void CameraProcess::onReadable() {
  std::uint64_t n = 0;
  (void)!::read(shared_->event_fd, &n, sizeof(n));
  std::deque<DriverFrame> frames;
  bool ended = false;
  std::string end_why;
  {
    std::lock_guard<std::mutex> lock(shared_->mutex);
    frames.swap(shared_->queue);
    ended = shared_->ended;
    end_why = shared_->end_why;
    shared_->cv.notify_all();  // room in the queue again
  }
  for (auto& f : frames) handle(f);
  if (ended) {
    const DriverCounts c = counts();
    if (c.missing_at_end > 0) spdlog::warn("{}; {} frames missing", end_why, c.missing_at_end);
    else if (c.extra_frames > 0) spdlog::warn("{}", end_why);
    else spdlog::info("{}", end_why);
    process_.setDetail(statusDetail());
    process_.bus().requestStop();
  }
}

void CameraProcess::handle(DriverFrame& frame) {
  auto& bus = process_.bus();
  if (!front_end_) {
    bus.publish(image_channel_, toImageMessage(frame.mono8, frame.utime, process_.id(), settings_.camera_id));
    ++published_;
    return;
  }
  CameraImage ci;
  ci.frame_index = frame.index;
  ci.utime = frame.utime;
  ci.image = frame.mono8;
  if (frame.attitude) {
    ci.height_m = frame.attitude->height_m;
    ci.roll_rad = frame.attitude->roll_rad;
    ci.pitch_rad = frame.attitude->pitch_rad;
  } else if (settings_.level_height_m >= 0.0) {
    ci.height_m = settings_.level_height_m;
  } else {
    const auto att = odometry_->at(frame.utime);
    if (!att) {
      ++no_attitude_;  // height above the surface unknown: no usable frame
      bus.countDropped();
      return;
    }
    ci.height_m = att->height_m;
    ci.roll_rad = att->roll_rad;
    ci.pitch_rad = att->pitch_rad;
  }
  publishBlobs(bus, blobs_channel_, front_end_->process(ci));
  ++published_;
}

DriverCounts CameraProcess::counts() const {
  std::lock_guard<std::mutex> lock(shared_->mutex);
  DriverCounts c = shared_->counts;
  c.drops += shared_->queue_drops;
  return c;
}

std::string CameraProcess::statusDetail() const {
  const DriverCounts c = counts();
  std::string lost, mismatches;
  AcceptedSettings a;
  {
    std::lock_guard<std::mutex> lock(shared_->mutex);
    if (shared_->lost) lost = " device_lost=\"" + shared_->lost_why + "\"";
    a = shared_->accepted;
  }
  for (const auto& m : a.mismatches) mismatches += (mismatches.empty() ? "" : "; ") + m;
  char t[512];
  std::snprintf(t, sizeof(t),
                "frames=%lld drops=%lld read_failures=%lld refused=%lld missing_at_end=%lld extra_frames=%lld time_fallbacks=%lld "
                "reopens=%lld published=%lld no_attitude=%lld exposure_us=%g gain=%g fps=%g size=%dx%d",
                static_cast<long long>(c.frames), static_cast<long long>(c.drops),
                static_cast<long long>(c.read_failures), static_cast<long long>(c.refused),
                static_cast<long long>(c.missing_at_end), static_cast<long long>(c.extra_frames),
                static_cast<long long>(c.time_fallbacks),
                static_cast<long long>(c.reopens), static_cast<long long>(published_),
                static_cast<long long>(no_attitude_), a.exposure_us, a.gain, a.fps, a.width, a.height);
  return t + lost + (mismatches.empty() ? "" : " mismatches=\"" + mismatches + "\"");
}

int cameraMain(int argc, char** argv) {
  CameraProcessSettings settings;
  std::unique_ptr<CameraProcess> camera;
  const int code = runtime::processMain(
      "glint-camera", argc, argv, [&](CLI::App& app) { addCameraOptions(app, settings); },
      [&](runtime::Process& process) { camera = std::make_unique<CameraProcess>(process, settings); });
  camera.reset();
  return code;
}

}  // namespace glint::agents

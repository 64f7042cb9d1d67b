#include "uwb/uwb_source.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "runtime/serial_port.hpp"

namespace glint::uwb {

namespace {

std::string errnoText() { return std::strerror(errno); }

}  // namespace

bool supportedBaud(int baud) { return runtime::baudConstant(baud) != 0; }

bool isCaptureFile(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw std::runtime_error("--device " + path + ": " + errnoText());
  return S_ISREG(st.st_mode);
}

int openRawSerial(const std::string& path, int baud) {
  try {
    return runtime::openRawSerial(path, baud);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(std::string("--device ") + e.what());
  }
}

CaptureFile::CaptureFile(const std::string& path, bool fast)
    : path_(path), fast_(fast), parser_([this](const linktrack::LinkTrackFrame& frame) {
        queue_.emplace_back(static_cast<int64_t>(unwrap_.unwrap(frame.system_time_ms)), frame);
      }) {
  fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd_ < 0) throw std::runtime_error("--device " + path + ": open: " + errnoText());
}

CaptureFile::~CaptureFile() {
  if (fd_ >= 0) ::close(fd_);
}

void CaptureFile::fill() {
  uint8_t buffer[16384];
  while (!eof_ && queue_.size() < 256) {
    const ssize_t n = ::read(fd_, buffer, sizeof(buffer));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {  // the end (or a read error: the end of what can be read)
      eof_ = true;
      parser_.flush();
      break;
    }
    parser_.feed(buffer, static_cast<std::size_t>(n));
  }
}

bool CaptureFile::finished() {
  fill();
  return eof_ && queue_.empty();
}

int64_t CaptureFile::waitUs(int64_t now_us) {
  fill();
  if (fast_ || queue_.empty() || !started_) return 0;
  const int64_t step_ms = std::max<int64_t>(0, queue_.front().first - last_ms_);
  return std::max<int64_t>(0, due_us_ + step_ms * 1000 - now_us);
}

std::size_t CaptureFile::release(int64_t now_us, std::size_t max_frames, const FrameHandler& on_frame) {
  std::size_t released = 0;
  while (released < max_frames) {
    fill();
    if (queue_.empty()) break;
    const int64_t ms = queue_.front().first;
    if (!started_) {
      started_ = true;
      due_us_ = now_us;
    } else if (!fast_) {
      const int64_t due = due_us_ + std::max<int64_t>(0, ms - last_ms_) * 1000;
      if (now_us < due) break;
      due_us_ = due;
    }
    last_ms_ = ms;
    const auto frame = std::move(queue_.front().second);
    queue_.pop_front();
    on_frame(frame);
    ++released;
  }
  return released;
}

}  // namespace glint::uwb

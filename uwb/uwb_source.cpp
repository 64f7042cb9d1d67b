#include "uwb/uwb_source.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace glint::uwb {

namespace {

std::string errnoText() { return std::strerror(errno); }

speed_t baudConstant(int baud) {
  switch (baud) {
    case 9600: return B9600;
    case 19200: return B19200;
    case 38400: return B38400;
    case 57600: return B57600;
    case 115200: return B115200;
    case 230400: return B230400;
    case 460800: return B460800;
    case 500000: return B500000;
    case 921600: return B921600;
    case 1000000: return B1000000;
    case 1500000: return B1500000;
    case 2000000: return B2000000;
    case 3000000: return B3000000;
    default: return 0;
  }
}

}  // namespace

bool supportedBaud(int baud) { return baudConstant(baud) != 0; }

bool isCaptureFile(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw std::runtime_error("--device " + path + ": " + errnoText());
  return S_ISREG(st.st_mode);
}

int openRawSerial(const std::string& path, int baud) {
  const speed_t speed = baudConstant(baud);
  if (speed == 0) throw std::runtime_error("--baud " + std::to_string(baud) + ": not a supported rate");
  const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw std::runtime_error("--device " + path + ": open: " + errnoText());
  termios tio{};
  if (::tcgetattr(fd, &tio) != 0) {
    const std::string why = errnoText();
    ::close(fd);
    throw std::runtime_error("--device " + path + ": not a terminal device (nor a regular file): " + why);
  }
  ::cfmakeraw(&tio);
  tio.c_cflag |= CLOCAL | CREAD;
  tio.c_cflag &= ~static_cast<tcflag_t>(CRTSCTS | CSTOPB | PARENB);
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  ::cfsetispeed(&tio, speed);
  ::cfsetospeed(&tio, speed);
  if (::tcsetattr(fd, TCSANOW, &tio) != 0) {
    const std::string why = errnoText();
    ::close(fd);
    throw std::runtime_error("--device " + path + ": cannot set raw mode at " + std::to_string(baud) + " baud: " + why);
  }
  return fd;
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

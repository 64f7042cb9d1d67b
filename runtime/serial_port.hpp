// A serial device (or a pseudo-terminal) opened raw: 8N1, no flow control, non-blocking, at one
// of the termios rates. Header-only, no LCM: the autopilot link and the UWB driver share it.
#pragma once

#include <fcntl.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>

namespace glint::runtime {

// The termios constant of a baud rate; 0 for a rate it does not have.
inline speed_t baudConstant(int baud) {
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

// The open file descriptor; throws std::runtime_error "PATH: what failed".
inline int openRawSerial(const std::string& path, int baud) {
  const speed_t speed = baudConstant(baud);
  if (speed == 0) throw std::runtime_error(path + ": unsupported baud rate " + std::to_string(baud));
  const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw std::runtime_error(path + ": open: " + std::strerror(errno));
  auto fail = [&](const std::string& what) {
    const std::string why = std::strerror(errno);
    ::close(fd);
    throw std::runtime_error(path + ": " + what + ": " + why);
  };
  termios tio{};
  if (::tcgetattr(fd, &tio) != 0) fail("not a terminal device");
  ::cfmakeraw(&tio);
  tio.c_cflag |= CLOCAL | CREAD;
  tio.c_cflag &= ~static_cast<tcflag_t>(CRTSCTS | CSTOPB | PARENB);
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  ::cfsetispeed(&tio, speed);
  ::cfsetospeed(&tio, speed);
  if (::tcsetattr(fd, TCSANOW, &tio) != 0) fail("cannot set raw mode at " + std::to_string(baud) + " baud");
  return fd;
}

}  // namespace glint::runtime

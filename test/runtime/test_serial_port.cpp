// runtime/serial_port.hpp: the termios constant of each supported rate (0 for others), and
// openRawSerial on a pseudo-terminal -- raw 8N1 at the asked rate, non-blocking, bytes through
// unchanged -- and its refusals (unsupported rate, missing device, not a terminal).
#include <gtest/gtest.h>

#include <fcntl.h>
#include <stdlib.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>

#include "runtime/serial_port.hpp"

using glint::runtime::baudConstant;
using glint::runtime::openRawSerial;

namespace {
// A pseudo-terminal pair: the master fd and the slave's path.
struct Pty {
  int master = -1;
  std::string slave;
  Pty() {
    master = ::posix_openpt(O_RDWR | O_NOCTTY);
    if (master < 0 || ::grantpt(master) != 0 || ::unlockpt(master) != 0) return;
    slave = ::ptsname(master);
  }
  ~Pty() {
    if (master >= 0) ::close(master);
  }
};
}  // namespace

TEST(SerialPort, BaudConstants) {
  EXPECT_EQ(baudConstant(9600), static_cast<speed_t>(B9600));
  EXPECT_EQ(baudConstant(57600), static_cast<speed_t>(B57600));
  EXPECT_EQ(baudConstant(115200), static_cast<speed_t>(B115200));
  EXPECT_EQ(baudConstant(921600), static_cast<speed_t>(B921600));
  EXPECT_EQ(baudConstant(3000000), static_cast<speed_t>(B3000000));
  for (int bad : {0, -9600, 1, 9601, 14400, 128000, 4000000}) EXPECT_EQ(baudConstant(bad), 0u) << bad;
}

TEST(SerialPort, UnsupportedRateIsRefusedBeforeOpening) {
  try {
    openRawSerial("/nonexistent/tty", 12345);
    FAIL() << "no throw";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/tty: unsupported baud rate 12345");
  }
}

TEST(SerialPort, MissingDeviceNamesPathAndOpen) {
  try {
    openRawSerial("/nonexistent/tty", 115200);
    FAIL() << "no throw";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("/nonexistent/tty: open: ", 0), 0u) << e.what();
  }
}

TEST(SerialPort, NotATerminalIsRefused) {
  try {
    openRawSerial("/dev/null", 115200);
    FAIL() << "no throw";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("/dev/null: not a terminal device: ", 0), 0u) << e.what();
  }
}

TEST(SerialPort, PseudoTerminalOpensRawAtTheRate) {
  Pty pty;
  ASSERT_FALSE(pty.slave.empty()) << "no pseudo-terminal: " << std::strerror(errno);
  const int fd = openRawSerial(pty.slave, 57600);
  ASSERT_GE(fd, 0);
  termios tio{};
  ASSERT_EQ(::tcgetattr(fd, &tio), 0);
  EXPECT_EQ(::cfgetispeed(&tio), static_cast<speed_t>(B57600));
  EXPECT_EQ(::cfgetospeed(&tio), static_cast<speed_t>(B57600));
  EXPECT_EQ(tio.c_cflag & CSIZE, static_cast<tcflag_t>(CS8));
  EXPECT_EQ(tio.c_cflag & (PARENB | CSTOPB | CRTSCTS), 0u);
  EXPECT_NE(tio.c_cflag & CREAD, 0u);
  EXPECT_NE(tio.c_cflag & CLOCAL, 0u);
  EXPECT_EQ(tio.c_lflag & (ICANON | ECHO | ISIG), 0u);
  EXPECT_EQ(tio.c_oflag & OPOST, 0u);
  EXPECT_EQ(tio.c_cc[VMIN], 0);
  EXPECT_EQ(tio.c_cc[VTIME], 0);
  const int flags = ::fcntl(fd, F_GETFL);
  EXPECT_NE(flags & O_NONBLOCK, 0);
  EXPECT_NE(::fcntl(fd, F_GETFD) & FD_CLOEXEC, 0);

  // Non-blocking, VMIN = VTIME = 0: with nothing there a read returns at once with no byte
  // (0, or -1 with EAGAIN).
  unsigned char buf[64];
  errno = 0;
  const ssize_t none = ::read(fd, buf, sizeof buf);
  EXPECT_TRUE(none == 0 || (none == -1 && errno == EAGAIN)) << none << " " << std::strerror(errno);

  // Raw: every byte (CR, LF, ^C, 0x00, 0xFF) arrives unchanged, no echo back.
  const unsigned char sent[] = {0xFE, 0x0D, 0x0A, 0x03, 0x00, 0xFF, 0x7F, 0x11, 0x13};
  ASSERT_EQ(::write(pty.master, sent, sizeof sent), static_cast<ssize_t>(sizeof sent));
  std::size_t got = 0;
  for (int tries = 0; tries < 200 && got < sizeof sent; ++tries) {
    const ssize_t n = ::read(fd, buf + got, sizeof buf - got);
    if (n > 0) got += static_cast<std::size_t>(n);
    else ::usleep(1000);
  }
  ASSERT_EQ(got, sizeof sent);
  EXPECT_EQ(std::memcmp(buf, sent, sizeof sent), 0);
  ::close(fd);
}

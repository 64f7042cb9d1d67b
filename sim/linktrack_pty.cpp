#include "sim/linktrack_pty.hpp"

#include <errno.h>
#include <fcntl.h>
#include <sys/ioctl.h>
#include <stdlib.h>
#include <string.h>
#include <termios.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace glint::sim {

namespace {
std::runtime_error sysError(const std::string& what) { return std::runtime_error(what + ": " + std::strerror(errno)); }
}  // namespace

LinkTrackPty::LinkTrackPty(const std::string& capture_path) {
  master_ = ::posix_openpt(O_RDWR | O_NOCTTY);
  if (master_ < 0) throw sysError("posix_openpt");
  try {
    if (::grantpt(master_) != 0) throw sysError("grantpt");
    if (::unlockpt(master_) != 0) throw sysError("unlockpt");
    char name[128];
    if (::ptsname_r(master_, name, sizeof(name)) != 0) throw sysError("ptsname_r");
    slave_path_ = name;
    slave_ = ::open(name, O_RDWR | O_NOCTTY | O_NONBLOCK);
    if (slave_ < 0) throw sysError("open " + slave_path_);
    // The slave's line discipline is the one the bytes pass: raw there (the master's termios
    // are the same object on Linux, but set where the driver will read).
    termios t{};
    if (::tcgetattr(slave_, &t) != 0) throw sysError("tcgetattr " + slave_path_);
    ::cfmakeraw(&t);
    ::cfsetispeed(&t, B921600);
    ::cfsetospeed(&t, B921600);
    if (::tcsetattr(slave_, TCSANOW, &t) != 0) throw sysError("tcsetattr " + slave_path_);
    const int flags = ::fcntl(master_, F_GETFL);
    if (flags < 0 || ::fcntl(master_, F_SETFL, flags | O_NONBLOCK) != 0) throw sysError("fcntl O_NONBLOCK");
    if (::fcntl(master_, F_SETFD, FD_CLOEXEC) != 0 || ::fcntl(slave_, F_SETFD, FD_CLOEXEC) != 0) throw sysError("fcntl FD_CLOEXEC");
    if (!capture_path.empty()) {
      capture_ = std::fopen(capture_path.c_str(), "wb");
      if (!capture_) throw sysError("open " + capture_path);
    }
  } catch (...) {
    if (slave_ >= 0) ::close(slave_);
    ::close(master_);
    throw;
  }
}

LinkTrackPty::~LinkTrackPty() {
  if (capture_) std::fclose(capture_);
  if (slave_ >= 0) ::close(slave_);
  if (master_ >= 0) ::close(master_);
}

std::size_t LinkTrackPty::flush(EmulatedLinkTrack& radio) {
  std::size_t total = 0;
  uint8_t chunk[4096];
  while (!radio.queued().empty()) {
    const auto& q = radio.queued();
    const std::size_t n = std::min(q.size(), sizeof(chunk));
    std::copy(q.begin(), q.begin() + static_cast<std::ptrdiff_t>(n), chunk);
    const ssize_t w = ::write(master_, chunk, n);
    if (w <= 0) break;  // EAGAIN: the terminal is full; the queue keeps the rest (EIO: nobody reads)
    if (capture_) std::fwrite(chunk, 1, static_cast<std::size_t>(w), capture_);
    radio.consumed(static_cast<std::size_t>(w));
    total += static_cast<std::size_t>(w);
    if (static_cast<std::size_t>(w) < n) break;
  }
  return total;
}

std::size_t LinkTrackPty::drainInput() {
  std::size_t total = 0;
  uint8_t buf[1024];
  for (int k = 0; k < 16; ++k) {
    const ssize_t n = ::read(master_, buf, sizeof(buf));
    if (n <= 0) break;
    total += static_cast<std::size_t>(n);
  }
  return total;
}

std::size_t LinkTrackPty::unread() const {
  int n = 0;
  return ::ioctl(slave_, FIONREAD, &n) == 0 && n > 0 ? static_cast<std::size_t>(n) : 0;
}

void writeFileAtomically(const std::string& path, const std::string& content) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << content;
    if (!out) throw std::runtime_error("cannot write " + tmp);
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw std::runtime_error("cannot rename " + tmp + " to " + path + ": " + ec.message());
}

}  // namespace glint::sim

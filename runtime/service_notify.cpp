#include "runtime/service_notify.hpp"

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

namespace glint::runtime {

namespace {

// A sockaddr_un for "@abstract" or "/path"; false when the name does not fit.
bool socketAddress(const std::string& name, sockaddr_un* addr, socklen_t* length) {
  std::memset(addr, 0, sizeof(*addr));
  addr->sun_family = AF_UNIX;
  if (name.empty() || name.size() >= sizeof(addr->sun_path)) return false;
  if (name[0] != '@' && name[0] != '/') return false;
  std::memcpy(addr->sun_path, name.data(), name.size());
  if (name[0] == '@') addr->sun_path[0] = '\0';  // the abstract namespace: no file, no length limit issues
  *length = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + name.size());
  return true;
}

}  // namespace

ServiceNotifier::ServiceNotifier() {
  const char* socket_name = std::getenv("NOTIFY_SOCKET");
  if (socket_name == nullptr || *socket_name == '\0') return;
  sockaddr_un addr;
  socklen_t length = 0;
  if (!socketAddress(socket_name, &addr, &length)) return;
  const char* pid = std::getenv("WATCHDOG_PID");
  const char* usec = std::getenv("WATCHDOG_USEC");
  if (usec != nullptr && (pid == nullptr || std::strtoll(pid, nullptr, 10) == static_cast<long long>(::getpid()))) {
    char* end = nullptr;
    const long long v = std::strtoll(usec, &end, 10);
    if (end != usec && *end == '\0' && v > 0 && v <= 3600LL * 1000000) watchdog_us_ = v;
  }
  fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (fd_ < 0) return;
  address_.assign(reinterpret_cast<const char*>(&addr), reinterpret_cast<const char*>(&addr) + length);
}

ServiceNotifier::~ServiceNotifier() {
  if (fd_ >= 0) ::close(fd_);
}

bool ServiceNotifier::send(const std::string& state) {
  if (fd_ < 0) return false;
  const ssize_t n = ::sendto(fd_, state.data(), state.size(), MSG_DONTWAIT | MSG_NOSIGNAL,
                             reinterpret_cast<const sockaddr*>(address_.data()), static_cast<socklen_t>(address_.size()));
  if (n != static_cast<ssize_t>(state.size())) return false;
  ++sent_;
  return true;
}

NotifyListener::NotifyListener(const std::string& name) : name_(name) {
  sockaddr_un addr;
  socklen_t length = 0;
  if (!socketAddress(name, &addr, &length)) throw std::runtime_error("notify socket name not usable: " + name);
  fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (fd_ < 0) throw std::runtime_error("socket(AF_UNIX): " + std::string(std::strerror(errno)));
  if (name[0] == '/') ::unlink(name.c_str());
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&addr), length) != 0) {
    const std::string why = std::strerror(errno);
    ::close(fd_);
    fd_ = -1;
    throw std::runtime_error("bind " + name + ": " + why);
  }
}

NotifyListener::~NotifyListener() {
  if (fd_ >= 0) ::close(fd_);
  if (!name_.empty() && name_[0] == '/') ::unlink(name_.c_str());
}

std::vector<std::string> NotifyListener::receive() {
  std::vector<std::string> lines;
  char buf[4096];
  for (int k = 0; k < 64; ++k) {
    const ssize_t n = ::recv(fd_, buf, sizeof(buf), MSG_DONTWAIT);
    if (n <= 0) break;
    std::size_t start = 0;
    const std::string text(buf, static_cast<std::size_t>(n));
    while (start < text.size()) {
      const std::size_t end = text.find('\n', start);
      const std::string line = text.substr(start, end == std::string::npos ? std::string::npos : end - start);
      if (!line.empty()) lines.push_back(line);
      if (end == std::string::npos) break;
      start = end + 1;
    }
  }
  return lines;
}

}  // namespace glint::runtime

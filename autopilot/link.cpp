#include "autopilot/link.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "runtime/serial_port.hpp"

namespace glint::autopilot {

namespace {

std::string errnoText() { return std::strerror(errno); }

uint16_t parsePort(const std::string& text, const std::string& url) {
  if (text.empty() || text.size() > 5 || text.find_first_not_of("0123456789") != std::string::npos)
    throw LinkError("link " + url + ": the port must be a number in 1..65535");
  const long port = std::stol(text);
  if (port < 1 || port > 65535) throw LinkError("link " + url + ": the port must be a number in 1..65535");
  return static_cast<uint16_t>(port);
}

sockaddr_in resolveIpv4(const std::string& host, uint16_t port, const std::string& url) {
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(port);
  if (inet_pton(AF_INET, host.c_str(), &addr.sin_addr) == 1) return addr;
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_DGRAM;
  addrinfo* found = nullptr;
  if (getaddrinfo(host.c_str(), nullptr, &hints, &found) != 0 || found == nullptr)
    throw LinkError("link " + url + ": cannot resolve host '" + host + "'");
  addr.sin_addr = reinterpret_cast<sockaddr_in*>(found->ai_addr)->sin_addr;
  freeaddrinfo(found);
  return addr;
}

int udpSocket(const std::string& url) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) throw LinkError("link " + url + ": socket: " + errnoText());
  return fd;
}

}  // namespace

UdpListenLink::UdpListenLink(const std::string& address, uint16_t port) : address_(address), port_(port) {
  const std::string url = describe();
  fd_ = udpSocket(url);
  const sockaddr_in addr = resolveIpv4(address, port, url);
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) != 0) {
    const std::string why = errnoText();
    ::close(fd_);
    throw LinkError("link " + url + ": bind: " + why);
  }
}

UdpListenLink::~UdpListenLink() {
  if (fd_ >= 0) ::close(fd_);
}

long UdpListenLink::read(uint8_t* buffer, std::size_t capacity) {
  sockaddr_in from{};
  socklen_t from_length = sizeof(from);
  const ssize_t n = ::recvfrom(fd_, buffer, capacity, 0, reinterpret_cast<sockaddr*>(&from), &from_length);
  if (n < 0) return (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) ? 0 : -1;
  if (n > 0) {
    peer_ = from;
    has_peer_ = true;
  }
  return static_cast<long>(n);
}

bool UdpListenLink::write(const uint8_t* data, std::size_t length) {
  if (!has_peer_) return false;
  return ::sendto(fd_, data, length, 0, reinterpret_cast<const sockaddr*>(&peer_), sizeof(peer_)) ==
         static_cast<ssize_t>(length);
}

std::string UdpListenLink::describe() const { return "udpin://" + address_ + ":" + std::to_string(port_); }

UdpPeerLink::UdpPeerLink(const std::string& host, uint16_t port) : host_(host), port_(port) {
  const std::string url = describe();
  const sockaddr_in addr = resolveIpv4(host, port, url);
  fd_ = udpSocket(url);
  // connect(): the kernel then delivers only the peer's datagrams, and send needs no address.
  if (::connect(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) != 0) {
    const std::string why = errnoText();
    ::close(fd_);
    throw LinkError("link " + url + ": connect: " + why);
  }
}

UdpPeerLink::~UdpPeerLink() {
  if (fd_ >= 0) ::close(fd_);
}

long UdpPeerLink::read(uint8_t* buffer, std::size_t capacity) {
  const ssize_t n = ::recv(fd_, buffer, capacity, 0);
  if (n < 0) {
    // ECONNREFUSED: nobody listens at the peer yet (an ICMP reply); not fatal for a datagram link.
    if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR || errno == ECONNREFUSED) return 0;
    return -1;
  }
  return static_cast<long>(n);
}

bool UdpPeerLink::write(const uint8_t* data, std::size_t length) {
  return ::send(fd_, data, length, 0) == static_cast<ssize_t>(length);
}

std::string UdpPeerLink::describe() const { return "udp://" + host_ + ":" + std::to_string(port_); }

SerialLink::SerialLink(const std::string& path, int baud) : path_(path), baud_(baud) {
  try {
    fd_ = runtime::openRawSerial(path, baud);
  } catch (const std::runtime_error& e) {
    throw LinkError(std::string("link serial:") + e.what());
  }
}

SerialLink::~SerialLink() {
  if (fd_ >= 0) ::close(fd_);
}

long SerialLink::read(uint8_t* buffer, std::size_t capacity) {
  const ssize_t n = ::read(fd_, buffer, capacity);
  if (n < 0) return (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) ? 0 : -1;
  return static_cast<long>(n);  // 0 with POLLHUP: the caller sees the hang-up through poll
}

bool SerialLink::write(const uint8_t* data, std::size_t length) {
  return ::write(fd_, data, length) == static_cast<ssize_t>(length);
}

std::string SerialLink::describe() const { return "serial:" + path_ + ":" + std::to_string(baud_); }

std::unique_ptr<Link> openLink(const std::string& url) {
  auto hostPort = [&](const std::string& rest, std::string* host, uint16_t* port) {
    const auto colon = rest.rfind(':');
    if (colon == std::string::npos) throw LinkError("link " + url + ": expected HOST:PORT");
    *host = rest.substr(0, colon);
    *port = parsePort(rest.substr(colon + 1), url);
  };
  std::string host;
  uint16_t port = 0;
  if (url.rfind("udpin://", 0) == 0) {
    hostPort(url.substr(8), &host, &port);
    return std::make_unique<UdpListenLink>(host.empty() ? "0.0.0.0" : host, port);
  }
  if (url.rfind("udp://", 0) == 0) {
    hostPort(url.substr(6), &host, &port);
    if (host.empty()) throw LinkError("link " + url + ": udp:// needs the vehicle's HOST:PORT");
    return std::make_unique<UdpPeerLink>(host, port);
  }
  if (url.rfind("serial:", 0) == 0) {
    std::string rest = url.substr(7);
    int baud = 921600;
    const auto colon = rest.rfind(':');
    if (colon != std::string::npos && colon + 1 < rest.size() &&
        rest.find_first_not_of("0123456789", colon + 1) == std::string::npos) {
      if (rest.size() - colon - 1 > 8) throw LinkError("link " + url + ": baud rate out of range");
      baud = std::stoi(rest.substr(colon + 1));
      rest.resize(colon);
    }
    if (rest.empty()) throw LinkError("link " + url + ": serial: needs a device path");
    return std::make_unique<SerialLink>(rest, baud);
  }
  throw LinkError("link " + url + ": expected udp://HOST:PORT, udpin://[ADDR]:PORT or serial:PATH[:BAUD]");
}

}  // namespace glint::autopilot

#include "view/bounded_server.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstring>
#include <string>

namespace glint::view {

namespace {

using Clock = std::chrono::steady_clock;

// Rounded up, so a poll for it does not wake just before t.
int msUntil(Clock::time_point t) {
  const auto us = std::chrono::duration_cast<std::chrono::microseconds>(t - Clock::now()).count();
  return static_cast<int>(std::max<long long>(0, (us + 999) / 1000));
}

bool waitFor(int fd, short events, int timeout_ms) {
  pollfd p{fd, events, 0};
  int n;
  do n = ::poll(&p, 1, timeout_ms);
  while (n < 0 && errno == EINTR);
  return n > 0;
}

void addressOf(int fd, bool peer, std::string& ip, int& port) {
  sockaddr_storage a{};
  socklen_t len = sizeof(a);
  const int rc = peer ? ::getpeername(fd, reinterpret_cast<sockaddr*>(&a), &len)
                      : ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  ip.clear();
  port = 0;
  if (rc != 0) return;
  char text[INET6_ADDRSTRLEN] = {0};
  if (a.ss_family == AF_INET) {
    const auto* v4 = reinterpret_cast<const sockaddr_in*>(&a);
    ::inet_ntop(AF_INET, &v4->sin_addr, text, sizeof(text));
    port = ntohs(v4->sin_port);
  } else if (a.ss_family == AF_INET6) {
    const auto* v6 = reinterpret_cast<const sockaddr_in6*>(&a);
    ::inet_ntop(AF_INET6, &v6->sin6_addr, text, sizeof(text));
    port = ntohs(v6->sin6_port);
  }
  ip = text;
}

// One connection, read through a buffer of its own: what the library is handed of a request's
// head is counted up to its blank line, and cut at the limits.
class BoundedSocketStream final : public httplib::Stream {
 public:
  BoundedSocketStream(int fd, const ConnectionLimits& limits, int read_timeout_ms, int write_timeout_ms)
      : fd_(fd), limits_(limits), read_timeout_ms_(read_timeout_ms), write_timeout_ms_(write_timeout_ms) {}

  // Waits up to timeout_ms for the next request's first byte; false when none comes.
  bool awaitRequest(int timeout_ms) {
    if (refused_status_ != 0) return false;
    if (begin_ == end_ && !waitFor(fd_, POLLIN, timeout_ms)) return false;
    in_head_ = true;
    head_bytes_ = body_bytes_ = 0;
    terminator_matched_ = 0;
    head_deadline_ = Clock::now() + std::chrono::milliseconds(limits_.head_timeout_ms);
    return true;
  }
  int refusedStatus() const { return refused_status_; }

  bool is_readable() const override { return begin_ < end_ || waitFor(fd_, POLLIN, read_timeout_ms_); }
  bool is_writable() const override {
    if (refused_status_ != 0 || !waitFor(fd_, POLLOUT, write_timeout_ms_)) return false;
    // As the library does: a peer that has closed is found by a peek (0 bytes: gone).
    if (!waitFor(fd_, POLLIN, 0)) return true;
    char byte;
    return ::recv(fd_, &byte, 1, MSG_PEEK | MSG_DONTWAIT) > 0 || begin_ < end_;
  }

  ssize_t read(char* out, size_t size) override {
    if (refused_status_ != 0 || size == 0) return -1;
    if (in_head_ && head_bytes_ >= limits_.max_head_bytes) return refuse(431, "Request Header Fields Too Large");
    if (!in_head_ && body_bytes_ >= limits_.max_body_bytes) return -1;  // the library answers 413/400
    if (begin_ == end_) {
      for (;;) {
        const bool head_deadline_first = in_head_ && msUntil(head_deadline_) <= read_timeout_ms_;
        if (waitFor(fd_, POLLIN, head_deadline_first ? msUntil(head_deadline_) : read_timeout_ms_)) break;
        if (!head_deadline_first) return -1;  // the library's read timeout
        if (Clock::now() >= head_deadline_) return refuse(408, "Request Timeout");
      }
      ssize_t n;
      do n = ::recv(fd_, buffer_.data(), buffer_.size(), 0);
      while (n < 0 && errno == EINTR);
      if (n <= 0) return n;
      begin_ = 0;
      end_ = static_cast<std::size_t>(n);
    }
    std::size_t n = std::min(size, end_ - begin_);
    if (in_head_) {
      n = std::min(n, limits_.max_head_bytes - head_bytes_);
      // Up to the head's blank line at most, so the head's count stops exactly there.
      for (std::size_t k = 0; k < n; ++k) {
        const char c = buffer_[begin_ + k];
        static constexpr char kEnd[] = "\r\n\r\n";
        terminator_matched_ = (c == kEnd[terminator_matched_]) ? terminator_matched_ + 1 : (c == '\r' ? 1 : 0);
        if (terminator_matched_ == 4) {
          n = k + 1;
          in_head_ = false;
          break;
        }
      }
      head_bytes_ += n;
    } else {
      n = std::min(n, limits_.max_body_bytes - body_bytes_);
      body_bytes_ += n;
    }
    std::memcpy(out, buffer_.data() + begin_, n);
    begin_ += n;
    return static_cast<ssize_t>(n);
  }

  ssize_t write(const char* data, size_t size) override {
    if (refused_status_ != 0 || !waitFor(fd_, POLLOUT, write_timeout_ms_)) return -1;
    ssize_t n;
    do n = ::send(fd_, data, size, MSG_NOSIGNAL);
    while (n < 0 && errno == EINTR);
    return n;
  }
  void get_remote_ip_and_port(std::string& ip, int& port) const override { addressOf(fd_, true, ip, port); }
  void get_local_ip_and_port(std::string& ip, int& port) const override { addressOf(fd_, false, ip, port); }
  socket_t socket() const override { return fd_; }

  // After a refusal: the answer is out; what the client still sends is read and dropped for a
  // moment, so closing does not reset the connection before the client has read the answer.
  void drainAfterRefusal() {
    if (refused_status_ == 0) return;
    ::shutdown(fd_, SHUT_WR);
    const auto until = Clock::now() + std::chrono::milliseconds(500);
    std::size_t dropped = 0;
    while (dropped < (4u << 20) && waitFor(fd_, POLLIN, msUntil(until))) {
      const ssize_t n = ::recv(fd_, buffer_.data(), buffer_.size(), 0);
      if (n <= 0) break;
      dropped += static_cast<std::size_t>(n);
    }
  }

 private:
  ssize_t refuse(int status, const char* reason) {
    const std::string text = std::to_string(status) + " " + reason + "\n";
    const std::string answer = "HTTP/1.1 " + std::to_string(status) + " " + reason +
                               "\r\nContent-Type: text/plain; charset=utf-8\r\nContent-Length: " +
                               std::to_string(text.size()) + "\r\nConnection: close\r\n\r\n" + text;
    write(answer.data(), answer.size());
    refused_status_ = status;  // every later read and write fails: the library gives up on it
    return -1;
  }

  int fd_;
  ConnectionLimits limits_;
  int read_timeout_ms_, write_timeout_ms_;
  std::array<char, 16384> buffer_{};
  std::size_t begin_ = 0, end_ = 0;
  bool in_head_ = true;
  std::size_t head_bytes_ = 0, body_bytes_ = 0;
  int terminator_matched_ = 0;  // how much of "\r\n\r\n" the last bytes were
  Clock::time_point head_deadline_{};
  int refused_status_ = 0;
};

}  // namespace

bool BoundedServer::process_and_close_socket(socket_t sock) {
  const int read_timeout_ms = static_cast<int>(read_timeout_sec_ * 1000 + read_timeout_usec_ / 1000);
  const int write_timeout_ms = static_cast<int>(write_timeout_sec_ * 1000 + write_timeout_usec_ / 1000);
  BoundedSocketStream stream(sock, limits_, read_timeout_ms, write_timeout_ms);
  bool ok = false;
  // As the library's keep-alive loop: up to keep_alive_max_count_ requests, each awaited for
  // keep_alive_timeout_sec_ (one poll, where the library wakes every 10 ms).
  for (std::size_t left = keep_alive_max_count_; left > 0 && svr_sock_ != INVALID_SOCKET; --left) {
    if (!stream.awaitRequest(static_cast<int>(keep_alive_timeout_sec_ * 1000))) break;
    bool connection_closed = false;
    ok = process_request(stream, /*close_connection=*/left == 1, connection_closed, nullptr);
    if (stream.refusedStatus() != 0) {
      if (on_refused_) on_refused_(stream.refusedStatus());
      stream.drainAfterRefusal();
      break;
    }
    if (!ok || connection_closed) break;
  }
  ::shutdown(sock, SHUT_RDWR);
  ::close(sock);
  return ok;
}

}  // namespace glint::view

// cpp-httplib's Server with every connection read through a bounded stream.
//
// Debian's cpp-httplib 0.11.4 is a compiled library: its limits are fixed in it (a header line or
// the request line over CPPHTTPLIB_HEADER_MAX_LENGTH / CPPHTTPLIB_REQUEST_URI_MAX_LENGTH, 8 KiB,
// is refused with 400/414, but only after the whole line has been read into memory), and it has
// no limit on the number of header lines (CPPHTTPLIB_HEADER_MAX_COUNT arrived in 0.22). A client
// sending an endless header line or endless header lines would grow the server's memory until it
// died, and one sending a byte every 1.9 s would hold a worker for ever (the read timeout is per
// read). So the connection is read here: the request head (request line and headers) is cut at
// max_head_bytes (431) and at head_timeout_ms from its first byte (408), a body at
// max_body_bytes; within those the library parses and answers as before.
#pragma once

#include <httplib.h>

#include <cstddef>
#include <functional>

namespace glint::view {

struct ConnectionLimits {
  std::size_t max_head_bytes = 32 * 1024;  // request line + headers; browsers send 1-2 KiB
  std::size_t max_body_bytes = 64 * 1024;  // read (and thrown away) past the library's 413
  int head_timeout_ms = 5000;              // the whole head, not one read
};

class BoundedServer : public httplib::Server {
 public:
  explicit BoundedServer(ConnectionLimits limits = {}) : limits_(limits) {}
  // Called for each request refused here (431, 408), which the library's logger never sees.
  void setOnRefused(std::function<void(int status)> f) { on_refused_ = std::move(f); }

 private:
  // Overrides the library's (private virtual) per-connection loop: the same keep-alive loop over
  // the library's process_request, through the bounded stream.
  bool process_and_close_socket(socket_t sock) override;

  ConnectionLimits limits_;
  std::function<void(int)> on_refused_;
};

}  // namespace glint::view

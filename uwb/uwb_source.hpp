// Where glint-uwb's bytes come from (POSIX, no LCM): a serial device or pseudo-terminal opened raw
// (8N1, no flow control, non-blocking) at a baud rate, or a capture file of the module's bytes
// replayed frame by frame at the pace of the frames' own system times (or as fast as possible).
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <string>
#include <utility>

#include "sanity/clock_mapper.hpp"
#include "uwb/linktrack.hpp"

namespace glint::uwb {

// True for a regular file (a capture); false for anything else (a device). Throws
// std::runtime_error when the path cannot be examined.
bool isCaptureFile(const std::string& path);

// Opens a serial device or pseudo-terminal raw at baud (9600 .. 3000000, the termios rates);
// returns the non-blocking descriptor. Throws std::runtime_error naming what is wrong.
int openRawSerial(const std::string& path, int baud);
// Whether baud is one of the termios rates openRawSerial accepts.
bool supportedBaud(int baud);

// A capture file of LinkTrack bytes, read in pieces and parsed; its frames are released at the
// pace of their system times: the first at once, each next one when the caller's clock has
// advanced by its system-time difference from the one before (a step back: at once), or all at
// once with fast. The parser's counts are the file's.
class CaptureFile {
 public:
  CaptureFile(const std::string& path, bool fast);
  ~CaptureFile();
  CaptureFile(const CaptureFile&) = delete;
  CaptureFile& operator=(const CaptureFile&) = delete;

  using FrameHandler = std::function<void(const linktrack::LinkTrackFrame&)>;
  // Hands on the frames due at now_us (µs, any monotonic clock), at most max_frames; returns how many.
  std::size_t release(int64_t now_us, std::size_t max_frames, const FrameHandler& on_frame);
  // Every frame released and the file read to its end.
  bool finished();
  const linktrack::LinkTrackCounts& counts() const { return parser_.counts(); }
  // µs until the next frame is due (0: now or unknown).
  int64_t waitUs(int64_t now_us);

 private:
  void fill();

  int fd_ = -1;
  std::string path_;
  bool fast_;
  bool eof_ = false;
  linktrack::LinkTrackParser parser_;
  sanity::WrapUnwrapper unwrap_;
  std::deque<std::pair<int64_t, linktrack::LinkTrackFrame>> queue_;  // (unwrapped system ms, frame)
  bool started_ = false;
  int64_t last_ms_ = 0, due_us_ = 0;
};

}  // namespace glint::uwb

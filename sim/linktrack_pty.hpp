// A pseudo-terminal standing in for a LinkTrack module's USB serial port: glint-sim holds the
// master (and keeps the slave open, so the terminal never hangs up before or between the
// driver's opens), the driver opens the slave's path (/dev/pts/N) as its serial device. The
// slave is in raw mode (no echo, no CR/LF or XON/XOFF translation: 0x0d, 0x11, 0x13 are frame
// bytes). Writes are non-blocking: what the terminal does not take stays in the module's queue.
#pragma once

#include <cstdio>
#include <memory>
#include <string>

#include "sim/emulated_linktrack.hpp"

namespace glint::sim {

class LinkTrackPty {
 public:
  // Opens the pair; throws std::runtime_error with the failing call. capture_path: "" or a file
  // that receives every byte written to the terminal.
  explicit LinkTrackPty(const std::string& capture_path = "");
  ~LinkTrackPty();
  LinkTrackPty(const LinkTrackPty&) = delete;
  LinkTrackPty& operator=(const LinkTrackPty&) = delete;

  const std::string& slavePath() const { return slave_path_; }
  int masterFd() const { return master_; }
  // Writes what the terminal takes from the module's queue (never blocks); the bytes written.
  std::size_t flush(EmulatedLinkTrack& radio);
  // Reads and discards what the driver wrote to its port (configuration commands): bytes read.
  std::size_t drainInput();
  // Bytes written to the terminal that its reader has not read yet (the slave's input queue).
  std::size_t unread() const;

 private:
  int master_ = -1, slave_ = -1;
  std::string slave_path_;
  std::FILE* capture_ = nullptr;
};

// Writes path's content atomically (a temporary file renamed): a reader never sees half of it.
void writeFileAtomically(const std::string& path, const std::string& content);

}  // namespace glint::sim

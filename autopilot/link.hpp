// The byte links to an autopilot: UDP to a known peer (udp://HOST:PORT: the vehicle listens
// there, as PX4 SITL's and most telemetry radios' UDP ends do), UDP listening (udpin://[ADDR]:PORT:
// answers whoever last sent to it), and a serial port (serial:/dev/ttyACM0[:BAUD], raw 8N1).
// Non-blocking file descriptors, for a poll loop (runtime::Bus::addReadable).
#pragma once

#include <netinet/in.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>

namespace glint::autopilot {

class LinkError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Link {
 public:
  virtual ~Link() = default;
  virtual int fd() const = 0;
  // Reads what is there (never blocks); returns the bytes read, 0 when none, -1 when the link
  // is gone (a serial device unplugged).
  virtual long read(uint8_t* buffer, std::size_t capacity) = 0;
  // Sends one frame; false when it could not be sent (no peer yet, a full buffer), counted by
  // the caller.
  virtual bool write(const uint8_t* data, std::size_t length) = 0;
  virtual std::string describe() const = 0;
};

// Opens a link from its URL; throws LinkError naming what is wrong.
std::unique_ptr<Link> openLink(const std::string& url);

// A UDP socket bound to addr:port (non-blocking), replying to the last sender: udpin://.
class UdpListenLink final : public Link {
 public:
  UdpListenLink(const std::string& address, uint16_t port);
  ~UdpListenLink() override;
  int fd() const override { return fd_; }
  long read(uint8_t* buffer, std::size_t capacity) override;
  bool write(const uint8_t* data, std::size_t length) override;
  std::string describe() const override;
  bool hasPeer() const { return has_peer_; }

 private:
  int fd_ = -1;
  std::string address_;
  uint16_t port_;
  sockaddr_in peer_{};
  bool has_peer_ = false;
};

// A UDP socket sending to host:port from an ephemeral port, reading what comes back: udp://.
class UdpPeerLink final : public Link {
 public:
  UdpPeerLink(const std::string& host, uint16_t port);
  ~UdpPeerLink() override;
  int fd() const override { return fd_; }
  long read(uint8_t* buffer, std::size_t capacity) override;
  bool write(const uint8_t* data, std::size_t length) override;
  std::string describe() const override;

 private:
  int fd_ = -1;
  std::string host_;
  uint16_t port_;
};

// A serial device (or a pseudo-terminal), raw, 8N1, no flow control: serial:PATH[:BAUD].
class SerialLink final : public Link {
 public:
  SerialLink(const std::string& path, int baud);
  ~SerialLink() override;
  int fd() const override { return fd_; }
  long read(uint8_t* buffer, std::size_t capacity) override;
  bool write(const uint8_t* data, std::size_t length) override;
  std::string describe() const override;

 private:
  int fd_ = -1;
  std::string path_;
  int baud_;
};

}  // namespace glint::autopilot

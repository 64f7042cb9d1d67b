// The service manager's notification protocol (systemd's sd_notify, reimplemented: a datagram
// of "KEY=VALUE" lines to the AF_UNIX socket named by $NOTIFY_SOCKET), spoken by every glint
// process and heard by glint-launch, which stands in for systemd when it starts a swarm:
//  - READY=1 once the process's loop runs, STOPPING=1 when it stops;
//  - WATCHDOG=1 every quarter of $WATCHDOG_USEC from the process's own bus loop (a timer), so a
//    loop that hangs (a deadlock, a blocked call, SIGSTOP) stops the pings while a flood or a
//    network partition, which only the bus sees, does not: the channel is local, not LCM.
// $NOTIFY_SOCKET: an absolute path, or "@name" for the abstract namespace; $WATCHDOG_PID, when
// set, must be this process's pid (else the watchdog is someone else's).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace glint::runtime {

class ServiceNotifier {
 public:
  // From the environment; disabled (every call a no-op) without $NOTIFY_SOCKET.
  ServiceNotifier();
  ~ServiceNotifier();
  ServiceNotifier(const ServiceNotifier&) = delete;
  ServiceNotifier& operator=(const ServiceNotifier&) = delete;

  bool enabled() const { return fd_ >= 0; }
  // The watchdog period asked for, us (0: none).
  int64_t watchdogUs() const { return watchdog_us_; }
  // Sends one datagram (never blocks); false if it could not be sent.
  bool send(const std::string& state);
  int64_t sent() const { return sent_; }

 private:
  int fd_ = -1;
  std::vector<char> address_;  // a sockaddr_un, with its length
  int64_t watchdog_us_ = 0, sent_ = 0;
};

// The supervisor's end: a datagram socket bound to one name, read without blocking.
class NotifyListener {
 public:
  // name: "@abstract" or a path (replaced if it exists). Throws std::runtime_error on failure.
  explicit NotifyListener(const std::string& name);
  ~NotifyListener();
  NotifyListener(const NotifyListener&) = delete;
  NotifyListener& operator=(const NotifyListener&) = delete;

  const std::string& name() const { return name_; }
  int fd() const { return fd_; }
  // Every datagram waiting, each split into its lines (at most 64 datagrams of 4 kB a call).
  std::vector<std::string> receive();

 private:
  std::string name_;
  int fd_ = -1;
};

}  // namespace glint::runtime

// glint-view's HTTP side (cpp-httplib, its own threads). Serves a fixed whitelist only:
//   GET /           the page (index.html)        GET /app.js, /style.css  the page's files
//   GET /state      one JSON snapshot (?delay_ms=N: N ms later)            GET /events  Server-Sent Events, the snapshot
//                                                              pushed every push_period_ms
//   POST /control   replay only (when a control handler is given), query parameters; needs the
//                   header X-Glint-View: 1, which a cross-site page cannot send without a CORS
//                   preflight this server never grants.
// Nothing is read from the disk after start (the page's files are loaded then), so no request
// can name a file. Unknown paths 404, other methods 405, oversized requests 400/413/431, and on a
// loopback bind a Host header that is not a loopback name 403 (DNS rebinding).
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <thread>

#include "view/stream_cursor.hpp"

namespace httplib {
class Server;
}

namespace glint::view {

struct HttpOptions {
  std::string bind = "127.0.0.1";
  int port = 8080;               // 0: any free port (tests)
  std::string page_dir;          // holds index.html, app.js, style.css
  int push_period_ms = 50;       // /events: 20 Hz
  int max_event_clients = 8;     // /events streams at once; more get 503
  int max_headers = 64;          // a request with more gets 431
  std::size_t max_head_bytes = 32 * 1024;  // request line + headers; more gets 431, unread
  int head_timeout_ms = 5000;    // for a whole request head (408 after), not one read
};

struct HttpCounters {
  int64_t requests = 0, refused = 0, events_open = 0, events_sent = 0;
};

class ViewServer {
 public:
  // The snapshot as JSON, cheap to call often (the caller caches it per model revision).
  // The snapshot for one observer's page (-1: every observer's estimates).
  using SnapshotSource = std::function<std::shared_ptr<const std::string>(int observer)>;
  // POST /control's query parameters -> the JSON reply; *status 200 or 400.
  using ControlHandler = std::function<std::string(const std::map<std::string, std::string>& params, int* status)>;
  // One /events stream's next push (nullptr: nothing new), given where the stream is; without
  // one, a stream is pushed the snapshot whenever SnapshotSource gives a new one.
  using StreamSource = std::function<std::shared_ptr<const std::string>(int observer, StreamCursor* cursor)>;

  // Loads the page's files; throws std::runtime_error naming a missing one.
  ViewServer(HttpOptions options, SnapshotSource snapshot, ControlHandler control = {}, StreamSource stream = {});
  ~ViewServer();
  ViewServer(const ViewServer&) = delete;
  ViewServer& operator=(const ViewServer&) = delete;

  // Binds (throws std::runtime_error when it cannot) and serves on its own threads.
  void start();
  void stop();
  int port() const { return bound_port_; }
  HttpCounters counters() const;

 private:
  void addRoutes();
  void addEventsRoute();
  bool hostAllowed(const std::string& host) const;

  HttpOptions options_;
  SnapshotSource snapshot_;
  ControlHandler control_;
  StreamSource stream_;
  std::map<std::string, std::pair<std::string, std::string>> files_;  // path -> (content type, body)
  std::unique_ptr<httplib::Server> server_;
  std::thread thread_;
  int bound_port_ = -1;
  bool loopback_ = true;
  std::atomic<bool> stopping_{false};
  std::atomic<int64_t> requests_{0}, refused_{0}, events_open_{0}, events_sent_{0}, delayed_{0};
};

// True for 127.0.0.0/8, ::1 and "localhost".
bool isLoopbackAddress(const std::string& host);

}  // namespace glint::view

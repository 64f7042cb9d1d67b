#include "view/http_server.hpp"

#include <httplib.h>
#include <sys/socket.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "view/bounded_server.hpp"

namespace glint::view {

namespace {

// ?observer=N: the page's observer, whose estimates alone are sent (-1, the default, or anything
// that is not an id in [0, 1023]: all).
int observerParam(const httplib::Request& req) {
  if (!req.has_param("observer")) return -1;
  const std::string v = req.get_param_value("observer");
  if (v.empty() || v.size() > 4 || v.find_first_not_of("0123456789") != std::string::npos) return -1;
  return std::stoi(v);
}
// The page's files: the only paths served besides /state, /events (and /control in a replay).
struct PageFile {
  const char* path;
  const char* file;
  const char* type;
};
constexpr PageFile kPageFiles[] = {
    {"/", "index.html", "text/html; charset=utf-8"},
    {"/app.js", "app.js", "text/javascript; charset=utf-8"},
    {"/style.css", "style.css", "text/css; charset=utf-8"},
};

std::string readWhole(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("glint-view: cannot read the page file " + path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void plain(httplib::Response& res, int status, const std::string& text) {
  res.status = status;
  res.set_content(text + "\n", "text/plain; charset=utf-8");
}

// Route patterns are regular expressions: a page path matches only itself ("." literal).
std::string regexEscape(const std::string& path) {
  std::string out;
  for (char c : path) {
    if (c == '.') out += '\\';
    out += c;
  }
  return out;
}

// "host:port", "[::1]:port", "host" -> the host part.
std::string hostPart(const std::string& host_header) {
  if (!host_header.empty() && host_header.front() == '[') {
    const auto end = host_header.find(']');
    return end == std::string::npos ? host_header : host_header.substr(1, end - 1);
  }
  return host_header.substr(0, host_header.find(':'));
}
}  // namespace

bool isLoopbackAddress(const std::string& host) {
  return host == "localhost" || host == "::1" || host.rfind("127.", 0) == 0;
}

ViewServer::ViewServer(HttpOptions options, SnapshotSource snapshot, ControlHandler control, StreamSource stream)
    : options_(std::move(options)), snapshot_(std::move(snapshot)), control_(std::move(control)), stream_(std::move(stream)) {
  for (const auto& f : kPageFiles) files_[f.path] = {f.type, readWhole(options_.page_dir + "/" + f.file)};
  loopback_ = isLoopbackAddress(options_.bind);
  ConnectionLimits limits;
  limits.max_head_bytes = options_.max_head_bytes;
  limits.head_timeout_ms = options_.head_timeout_ms;
  auto server = std::make_unique<BoundedServer>(limits);
  server->setOnRefused([this](int) {
    ++requests_;
    ++refused_;
  });
  server_ = std::move(server);
  addRoutes();
}

ViewServer::~ViewServer() { stop(); }

bool ViewServer::hostAllowed(const std::string& host) const {
  // Browsers always send Host; a page that rebinds its own name to 127.0.0.1 sends that name.
  if (!loopback_ || host.empty()) return true;
  return isLoopbackAddress(hostPart(host));
}

void ViewServer::addRoutes() {
  httplib::Server& s = *server_;
  // Workers: every /events stream holds one, and a few more for everything else.
  const auto workers = static_cast<std::size_t>(options_.max_event_clients + 4);
  s.new_task_queue = [workers] { return new httplib::ThreadPool(workers); };
  // SO_REUSEADDR only: cpp-httplib's default adds SO_REUSEPORT, which would let a second
  // server (another glint-view, or anything of the same user) share the port unnoticed.
  s.set_socket_options([](socket_t sock) {
    int yes = 1;
    ::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof(yes));
  });
  s.set_read_timeout(2, 0);
  s.set_write_timeout(5, 0);
  s.set_keep_alive_timeout(2);  // an idle keep-alive connection holds a worker: not for long
  s.set_keep_alive_max_count(100);
  s.set_payload_max_length(4096);  // nothing here takes a body; larger ones get 413
  s.set_default_headers({{"X-Content-Type-Options", "nosniff"},
                         {"X-Frame-Options", "DENY"},
                         {"Referrer-Policy", "no-referrer"},
                         {"Cache-Control", "no-store"},
                         {"Content-Security-Policy",
                          "default-src 'self'; script-src 'self'; style-src 'self'; img-src 'self' data:; "
                          "connect-src 'self'; frame-ancestors 'none'"}});

  s.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
    // A head over max_head_bytes never gets here (431, view/bounded_server.hpp); within it
    // cpp-httplib refuses a header line or URI over 8 KiB (400/414, compiled in), and the number
    // of lines, which it does not limit, is limited here.
    if (static_cast<int>(req.headers.size()) > options_.max_headers) {
      plain(res, 431, "too many header fields");
      return httplib::Server::HandlerResponse::Handled;
    }
    if (!hostAllowed(req.get_header_value("Host"))) {
      plain(res, 403, "glint-view answers loopback names only (Host header)");
      return httplib::Server::HandlerResponse::Handled;
    }
    const std::string& m = req.method;
    if (m != "GET" && m != "HEAD" && !(m == "POST" && control_ && req.path == "/control")) {
      res.set_header("Allow", (control_ && req.path == "/control") ? "POST" : "GET, HEAD");
      plain(res, 405, "method not allowed");
      return httplib::Server::HandlerResponse::Handled;
    }
    return httplib::Server::HandlerResponse::Unhandled;
  });

  for (const auto& [path, file] : files_) {
    const auto* f = &file;
    // An exact path: std::regex_match on the decoded path, so no "..", "%2e%2e" or "//" form of
    // another name can match.
    s.Get(regexEscape(path),
          [f](const httplib::Request&, httplib::Response& res) { res.set_content(f->second, f->first.c_str()); });
  }

  s.Get("/state", [this](const httplib::Request& req, httplib::Response& res) {
    // ?delay_ms=N (<= 10 s, two at once): the snapshot as it is N ms later. A headless browser's
    // page holds its load event on one (app.js, ?hold=N), so its DOM is dumped after N ms.
    if (req.has_param("delay_ms")) {
      const std::string text = req.get_param_value("delay_ms");
      char* end = nullptr;
      const long ms = std::strtol(text.c_str(), &end, 10);
      if (text.empty() || text.size() > 5 || *end != '\0' || ms < 0 || ms > 10000) return plain(res, 400, "delay_ms: 0..10000");
      if (delayed_.fetch_add(1) >= 2) {
        --delayed_;
        return plain(res, 503, "too many delayed requests");
      }
      for (long waited = 0; waited < ms && !stopping_; waited += 10) std::this_thread::sleep_for(std::chrono::milliseconds(10));
      --delayed_;
    }
    const auto snap = snapshot_(observerParam(req));
    res.set_content(snap ? *snap : std::string("{}"), "application/json");
  });

  addEventsRoute();

  if (control_) {
    s.Post("/control", [this](const httplib::Request& req, httplib::Response& res) {
      if (req.get_header_value("X-Glint-View") != "1") return plain(res, 403, "needs the header X-Glint-View: 1");
      if (req.params.size() > 8) return plain(res, 400, "too many parameters");
      std::map<std::string, std::string> params;
      for (const auto& [k, v] : req.params) params[k] = v;
      int status = 200;
      const std::string reply = control_(params, &status);
      res.status = status;
      res.set_content(reply, "application/json");
    });
  }

  // Everything else: the library's 404 (or the status a handler set), with a short body.
  s.set_error_handler([](const httplib::Request&, httplib::Response& res) {
    if (res.body.empty()) res.set_content(std::to_string(res.status) + "\n", "text/plain; charset=utf-8");
  });
  s.set_exception_handler([](const httplib::Request&, httplib::Response& res, std::exception_ptr) {
    plain(res, 500, "internal error");
  });
  s.set_logger([this](const httplib::Request&, const httplib::Response& res) {
    ++requests_;
    if (res.status >= 400) ++refused_;
  });
}

void ViewServer::addEventsRoute() {
  httplib::Server& s = *server_;
  s.Get("/events", [this](const httplib::Request& req, httplib::Response& res) {
    const int observer = observerParam(req);
    if (events_open_.fetch_add(1) >= options_.max_event_clients) {
      --events_open_;
      plain(res, 503, "too many event streams");
      return;
    }
    auto last = std::make_shared<std::shared_ptr<const std::string>>();
    auto cursor = std::make_shared<StreamCursor>();
    auto idle_pushes = std::make_shared<int>(0);
    res.set_chunked_content_provider(
        "text/event-stream",
        [this, last, cursor, idle_pushes, observer](size_t, httplib::DataSink& sink) {
          if (stopping_) return false;
          auto snap = stream_ ? stream_(observer, cursor.get()) : snapshot_(observer);
          bool ok = true;
          if (snap && snap != *last) {
            const std::string event = "data: " + *snap + "\n\n";  // the JSON has no newline
            ok = sink.write(event.data(), event.size());
            *last = snap;
            *idle_pushes = 0;
            ++events_sent_;
          } else if (++*idle_pushes * options_.push_period_ms >= 1000) {
            // A comment each second without news: writing is how a closed connection is found
            // (and its worker and its place among max_event_clients freed).
            ok = sink.write(": idle\n\n", 8);
            *idle_pushes = 0;
          }
          ok = ok && sink.is_writable();
          // Sleeps in small steps so stop() is not held up by a stream.
          for (int waited = 0; ok && waited < options_.push_period_ms && !stopping_; waited += 10)
            std::this_thread::sleep_for(std::chrono::milliseconds(std::min(10, options_.push_period_ms - waited)));
          return ok && !stopping_;
        },
        [this](bool) { --events_open_; });
  });
}

void ViewServer::start() {
  if (options_.port == 0) {
    bound_port_ = server_->bind_to_any_port(options_.bind);
    if (bound_port_ <= 0) throw std::runtime_error("glint-view: cannot listen on " + options_.bind);
  } else {
    if (!server_->bind_to_port(options_.bind, options_.port))
      throw std::runtime_error("glint-view: cannot listen on " + options_.bind + ":" + std::to_string(options_.port) +
                               " (in use, or not an address of this host)");
    bound_port_ = options_.port;
  }
  thread_ = std::thread([this] { server_->listen_after_bind(); });
}

void ViewServer::stop() {
  stopping_ = true;
  if (server_) server_->stop();
  if (thread_.joinable()) thread_.join();
}

HttpCounters ViewServer::counters() const {
  return {requests_.load(), refused_.load(), events_open_.load(), events_sent_.load()};
}

}  // namespace glint::view

// The HTTP server against hostile requests: only the whitelist is served, traversal in any
// spelling, unknown paths and methods, oversized headers and URIs, foreign Host headers and
// garbage get clean errors, and the server goes on serving after each.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <fstream>
#include <memory>
#include <thread>
#include <vector>

#include "http_client.hpp"
#include "view/http_server.hpp"

using namespace glint::view;
using namespace glint::view::testing;

namespace {

class ViewHttp : public ::testing::Test {
 protected:
  void SetUp() override {
    HttpOptions o;
    o.port = 0;
    o.page_dir = GLINT_VIEW_PAGE_DIR;
    o.max_event_clients = 2;
    snapshot_ = std::make_shared<const std::string>(R"({"now_utime":42,"mode":"live"})");
    server_ = std::make_unique<ViewServer>(
        o, [this](int) { return std::atomic_load(&snapshot_); },
        [](const std::map<std::string, std::string>& p, int* status) {
          *status = p.count("play") ? 200 : 400;
          return std::string(R"({"ok":true})");
        });
    server_->start();
    port_ = server_->port();
  }
  void TearDown() override { server_->stop(); }
  int status(const std::string& request) { return statusOf(rawRequest(port_, request)); }
  void expectStillServing() { EXPECT_EQ(status(get("/state")), 200) << "the server stopped serving"; }

  std::shared_ptr<const std::string> snapshot_;
  std::unique_ptr<ViewServer> server_;
  int port_ = 0;
};

}  // namespace

TEST_F(ViewHttp, ServesTheWhitelist) {
  const std::string page = rawRequest(port_, get("/"));
  EXPECT_EQ(statusOf(page), 200);
  EXPECT_NE(page.find("<title>glint-view</title>"), std::string::npos);
  EXPECT_NE(page.find("Content-Security-Policy"), std::string::npos);
  EXPECT_EQ(status(get("/app.js")), 200);
  EXPECT_EQ(status(get("/style.css")), 200);
  const std::string state = rawRequest(port_, get("/state"));
  EXPECT_EQ(statusOf(state), 200);
  EXPECT_EQ(body(state), R"({"now_utime":42,"mode":"live"})");
}

TEST_F(ViewHttp, UnknownPathsAndTraversal404) {
  for (const char* path : {"/index.html", "/page/app.js", "/../CMakeLists.txt", "/%2e%2e/CMakeLists.txt",
                           "/%2E%2E/%2E%2E/CMakeLists.txt", "/..%2fCMakeLists.txt", "/app.js/../../../CMakeLists.txt",
                           "//etc/passwd", "/appXjs", "/app.js%00", "/state/../../etc/passwd", "/%252e%252e/x",
                           "/view.md", "/?../../CMakeLists.txt=1x"}) {
    const std::string answer = rawRequest(port_, get(path));
    const int code = statusOf(answer);
    // "/?..." is "/" with a query: the page itself, never a file named in the query.
    if (std::string(path).rfind("/?", 0) == 0) {
      EXPECT_EQ(code, 200) << path;
      EXPECT_NE(answer.find("<title>glint-view</title>"), std::string::npos);
    } else {
      EXPECT_TRUE(code == 404 || code == 400) << path << " gave " << code;
    }
    EXPECT_EQ(answer.find("cmake_minimum_required"), std::string::npos) << path;
    EXPECT_EQ(answer.find("root:"), std::string::npos) << path;
  }
  expectStillServing();
}

TEST_F(ViewHttp, OtherMethodsAreRefused) {
  for (const char* m : {"POST", "PUT", "DELETE", "PATCH", "OPTIONS"}) {
    EXPECT_EQ(status(std::string(m) + " /state HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: 0\r\nConnection: close\r\n\r\n"), 405) << m;
  }
  for (const char* m : {"FOO", "TRACE", "CONNECT", "G\x01T"}) {
    const int code = status(std::string(m) + " /state HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n");
    EXPECT_TRUE(code == 400 || code == 405 || code == -1) << m << " gave " << code;
  }
  // /control takes POST with the header only.
  const std::string control = "POST /control?play=1 HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: 0\r\nConnection: close\r\n";
  EXPECT_EQ(status(control + "\r\n"), 403);
  EXPECT_EQ(status(control + "X-Glint-View: 1\r\n\r\n"), 200);
  EXPECT_EQ(status(get("/control?play=1", "X-Glint-View: 1\r\n")), 404);  // no GET on it
  expectStillServing();
}

TEST_F(ViewHttp, OversizedRequestsAreRefusedCleanly) {
  // One header line beyond cpp-httplib's 8 KiB, a URI beyond it, too many header lines, a body.
  // (A head over 32 KiB is cut before the library sees all of it: 431.)
  const int big_header = status(get("/state", "X-Big: " + std::string(100000, 'a') + "\r\n"));
  EXPECT_TRUE(big_header == 431 || big_header == 400) << big_header;
  EXPECT_EQ(status(get("/state", "X-Big: " + std::string(10000, 'a') + "\r\n")), 400);  // the library's 8 KiB line
  const int long_uri = status(get("/state?" + std::string(20000, 'a')));
  EXPECT_TRUE(long_uri == 414 || long_uri == 400) << long_uri;
  std::string many;
  for (int k = 0; k < 200; ++k) many += "X-H" + std::to_string(k) + ": v\r\n";
  EXPECT_EQ(status(get("/state", many)), 431);
  EXPECT_EQ(status("POST /control?play=1 HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Glint-View: 1\r\nContent-Length: 100000\r\n"
                   "Connection: close\r\n\r\n" + std::string(100000, 'x')),
            413);
  expectStillServing();
}

TEST_F(ViewHttp, ForeignHostAndGarbageAreRefused) {
  EXPECT_EQ(status("GET /state HTTP/1.1\r\nHost: attacker.example:8080\r\nConnection: close\r\n\r\n"), 403);
  EXPECT_EQ(status("GET /state HTTP/1.1\r\nHost: localhost:8080\r\nConnection: close\r\n\r\n"), 200);
  EXPECT_EQ(status("GET /state HTTP/1.1\r\nHost: [::1]:8080\r\nConnection: close\r\n\r\n"), 200);
  for (const std::string& junk : {std::string("\x16\x03\x01\x02\x00garbage", 12), std::string("\r\n\r\n"),
                                 std::string("GET\r\n\r\n"), std::string(5000, '\0'), std::string("GET / HTTP/9.9\r\n\r\n")}) {
    const int code = statusOf(rawRequest(port_, junk, 3000));
    EXPECT_TRUE(code == 400 || code == -1 || code == 505) << code;
  }
  // A client that stops half-way through its headers only costs a worker the read timeout.
  std::thread slow([&] { rawRequest(port_, "GET /state HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Slow:", 2500); });
  expectStillServing();
  slow.join();
  expectStillServing();
}

TEST_F(ViewHttp, EventsStreamAndAreCapped) {
  // Two streams (the cap in this test) get data; a third is refused, the rest still served.
  std::string first, second;
  std::thread a([&] { first = rawRequest(port_, get("/events"), 800, 4096); });
  std::thread b([&] { second = rawRequest(port_, get("/events"), 800, 4096); });
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const int third = status(get("/events"));
  expectStillServing();
  a.join();
  b.join();
  EXPECT_NE(first.find("data: {\"now_utime\":42"), std::string::npos) << first.substr(0, 300);
  EXPECT_NE(second.find("text/event-stream"), std::string::npos);
  EXPECT_EQ(third, 503);
  // The streams ended (found within the 1 s idle comment): a new one is taken again, and a new
  // snapshot is pushed on it.
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));
  std::thread c([&] { first = rawRequest(port_, get("/events"), 600, 8192); });
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  std::atomic_store(&snapshot_, std::make_shared<const std::string>(R"({"now_utime":43})"));
  c.join();
  EXPECT_NE(first.find("data: {\"now_utime\":42"), std::string::npos);
  EXPECT_NE(first.find("data: {\"now_utime\":43}"), std::string::npos);
}

TEST(ViewHttpSetup, MissingPageAndBusyPortAreClearErrors) {
  HttpOptions o;
  o.page_dir = "/nonexistent";
  EXPECT_THROW(ViewServer(o, [](int) { return std::shared_ptr<const std::string>(); }), std::runtime_error);
  o.page_dir = GLINT_VIEW_PAGE_DIR;
  o.port = 0;
  ViewServer one(o, [](int) { return std::shared_ptr<const std::string>(); });
  one.start();
  o.port = one.port();
  ViewServer two(o, [](int) { return std::shared_ptr<const std::string>(); });
  EXPECT_THROW(two.start(), std::runtime_error);
  EXPECT_EQ(statusOf(rawRequest(one.port(), get("/state"))), 200);  // an empty snapshot: "{}"
}

namespace {

// Resident memory of this process (the server runs in it), bytes.
long residentBytes() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6)) * 1024;
  return -1;
}

// Sends header lines without end until the server stops taking them or max_bytes went out;
// the bytes sent and the answer's status (-1: closed without one).
std::pair<std::size_t, int> endlessHead(int port, const std::string& line, std::size_t max_bytes, int timeout_ms) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (fd < 0 || ::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a)) != 0) return {0, -1};
  const std::string start = "GET /state HTTP/1.1\r\nHost: 127.0.0.1\r\n";
  ::send(fd, start.data(), start.size(), MSG_NOSIGNAL);
  std::string chunk;
  while (chunk.size() < 65536) chunk += line;
  std::size_t sent = 0;
  std::string answer;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (std::chrono::steady_clock::now() < deadline) {
    pollfd p{fd, static_cast<short>(POLLIN | (sent < max_bytes ? POLLOUT : 0)), 0};
    if (::poll(&p, 1, 100) <= 0) continue;
    if (p.revents & POLLIN) {
      char buf[4096];
      const ssize_t n = ::recv(fd, buf, sizeof(buf), 0);
      if (n <= 0) break;
      answer.append(buf, static_cast<std::size_t>(n));
      continue;
    }
    if (p.revents & (POLLERR | POLLHUP)) break;
    if (p.revents & POLLOUT) {
      const ssize_t n = ::send(fd, chunk.data(), chunk.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
      if (n < 0 && errno != EAGAIN) break;
      if (n > 0) sent += static_cast<std::size_t>(n);
    }
  }
  ::close(fd);
  return {sent, statusOf(answer)};
}

double secondsToServe(int port, const std::string& path) {
  const auto t0 = std::chrono::steady_clock::now();
  const int code = statusOf(rawRequest(port, get(path), 5000));
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return code == 200 ? s : 1e9;
}

}  // namespace

TEST_F(ViewHttp, HeaderFloodsAreCutAndTheServerServesOn) {
  // 10 000 header lines (~150 kB) and a 1 MB header line: refused (431: over the 32 KiB head,
  // or closed), and the page served at once after each.
  std::string many;
  for (int k = 0; k < 10000; ++k) many += "X-Flood-" + std::to_string(k) + ": v\r\n";
  const int lines = status(get("/state", many));
  EXPECT_TRUE(lines == 431 || lines == -1) << lines;
  EXPECT_LT(secondsToServe(port_, "/"), 1.0);
  const int huge = status(get("/state", "X-Huge: " + std::string(1 << 20, 'h') + "\r\n"));
  EXPECT_TRUE(huge == 431 || huge == -1) << huge;
  EXPECT_LT(secondsToServe(port_, "/"), 1.0);

  // Heads without end (lines, or one line without its newline), eight at once, 256 MB offered
  // each: the server stops reading each after its 32 KiB (and what it drains for 0.5 s), so its
  // memory does not grow with what is sent, and it serves throughout.
  const long rss_before = residentBytes();
  std::vector<std::pair<std::size_t, int>> floods(8);
  std::vector<std::thread> clients;
  for (std::size_t k = 0; k < floods.size(); ++k)
    clients.emplace_back([&, k] { floods[k] = endlessHead(port_, k % 2 ? "X-Flood: vvvvvvvvvvvvvvvv\r\n" : "h", 256u << 20, 4000); });
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const double serve_during_s = secondsToServe(port_, "/");
  for (auto& c : clients) c.join();
  const long rss_growth = residentBytes() - rss_before;
  for (const auto& [sent, code] : floods) {
    EXPECT_LT(sent, 64u << 20) << "the server kept reading a head without end";
    EXPECT_TRUE(code == 431 || code == -1) << code;
  }
  EXPECT_LT(serve_during_s, 2.0);
  EXPECT_LT(rss_growth, 32L << 20) << "memory grew by " << rss_growth << " bytes";
  EXPECT_LT(secondsToServe(port_, "/"), 1.0);
  std::printf("header floods: 10000 lines -> %d, 1 MB line -> %d; 8 endless heads: at most %zu bytes taken each "
              "(answer %d), memory +%ld kB, / served in %.3f s during them\n",
              lines, huge, std::max_element(floods.begin(), floods.end())->first, floods[0].second,
              rss_growth / 1024, serve_during_s);
}

TEST(ViewHttpSlowClient, AHeadTrickledByteByByteIsCutAtItsTimeout) {
  // One byte every 300 ms never trips a read timeout (2 s), but the whole head has 1 s.
  HttpOptions o;
  o.port = 0;
  o.page_dir = GLINT_VIEW_PAGE_DIR;
  o.head_timeout_ms = 1000;
  ViewServer server(o, [](int) { return std::make_shared<const std::string>("{}"); });
  server.start();
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(server.port()));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a)), 0);
  const std::string head = "GET /state HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Slow: " + std::string(100, 's');
  const auto t0 = std::chrono::steady_clock::now();
  std::string answer;
  for (char c : head) {
    if (::send(fd, &c, 1, MSG_NOSIGNAL) != 1) break;
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 300) > 0) {
      char buf[1024];
      const ssize_t n = ::recv(fd, buf, sizeof(buf), 0);
      if (n > 0) answer.append(buf, static_cast<std::size_t>(n));
      break;
    }
  }
  const double cut_after_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ::close(fd);
  EXPECT_EQ(statusOf(answer), 408) << answer.substr(0, 200);
  EXPECT_GT(cut_after_s, 0.9);
  EXPECT_LT(cut_after_s, 2.0);
  EXPECT_EQ(statusOf(rawRequest(server.port(), get("/"))), 200);
  EXPECT_EQ(server.counters().refused, 1);
}

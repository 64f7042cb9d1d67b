// The HTTP server against hostile requests: only the whitelist is served, traversal in any
// spelling, unknown paths and methods, oversized headers and URIs, foreign Host headers and
// garbage get clean errors, and the server goes on serving after each.
#include <gtest/gtest.h>

#include <atomic>
#include <memory>
#include <thread>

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
  EXPECT_EQ(status(get("/state", "X-Big: " + std::string(100000, 'a') + "\r\n")), 400);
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

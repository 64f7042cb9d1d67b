// BoundedServer (view/bounded_server.cpp) on its own, with small limits (1 KiB head, 2 KiB body,
// 300 ms for a head): a head of exactly the limit is served and one byte more is 431; the count
// starts again for each request of a keep-alive connection; a head not finished in time is 408
// however its bytes trickle in; a body is read up to its limit and no further (the handler never
// sees it); each refusal is reported once, and the server serves on.
#include <gtest/gtest.h>
#include <poll.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "http_client.hpp"
#include "view/bounded_server.hpp"

using namespace glint::view;
using namespace glint::view::testing;

namespace {

constexpr std::size_t kHeadLimitBytes = 1024;
constexpr std::size_t kBodyLimitBytes = 2048;

class BoundedServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ConnectionLimits limits;
    limits.max_head_bytes = kHeadLimitBytes;
    limits.max_body_bytes = kBodyLimitBytes;
    limits.head_timeout_ms = 300;
    server_ = std::make_unique<BoundedServer>(limits);
    server_->setOnRefused([this](int status) {
      std::lock_guard<std::mutex> lock(mutex_);
      refused_.push_back(status);
    });
    server_->Get("/x", [](const httplib::Request&, httplib::Response& res) { res.set_content("ok", "text/plain"); });
    server_->Post("/echo", [this](const httplib::Request& req, httplib::Response& res) {
      ++posts_;
      res.set_content(std::to_string(req.body.size()), "text/plain");
    });
    port_ = server_->bind_to_any_port("127.0.0.1");
    ASSERT_GT(port_, 0);
    thread_ = std::thread([this] { server_->listen_after_bind(); });
    while (!server_->is_running()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  void TearDown() override {
    server_->stop();
    thread_.join();
  }
  std::vector<int> refused() {
    std::lock_guard<std::mutex> lock(mutex_);
    return refused_;
  }

  std::unique_ptr<BoundedServer> server_;
  std::thread thread_;
  int port_ = 0;
  std::atomic<int> posts_{0};
  std::mutex mutex_;
  std::vector<int> refused_;
};

// A GET /x whose head (request line to blank line) is exactly `bytes` long.
std::string headOf(std::size_t bytes, bool close = true) {
  const std::string start = std::string("GET /x HTTP/1.1\r\nHost: 127.0.0.1\r\n") + (close ? "Connection: close\r\n" : "") +
                            "X-Pad: ";
  const std::size_t fixed = start.size() + 4;  // "\r\n\r\n"
  return start + std::string(bytes - fixed, 'p') + "\r\n\r\n";
}

// Connects, sends the pieces `gap_ms` apart, and returns what came back (until closed or 3 s).
std::string trickle(int port, const std::vector<std::string>& pieces, int gap_ms, double* answered_after_s) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a)) != 0) return "";
  const auto t0 = std::chrono::steady_clock::now();
  std::string answer;
  char buf[4096];
  const auto readFor = [&](int ms) {
    pollfd p{fd, POLLIN, 0};
    while (::poll(&p, 1, ms) > 0) {
      const ssize_t n = ::recv(fd, buf, sizeof(buf), 0);
      if (n <= 0) return true;  // closed
      answer.append(buf, static_cast<std::size_t>(n));
      ms = 50;
    }
    return false;
  };
  bool closed = false;
  for (const auto& piece : pieces) {
    if (::send(fd, piece.data(), piece.size(), MSG_NOSIGNAL) < 0) break;
    if ((closed = readFor(gap_ms)) || !answer.empty()) break;
  }
  if (!closed && answer.empty()) readFor(3000);
  *answered_after_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ::close(fd);
  return answer;
}

}  // namespace

TEST_F(BoundedServerTest, AHeadOfExactlyTheLimitIsServedOneByteMoreIs431) {
  ASSERT_EQ(headOf(kHeadLimitBytes).size(), kHeadLimitBytes);
  const std::string at_limit = rawRequest(port_, headOf(kHeadLimitBytes));
  EXPECT_EQ(statusOf(at_limit), 200) << at_limit.substr(0, 200);
  EXPECT_EQ(body(at_limit), "ok");
  const std::string over = rawRequest(port_, headOf(kHeadLimitBytes + 1));
  EXPECT_EQ(statusOf(over), 431) << over.substr(0, 200);
  EXPECT_NE(over.find("Connection: close\r\n"), std::string::npos);
  EXPECT_EQ(body(over), "431 Request Header Fields Too Large\n");
  // Far over (a megabyte of header): the same answer, after the first kilobyte.
  EXPECT_EQ(statusOf(rawRequest(port_, headOf(1 << 20))), 431);
  EXPECT_EQ(refused(), (std::vector<int>{431, 431}));
  EXPECT_EQ(statusOf(rawRequest(port_, headOf(200))), 200);  // and serves on
}

TEST_F(BoundedServerTest, EachRequestOfAKeepAliveConnectionHasItsOwnHeadLimit) {
  // Three heads of 1000 bytes on one connection: 3000 bytes of heads, each under the limit.
  const std::string three = headOf(1000, false) + headOf(1000, false) + headOf(1000, true);
  const std::string answer = rawRequest(port_, three);
  std::size_t served = 0;
  for (std::size_t at = 0; (at = answer.find("HTTP/1.1 200 OK", at)) != std::string::npos; ++at) ++served;
  EXPECT_EQ(served, 3u) << answer.substr(0, 400);
  EXPECT_EQ(answer.find("431"), std::string::npos);
  EXPECT_TRUE(refused().empty());
}

TEST_F(BoundedServerTest, AHeadNotFinishedInTimeIs408HoweverItTrickles) {
  // Finished within the 300 ms (five pieces 40 ms apart): served.
  const std::string head = headOf(300);
  std::vector<std::string> pieces;
  for (std::size_t k = 0; k < 5; ++k) pieces.push_back(head.substr(k * 60, 60));
  double after_s = 0.0;
  EXPECT_EQ(statusOf(trickle(port_, pieces, 40, &after_s)), 200);
  // A byte every 100 ms: no read waits long, but the head as a whole takes too long.
  std::vector<std::string> bytes;
  for (char c : std::string("GET /x HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Slow: ssssssssssssssssssss")) bytes.emplace_back(1, c);
  const std::string answer = trickle(port_, bytes, 100, &after_s);
  EXPECT_EQ(statusOf(answer), 408) << answer.substr(0, 200);
  EXPECT_EQ(body(answer), "408 Request Timeout\n");
  EXPECT_GT(after_s, 0.25);
  EXPECT_LT(after_s, 1.5);
  EXPECT_EQ(refused(), (std::vector<int>{408}));
  EXPECT_EQ(statusOf(rawRequest(port_, headOf(200))), 200);
}

TEST_F(BoundedServerTest, ABodyIsReadUpToItsLimitAndNoFurther) {
  const auto post = [](std::size_t length) {
    return "POST /echo HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\nContent-Length: " + std::to_string(length) +
           "\r\n\r\n" + std::string(length, 'b');
  };
  const std::string small = rawRequest(port_, post(kBodyLimitBytes));
  EXPECT_EQ(statusOf(small), 200) << small.substr(0, 200);
  EXPECT_EQ(body(small), std::to_string(kBodyLimitBytes));  // the whole body, at the limit
  EXPECT_EQ(posts_, 1);
  const std::string big = rawRequest(port_, post(kBodyLimitBytes + 1));
  const int code = statusOf(big);
  EXPECT_TRUE(code == 400 || code == 413 || code == -1) << big.substr(0, 200);
  EXPECT_EQ(posts_, 1) << "the handler saw a body over the limit";
  EXPECT_TRUE(refused().empty());  // the library's answer, not a refusal of the head
  EXPECT_EQ(statusOf(rawRequest(port_, headOf(200))), 200);
}

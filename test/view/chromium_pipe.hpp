// Headless Chromium driven over its DevTools protocol on a pipe (--remote-debugging-pipe: JSON
// commands on fd 3, answers and events on fd 4, each ended by a NUL): open a page, evaluate
// JavaScript in it. Enough for a test to press a page's buttons and read what it shows.
#pragma once

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <chrono>
#include <string>
#include <vector>

namespace glint::view::testing {

class ChromiumPipe {
 public:
  explicit ChromiumPipe(const std::string& profile_dir, const std::string& stderr_file) {
    int to_browser[2], from_browser[2];
    if (::pipe(to_browser) != 0 || ::pipe(from_browser) != 0) return;
    pid_ = ::fork();
    if (pid_ == 0) {
      ::dup2(to_browser[0], 3);
      ::dup2(from_browser[1], 4);
      const int err = ::open(stderr_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (err >= 0) ::dup2(err, 2), ::dup2(err, 1);
      for (int fd = 5; fd < 1024; ++fd) ::close(fd);
      const std::string profile = "--user-data-dir=" + profile_dir;
      ::execlp("chromium", "chromium", "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
               "--remote-debugging-pipe", profile.c_str(), "about:blank", static_cast<char*>(nullptr));
      ::_exit(127);
    }
    ::close(to_browser[0]);
    ::close(from_browser[1]);
    out_ = to_browser[1];
    in_ = from_browser[0];
  }
  ~ChromiumPipe() {
    if (out_ >= 0) ::close(out_);
    if (in_ >= 0) ::close(in_);
    if (pid_ > 0) {
      ::kill(pid_, SIGTERM);
      for (int k = 0; k < 50 && ::waitpid(pid_, nullptr, WNOHANG) == 0; ++k) ::usleep(100'000);
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  bool started() const { return pid_ > 0 && out_ >= 0; }

  // Sends a command (to the page's session once open) and returns its result; null on an error
  // or no answer within timeout_ms.
  nlohmann::json call(const std::string& method, nlohmann::json params = nlohmann::json::object(), int timeout_ms = 10000) {
    nlohmann::json cmd = {{"id", ++next_id_}, {"method", method}, {"params", std::move(params)}};
    if (!session_.empty()) cmd["sessionId"] = session_;
    const std::string text = cmd.dump() + std::string(1, '\0');
    if (::write(out_, text.data(), text.size()) != static_cast<ssize_t>(text.size())) return nullptr;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
    while (std::chrono::steady_clock::now() < deadline) {
      const auto cut = buffer_.find('\0');
      if (cut == std::string::npos) {
        pollfd p{in_, POLLIN, 0};
        if (::poll(&p, 1, 100) <= 0) continue;
        char chunk[65536];
        const ssize_t n = ::read(in_, chunk, sizeof(chunk));
        if (n <= 0) return nullptr;
        buffer_.append(chunk, static_cast<std::size_t>(n));
        continue;
      }
      const auto message = nlohmann::json::parse(buffer_.substr(0, cut), nullptr, false);
      buffer_.erase(0, cut + 1);
      if (message.is_object() && message.value("id", -1) == next_id_)
        return message.contains("result") ? message["result"] : nlohmann::json(nullptr);
    }
    return nullptr;
  }
  // Opens url in a new tab and attaches to it; later calls go to that page.
  bool open(const std::string& url) {
    const auto target = call("Target.createTarget", {{"url", url}});
    if (!target.is_object() || !target.contains("targetId")) return false;
    const auto attached = call("Target.attachToTarget", {{"targetId", target["targetId"]}, {"flatten", true}});
    if (!attached.is_object() || !attached.contains("sessionId")) return false;
    session_ = attached["sessionId"].get<std::string>();
    return true;
  }
  // The value of a JavaScript expression in the page (null when it threw or gave nothing).
  nlohmann::json evaluate(const std::string& expression) {
    const auto r = call("Runtime.evaluate", {{"expression", expression}, {"returnByValue", true}});
    if (!r.is_object() || r.contains("exceptionDetails") || !r.contains("result")) return nullptr;
    return r["result"].value("value", nlohmann::json(nullptr));
  }

 private:
  pid_t pid_ = -1;
  int out_ = -1, in_ = -1;
  int next_id_ = 0;
  std::string buffer_, session_;
};

}  // namespace glint::view::testing

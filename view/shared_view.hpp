// The model shared between the thread that feeds it (the bus thread, or the replayer's) and the
// HTTP server's threads: the model under a mutex, and its JSON built at most every min_period
// and only when the model changed, outside the lock, so a page's push never holds up the bus.
#pragma once

#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "view/snapshot_json.hpp"
#include "view/swarm_view.hpp"

namespace glint::view {

class SharedView {
 public:
  explicit SharedView(ViewParams params = {}, std::chrono::milliseconds min_period = std::chrono::milliseconds(20))
      : model_(params), min_period_(min_period) {}

  // Runs f(model) under the lock (the feeding side).
  template <class F>
  void update(F&& f) {
    std::lock_guard<std::mutex> lock(model_mutex_);
    f(model_);
  }
  // Extra top-level JSON for every snapshot (the replay's position, the server's counters);
  // called outside the model's lock.
  void setExtra(std::function<std::string()> extra) {
    std::lock_guard<std::mutex> lock(json_mutex_);
    extra_ = std::move(extra);
  }

  // The latest snapshot as JSON (the server's threads), with one observer's estimates (-1: all;
  // anything outside [-1, 1023] is taken as -1). Built at most once per min_period per observer.
  std::shared_ptr<const std::string> json(int observer = -1) {
    if (observer < -1 || observer > 1023) observer = -1;
    std::lock_guard<std::mutex> json_lock(json_mutex_);  // one builder at a time; others wait and share
    const auto now = std::chrono::steady_clock::now();
    Snapshot snap;
    Cached& c = cache_[observer];
    {
      std::lock_guard<std::mutex> lock(model_mutex_);
      if (c.json && (model_.revision() == c.revision || now - c.built < min_period_)) return c.json;
      c.revision = model_.revision();
      snap = model_.snapshot();
    }
    c.json = std::make_shared<const std::string>(snapshotJson(snap, extra_ ? extra_() : std::string(), observer));
    c.built = now;
    if (cache_.size() > 64) {  // pages asking for many observers: keep the one just built
      const Cached keep = c;
      cache_.clear();
      cache_[observer] = keep;
    }
    return cache_[observer].json;
  }
  // Forces the next json() to rebuild (the extra changed: paused, new speed).
  void touch() {
    std::lock_guard<std::mutex> lock(json_mutex_);
    cache_.clear();
  }

 private:
  std::mutex model_mutex_;
  SwarmView model_;
  std::mutex json_mutex_;
  struct Cached {
    std::shared_ptr<const std::string> json;
    int64_t revision = -1;
    std::chrono::steady_clock::time_point built{};
  };
  std::map<int, Cached> cache_;  // per observer asked for (-1: all)
  std::chrono::milliseconds min_period_;
  std::function<std::string()> extra_;
};

}  // namespace glint::view

// The model shared between the thread that feeds it (the bus thread, or the replayer's) and the
// HTTP server's threads: the model under a mutex, and its JSON built at most every min_period
// and only when the model changed, outside the lock, so a page's push never holds up the bus.
// An event stream gets the whole snapshot first and every full_period after, and in between
// updates: the trail points, series points and heartbeat rows that changed since its last push
// (what took 95 of a push's 113 kB at 40 aircraft, and changes far less often than it is sent).
#pragma once

#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "view/snapshot_json.hpp"
#include "view/stream_cursor.hpp"
#include "view/swarm_view.hpp"

namespace glint::view {

class SharedView {
 public:
  explicit SharedView(ViewParams params = {}, std::chrono::milliseconds min_period = std::chrono::milliseconds(20),
                      std::chrono::milliseconds full_period = std::chrono::milliseconds(10000))
      : model_(params), min_period_(min_period), full_period_(full_period) {}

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
      snap = model_.snapshot(-1, observer);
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
  // One stream's next push for one observer's page: the whole snapshot when the stream has had
  // none, the model restarted or full_period passed, else an update since *cursor (nullptr when
  // nothing changed). Built per stream, outside the model's lock.
  std::shared_ptr<const std::string> push(int observer, StreamCursor* cursor) {
    if (observer < -1 || observer > 1023) observer = -1;
    const auto now = std::chrono::steady_clock::now();
    Snapshot snap;
    std::function<std::string()> extra;
    {
      std::lock_guard<std::mutex> json_lock(json_mutex_);
      extra = extra_;
    }
    {
      std::lock_guard<std::mutex> lock(model_mutex_);
      const int64_t generation = extra_generation_;
      const bool full = cursor->revision < 0 || cursor->epoch != model_.epoch() || now - cursor->last_full >= full_period_;
      if (!full && cursor->revision == model_.revision() && cursor->extra_generation == generation) return nullptr;
      snap = model_.snapshot(full ? -1 : cursor->revision, observer);
      cursor->revision = snap.revision;
      cursor->epoch = snap.epoch;
      cursor->extra_generation = generation;
      if (full) cursor->last_full = now;
      ++(full ? cursor->full_pushes : cursor->update_pushes);
    }
    return std::make_shared<const std::string>(snapshotJson(snap, extra ? extra() : std::string(), observer));
  }
  // Forces the next json() and push() to rebuild (the extra changed: paused, new speed).
  void touch() {
    {
      std::lock_guard<std::mutex> lock(json_mutex_);
      cache_.clear();
    }
    std::lock_guard<std::mutex> lock(model_mutex_);
    ++extra_generation_;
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
  std::chrono::milliseconds min_period_, full_period_;
  int64_t extra_generation_ = 0;  // under model_mutex_
  std::function<std::string()> extra_;
};

}  // namespace glint::view

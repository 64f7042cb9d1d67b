// Where one event stream (GET /events) is: what it was last sent, so its next push carries only
// what changed since (view/shared_view.hpp builds it, view/http_server.cpp keeps one per stream).
#pragma once

#include <chrono>
#include <cstdint>

namespace glint::view {

struct StreamCursor {
  int64_t revision = -1;          // the model's revision last sent (-1: nothing yet)
  int64_t epoch = -1;             // the model's epoch then (another: the model restarted)
  int64_t extra_generation = -1;  // SharedView::touch() count then (paused, new speed)
  std::chrono::steady_clock::time_point last_full{};
  int64_t full_pushes = 0, update_pushes = 0;
};

}  // namespace glint::view

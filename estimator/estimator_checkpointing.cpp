// EstimatorProcess's warm restart: the checkpoint read at start, judged against the first
// broadcast heard (before it is used), and written on message time at a bounded rate
// (estimator/checkpoint.hpp).
#include <spdlog/spdlog.h>

#include <algorithm>
#include <filesystem>

#include "estimator/checkpoint.hpp"
#include "estimator/estimator_process.hpp"

namespace glint::estimator {

void EstimatorProcess::loadCheckpoint() {
  std::error_code ec;
  std::filesystem::create_directories(settings_.checkpoint_dir, ec);
  const std::string path = checkpointPath(settings_.checkpoint_dir, node_.selfId());
  if (!std::filesystem::exists(path, ec)) {
    spdlog::info("no checkpoint at {}: the estimator bootstraps from the swarm's broadcasts", path);
    return;
  }
  // A checkpoint in the folder means this is a restart within the run (glint-launch empties the
  // folder when a run starts): young pairwise estimates are not trusted, whatever the checkpoint.
  node_.localizer().uwb().swarm().markRestarted();
  std::string why;
  checkpoint_ = readCheckpoint(path, node_.selfId(), &why);
  if (!checkpoint_) spdlog::warn("checkpoint {} refused: {}; the estimator bootstraps from the swarm's broadcasts", path, why);
}

void EstimatorProcess::resumeOrBootstrap(int64_t first_utime) {
  judged_checkpoint_ = true;
  if (!checkpoint_) return;
  const std::string why = checkAge(*checkpoint_, first_utime, settings_.checkpoint_max_age_s);
  if (!why.empty()) {
    spdlog::warn("checkpoint refused: {}; the estimator bootstraps from the swarm's broadcasts", why);
  } else {
    std::string refused;
    auto& swarm = node_.localizer().uwb().swarm();
    if (swarm.warmStart(*checkpoint_, &refused))
      spdlog::info("resumed from the checkpoint of {:.3f} s ({:.3f} s old): {} of {} neighbour(s), {} ranges",
                   checkpoint_->utime * 1e-6, (first_utime - checkpoint_->utime) * 1e-6, swarm.warmStartsApplied(),
                   checkpoint_->neighbours.size(), checkpoint_->ranges.size());
    else
      spdlog::warn("checkpoint not resumed: {}; the estimator bootstraps from the swarm's broadcasts", refused);
  }
  checkpoint_.reset();
}

// The period grows with the checkpoint's size, so that writing one costs a bounded share of the
// estimator: at most kCheckpointBytesPerS of checkpoint per second of message time (five
// aircraft, ~300 kB: every 0.5 s; forty, ~2 MB: every 2.5 s, where every 0.5 s was JSON-encoding
// 4 MB a second in each of 40 estimators), and never beyond half the oldest age a resume accepts.
double EstimatorProcess::checkpointPeriodS() const {
  constexpr double kCheckpointBytesPerS = 800e3;
  const double by_size_s = static_cast<double>(checkpoint_bytes_) / kCheckpointBytesPerS;
  return std::max(settings_.checkpoint_period_s, std::min(by_size_s, 0.5 * settings_.checkpoint_max_age_s));
}

void EstimatorProcess::maybeCheckpoint(int64_t utime) {
  const int64_t period_us = static_cast<int64_t>(checkpointPeriodS() * 1e6);
  if (checkpoint_utime_ >= 0 && utime - checkpoint_utime_ < period_us && utime >= checkpoint_utime_) return;
  const SwarmEstimator& swarm = node_.localizer().uwb().swarm();
  checkpoint_utime_ = utime;
  std::string why;
  if (!writeCheckpoint(checkpointPath(settings_.checkpoint_dir, node_.selfId()), swarm.warmState(), &why,
                       &checkpoint_bytes_) &&
      !checkpoint_write_failed_) {
    checkpoint_write_failed_ = true;  // logged once
    spdlog::warn("checkpoint not written: {}", why);
  }
}

}  // namespace glint::estimator

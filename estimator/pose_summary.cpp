#include "estimator/pose_summary.hpp"

#include <algorithm>
#include <cmath>

#include "geometry/compact_covariance.hpp"

namespace glint::estimator {

namespace {
int16_t clampedInt16(double v) { return static_cast<int16_t>(std::clamp(std::round(v), -32767.0, 32767.0)); }
}  // namespace

glint::pose_summary_t summarizePoses(const glint::relative_poses_t& poses, std::size_t first, int max_poses) {
  glint::pose_summary_t s{};
  s.utime = poses.utime;
  s.sender_id = poses.sender_id;
  const std::size_t n = poses.poses.size();
  s.num_neighbours = static_cast<int16_t>(std::min<std::size_t>(n, 1023));
  const std::size_t count = std::min<std::size_t>(n, static_cast<std::size_t>(std::max(max_poses, 0)));
  s.num_poses = static_cast<int32_t>(count);
  s.target_id.resize(count);
  s.flags.resize(count);
  s.sources.resize(count);
  s.position_cm.assign(count, std::vector<int16_t>(3, 0));
  s.yaw_mrad.resize(count);
  s.sigma_code.assign(count, std::vector<uint8_t>(4, 0));
  s.xy_correlation_pct.resize(count);
  for (std::size_t k = 0; k < count; ++k) {
    const glint::relative_pose_t& p = poses.poses[(first + k) % n];
    s.target_id[k] = static_cast<int16_t>(p.target_id);
    s.flags[k] = static_cast<int8_t>((p.valid ? glint::pose_summary_t::FLAG_VALID : 0) |
                                     (p.stale ? glint::pose_summary_t::FLAG_STALE : 0));
    s.sources[k] = static_cast<int8_t>(p.sources & 0x7f);
    for (int i = 0; i < 3; ++i) s.position_cm[k][i] = p.valid ? clampedInt16(100.0 * p.position_m[i]) : 0;
    // (-pi, pi]: the message's [0, 2 pi) folded, so that +-3142 mrad cover every heading.
    const double yaw = std::remainder(p.yaw_rad, 2.0 * M_PI);
    s.yaw_mrad[k] = p.valid ? clampedInt16(1000.0 * yaw) : 0;
    double sigma[4];
    for (int i = 0; i < 4; ++i) sigma[i] = std::sqrt(std::max(0.0, p.covariance[5 * i]));  // (x, y, z, yaw) diagonal
    for (int i = 0; i < 4; ++i) s.sigma_code[k][i] = p.valid ? geometry::sigmaCode(sigma[i]) : 255;
    s.xy_correlation_pct[k] = p.valid ? geometry::correlationPercent(p.covariance[1], sigma[0], sigma[1]) : 0;
  }
  return s;
}

std::optional<glint::pose_summary_t> PoseSummarizer::offer(const glint::relative_poses_t& poses) {
  if (next_utime_ >= 0 && poses.utime < next_utime_ - 2 * period_us_) next_utime_ = -1;  // a clock that went back
  if (next_utime_ >= 0 && poses.utime < next_utime_) return std::nullopt;
  next_utime_ = (next_utime_ < 0 ? poses.utime : std::max(next_utime_, poses.utime - period_us_)) + period_us_;
  const std::size_t n = poses.poses.size();
  glint::pose_summary_t s = summarizePoses(poses, n == 0 ? 0 : cursor_ % n, max_poses_);
  if (n > 0) cursor_ = (cursor_ % n + static_cast<std::size_t>(s.num_poses)) % n;
  return s;
}

}  // namespace glint::estimator

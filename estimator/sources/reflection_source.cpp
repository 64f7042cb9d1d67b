#include "estimator/sources/reflection_source.hpp"

#include <cmath>

namespace glint::estimator {

std::string ReflectionSource::update(int id, int64_t frame_utime, const TransmitterView& view,
                                     const Eigen::Matrix3d& R_LG) {
  Target& t = targets_[id];
  const FrameResult res = tracker_.update(id, frame_utime * 1e-6, view.measurement);
  t.last_rejected = res.status == FrameStatus::kRejected;
  if (t.last_rejected) return res.reason;
  if (res.status == FrameStatus::kUpdated) t.last_reflection_utime = frame_utime;
  if (res.estimate.valid) {
    t.has_estimate = true;
    t.utime = static_cast<int64_t>(std::llround(res.estimate.t_s * 1e6));
    t.p_L_m = R_LG * res.estimate.position_m;
    const double t_no_reflection_s = t.last_reflection_utime >= 0 ? (frame_utime - t.last_reflection_utime) * 1e-6 : 0.0;
    const Eigen::Matrix3d cov_G = consistentReflectionCovariance(
        res.estimate.position_m, res.estimate.covariance_m2, view.measurement.z_o_m, t_no_reflection_s, params_.covariance);
    t.cov_L_m2 = R_LG * cov_G * R_LG.transpose();
    t.v_L_mps = R_LG * res.estimate.velocity_mps;
    ++t.frames;
  }
  return {};
}

std::optional<ReflectionInput> ReflectionSource::input(int id, int64_t now_utime) const {
  const auto it = targets_.find(id);
  if (it == targets_.end()) return std::nullopt;
  const Target& t = it->second;
  const int64_t max_age_us = static_cast<int64_t>(params_.max_age_s * 1e6);
  if (!t.has_estimate || now_utime - t.utime > max_age_us) return std::nullopt;
  ReflectionInput r;
  r.utime = t.utime;
  r.p_m = t.p_L_m;
  r.cov_m2 = t.cov_L_m2;
  r.num_measurements = t.frames;
  r.has_velocity = t.v_L_mps.allFinite();
  r.v_mps = t.v_L_mps;
  return r;
}

SourceStatus ReflectionSource::status(int id, int64_t now_utime) const {
  SourceStatus s;
  const auto it = targets_.find(id);
  if (it == targets_.end()) return s;  // never in view
  const Target& t = it->second;
  s.gated = t.last_rejected;
  if (!t.has_estimate) {
    s.reason = t.last_rejected ? SourceReason::kRejected : SourceReason::kNoEstimate;
    return s;
  }
  s.age_s = (now_utime - t.utime) * 1e-6;
  s.valid = input(id, now_utime).has_value();
  s.reason = !s.valid ? SourceReason::kStale : (t.last_rejected ? SourceReason::kRejected : SourceReason::kOk);
  return s;
}

}  // namespace glint::estimator

#include "estimator/sources/camera_frame.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

#include "estimator/sources/stray_reflections.hpp"
#include "vision/camera_frames.hpp"

namespace glint::estimator {

Eigen::Vector3d pixelToG(const vision::OcamModel& model, double row_px, double col_px, double roll_rad,
                         double pitch_rad, double mount_pitch_rad) {
  return vision::pixelToGravity(model, row_px, col_px, roll_rad, pitch_rad, mount_pitch_rad).normalized();
}

namespace {

struct Seen {
  std::vector<Eigen::Vector3d> direct;  // G
  std::vector<double> direct_area;
  std::vector<const BlobSample*> reflections;
};

// The reflections of one transmitter merged into one centroid with extents (pixels).
void mergeReflections(const std::vector<const BlobSample*>& reflections, double* row, double* col, double* ext_v,
                      double* ext_h) {
  double area = 0;
  *row = 0;
  *col = 0;
  for (const auto* r : reflections) {
    const double a = std::max(1, r->area_px);
    area += a;
    *row += a * r->row_px;
    *col += a * r->col_px;
  }
  *row /= area;
  *col /= area;
  *ext_v = 0.5;  // at least half a pixel
  *ext_h = 0.5;
  for (const auto* r : reflections) {
    *ext_v = std::max(*ext_v, std::abs(r->row_px - *row) + r->extent_v_px);
    *ext_h = std::max(*ext_h, std::abs(r->col_px - *col) + r->extent_h_px);
  }
}

}  // namespace

std::map<int, TransmitterView> groupByTransmitter(const BlobFrame& frame, int self_id, const vision::OcamModel& model,
                                                  double mount_pitch_rad) {
  auto toG = [&](double row, double col) {
    return pixelToG(model, row, col, frame.roll_rad, frame.pitch_rad, mount_pitch_rad);
  };
  // A reflection the detector left labelled direct (stray_reflections.hpp) counts as a reflection.
  std::vector<Eigen::Vector3d> bearings;
  bearings.reserve(frame.blobs.size());
  for (const auto& b : frame.blobs)
    bearings.push_back(std::isfinite(b.row_px) && std::isfinite(b.col_px) ? toG(b.row_px, b.col_px)
                                                                        : Eigen::Vector3d::Constant(NAN));
  const std::vector<BlobKind> kinds = correctedKinds(frame, bearings);
  std::map<int, Seen> seen;
  for (std::size_t k = 0; k < frame.blobs.size(); ++k) {
    const BlobSample& b = frame.blobs[k];
    if (b.transmitter_id < 0 || b.transmitter_id == self_id) continue;
    if (!std::isfinite(b.row_px) || !std::isfinite(b.col_px)) continue;
    if (kinds[k] == BlobKind::kDirect) {
      seen[b.transmitter_id].direct.push_back(bearings[k]);
      seen[b.transmitter_id].direct_area.push_back(std::max(1, b.area_px));
    } else if (kinds[k] == BlobKind::kReflection) {
      seen[b.transmitter_id].reflections.push_back(&b);
    }
  }
  std::map<int, TransmitterView> views;
  for (const auto& [id, s] : seen) {
    if (s.direct.empty()) continue;  // a reflection alone: no direct cone
    TransmitterView& v = views[id];
    v.direct = s.direct;
    ReflectionMeasurement& m = v.measurement;
    m.z_o_m = frame.height_m;
    Eigen::Vector3d d = Eigen::Vector3d::Zero();
    for (std::size_t k = 0; k < s.direct.size(); ++k) d += s.direct_area[k] * s.direct[k];
    m.direct = d.normalized();  // the markers' area-weighted mean bearing
    if (!s.reflections.empty()) {
      double row, col, ext_v, ext_h;
      mergeReflections(s.reflections, &row, &col, &ext_v, &ext_h);
      m.has_reflection = true;
      m.reflection = toG(row, col);
      m.has_extents = true;
      m.reflection_v = toG(row + ext_v, col);
      m.reflection_h = toG(row, col + ext_h);
    }
  }
  return views;
}

bool OwnHeading::update(const AgentStateSample& own) {
  if (!std::isfinite(own.yaw_rad) || !std::isfinite(own.yaw_rate_radps) || (utime_ && own.utime <= *utime_))
    return false;
  utime_ = own.utime;
  yaw_rad_ = own.yaw_rad;
  yaw_rate_radps_ = own.yaw_rate_radps;
  return true;
}

std::optional<Eigen::Matrix3d> OwnHeading::rotationAt(int64_t utime, double max_age_s, std::string* reason) const {
  if (!utime_) return std::nullopt;  // no heading yet: the frame cannot be placed in L_i
  const double dt_s = (utime - *utime_) * 1e-6;
  if (std::abs(dt_s) > max_age_s) {
    if (reason) *reason = "own agent state too old to place the frame in L_i";
    return std::nullopt;
  }
  const double yaw_rad = yaw_rad_ + yaw_rate_radps_ * std::clamp(dt_s, -0.2, 0.2);
  // Eigen's angle-axis matrix rather than geometry::yawRotation: its (2,2) entry is (1 - cos) + cos,
  // not always exactly 1, and the recorded replays that tests compare byte for byte were made
  // with this one.
  return Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

}  // namespace glint::estimator

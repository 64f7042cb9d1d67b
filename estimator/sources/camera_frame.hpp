// One camera frame of the observer as the reflection and marker-baseline sources see it: plain
// structs in (the blobs, already classified and identified by the detector), per transmitter the
// direct markers' bearings and the merged reflection out, all in the camera's gravity-aligned
// frame G (origin at the camera, x forward along the optical axis projected on the horizontal, y
// left, z up). OwnHeading places a frame in the observer's odometry frame L_i: the yaw of its
// latest own agent state, carried on by its yaw rate to the frame time.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "estimator/reflection.hpp"
#include "estimator/swarm_estimator.hpp"
#include "vision/ocam_model.hpp"

namespace glint::estimator {

// Pixel (row, col) of `model` -> unit bearing in G, for a camera pitched down by mount_pitch_rad
// on a body with the given roll/pitch (vision::pixelToGravity with the mount, normalised).
Eigen::Vector3d pixelToG(const vision::OcamModel& model, double row_px, double col_px, double roll_rad,
                         double pitch_rad, double mount_pitch_rad);

enum class BlobKind { kDirect, kReflection, kOther };

struct BlobSample {
  int transmitter_id = -1;  // from the blink code; -1 unknown
  BlobKind kind = BlobKind::kOther;
  double row_px = 0.0, col_px = 0.0;
  int area_px = 0;
  double extent_v_px = 0.0, extent_h_px = 0.0;  // reflection extents (p_v, p_h)
};

struct BlobFrame {
  int64_t utime = 0;  // µs, exposure
  double height_m = 0.0, roll_rad = 0.0, pitch_rad = 0.0;  // observer at exposure
  std::vector<BlobSample> blobs;
};

// One transmitter in one frame.
struct TransmitterView {
  std::vector<Eigen::Vector3d> direct;  // the direct markers' unit bearings, G
  ReflectionMeasurement measurement;    // the reflection source's input (direct: area-weighted mean)
};

// The frame's transmitters by id (the observer's own id and unidentified blobs left out; a
// transmitter seen only in reflection has no direct cone and is left out too). Several
// reflections of one transmitter are merged: area-weighted centroid, and the farthest pixels
// vertically / horizontally over all of them (each blob's extent from its own centroid).
std::map<int, TransmitterView> groupByTransmitter(const BlobFrame& frame, int self_id, const vision::OcamModel& model,
                                                  double mount_pitch_rad);

// The observer's heading in L_i from its own agent states.
class OwnHeading {
 public:
  // Own broadcasts only; non-finite yaw / yaw rate and out-of-order states are ignored. Returns
  // whether the state was taken.
  bool update(const AgentStateSample& own);
  bool known() const { return utime_.has_value(); }
  // R_{L_i G} at utime: yaw + yaw rate * dt, dt clamped to +-0.2 s (10 Hz states, so normally at
  // most ~0.1 s of extrapolation). nullopt and *reason when no state yet (reason empty) or the
  // latest is more than max_age_s away from utime.
  std::optional<Eigen::Matrix3d> rotationAt(int64_t utime, double max_age_s, std::string* reason) const;

 private:
  std::optional<int64_t> utime_;
  double yaw_rad_ = 0.0, yaw_rate_radps_ = 0.0;
};

}  // namespace glint::estimator

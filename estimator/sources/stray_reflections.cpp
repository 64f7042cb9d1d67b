#include "estimator/sources/stray_reflections.hpp"

#include <cmath>
#include <map>

namespace glint::estimator {

namespace {
double elevationOf(const Eigen::Vector3d& b) { return std::atan2(b.z(), std::hypot(b.x(), b.y())); }
double azimuthOf(const Eigen::Vector3d& b) { return std::atan2(b.y(), b.x()); }
// Rule 2: a transmitter without a reflection this frame whose "direct" blob d lies below the
// horizon with an unidentified blob u straight above it (same azimuth) that, as d's mirror
// partner, puts a transmitter above the surface: tan(el_u) > tan(el_d) / 3 (from R = 2 z_o /
// (tan el_u - tan el_d) and h = z_o + R tan el_u > 0). Then d is the glint of a transmitter whose
// direct light is not identified yet; taken as its direct light, the bearing points at the water.
void markMirroredUnderUnidentified(const BlobFrame& frame, const std::vector<Eigen::Vector3d>& bearings_G,
                                   const StrayReflectionParams& params, std::vector<BlobKind>* kinds) {
  std::map<int, bool> has_reflection;
  for (std::size_t k = 0; k < frame.blobs.size(); ++k)
    if ((*kinds)[k] == BlobKind::kReflection && frame.blobs[k].transmitter_id >= 0)
      has_reflection[frame.blobs[k].transmitter_id] = true;
  for (std::size_t k = 0; k < frame.blobs.size(); ++k) {
    const auto& d = frame.blobs[k];
    if ((*kinds)[k] != BlobKind::kDirect || d.transmitter_id < 0 || has_reflection[d.transmitter_id] ||
        !bearings_G[k].allFinite())
      continue;
    const double el_d = elevationOf(bearings_G[k]);
    if (!(el_d < 0.0)) continue;
    const double az_d = azimuthOf(bearings_G[k]);
    for (std::size_t j = 0; j < frame.blobs.size(); ++j) {
      if (frame.blobs[j].transmitter_id >= 0 || !bearings_G[j].allFinite()) continue;
      const double el_u = elevationOf(bearings_G[j]);
      const double daz = std::abs(std::remainder(az_d - azimuthOf(bearings_G[j]), 2.0 * M_PI));
      if (daz <= params.azimuth_tol_rad && el_u > el_d && std::tan(el_u) > std::tan(el_d) / 3.0) {
        (*kinds)[k] = BlobKind::kReflection;
        break;
      }
    }
  }
}

// Rule 3: a "direct" blob below the horizon that, with one of its transmitter's reflections,
// makes a mirror pair only beyond max_pair_range_m (R = 2 z_o / (tan el_d - tan el_r)): two glints
// side by side, the upper taken as direct.
void markFlatPairs(const BlobFrame& frame, const std::vector<Eigen::Vector3d>& bearings_G,
                   const StrayReflectionParams& params, std::vector<BlobKind>* kinds) {
  const double z_o_m = frame.height_m;
  if (!(z_o_m > 0.0) || !std::isfinite(z_o_m)) return;
  for (std::size_t k = 0; k < frame.blobs.size(); ++k) {
    const auto& d = frame.blobs[k];
    if ((*kinds)[k] != BlobKind::kDirect || d.transmitter_id < 0 || !bearings_G[k].allFinite()) continue;
    const double el_d = elevationOf(bearings_G[k]);
    if (!(el_d < 0.0)) continue;
    const double az_d = azimuthOf(bearings_G[k]);
    for (std::size_t j = 0; j < frame.blobs.size(); ++j) {
      const auto& r = frame.blobs[j];
      if ((*kinds)[j] != BlobKind::kReflection || r.transmitter_id != d.transmitter_id || !bearings_G[j].allFinite())
        continue;
      const double daz = std::abs(std::remainder(az_d - azimuthOf(bearings_G[j]), 2.0 * M_PI));
      const double gap = std::tan(el_d) - std::tan(elevationOf(bearings_G[j]));
      if (daz <= params.azimuth_tol_rad && gap * params.max_pair_range_m < 2.0 * z_o_m) {
        (*kinds)[k] = BlobKind::kReflection;
        break;
      }
    }
  }
}

}  // namespace

std::vector<BlobKind> correctedKinds(const BlobFrame& frame, const std::vector<Eigen::Vector3d>& bearings_G,
                                     const StrayReflectionParams& params) {
  std::vector<BlobKind> kinds;
  kinds.reserve(frame.blobs.size());
  for (const auto& b : frame.blobs) kinds.push_back(b.kind);
  if (bearings_G.size() != frame.blobs.size()) return kinds;
  // Per transmitter: the highest direct blob's elevation.
  std::map<int, double> top_el;
  for (std::size_t k = 0; k < frame.blobs.size(); ++k) {
    const auto& b = frame.blobs[k];
    if (b.kind != BlobKind::kDirect || b.transmitter_id < 0 || !bearings_G[k].allFinite()) continue;
    const double el = elevationOf(bearings_G[k]);
    auto it = top_el.find(b.transmitter_id);
    if (it == top_el.end() || el > it->second) top_el[b.transmitter_id] = el;
  }
  for (std::size_t k = 0; k < frame.blobs.size(); ++k) {
    const auto& d = frame.blobs[k];
    if (d.kind != BlobKind::kDirect || d.transmitter_id < 0 || !bearings_G[k].allFinite()) continue;
    const double el_d = elevationOf(bearings_G[k]);
    const double top = top_el[d.transmitter_id];
    if (!(el_d < 0.0) || !(top > el_d)) continue;  // above the horizon, or the highest itself
    const double az_d = azimuthOf(bearings_G[k]);
    for (std::size_t j = 0; j < frame.blobs.size(); ++j) {
      const auto& r = frame.blobs[j];
      if (r.kind != BlobKind::kReflection || r.transmitter_id != d.transmitter_id || !bearings_G[j].allFinite()) continue;
      const double daz = std::abs(std::remainder(az_d - azimuthOf(bearings_G[j]), 2.0 * M_PI));
      if (daz <= params.azimuth_tol_rad && std::abs(el_d - elevationOf(bearings_G[j])) < top - el_d) {
        kinds[k] = BlobKind::kReflection;
        break;
      }
    }
  }
  markFlatPairs(frame, bearings_G, params, &kinds);
  markMirroredUnderUnidentified(frame, bearings_G, params, &kinds);
  return kinds;
}

}  // namespace glint::estimator

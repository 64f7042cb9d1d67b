#include "estimator/sources/stray_reflections.hpp"

#include <cmath>
#include <map>

namespace glint::estimator {

namespace {
double elevationOf(const Eigen::Vector3d& b) { return std::atan2(b.z(), std::hypot(b.x(), b.y())); }
double azimuthOf(const Eigen::Vector3d& b) { return std::atan2(b.y(), b.x()); }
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
  return kinds;
}

}  // namespace glint::estimator

// A transmitter's reflection that reached the estimator labelled "direct" (frame G: x forward,
// y left, z up, gravity-aligned).
//
// Why: the detector pairs one direct blob with one reflection. When a transmitter's two LEDs
// merge into one direct blob while their two glints stay apart (over water at about 18-24 m with
// the arm markers 0.35 m apart), the second glint is left unpaired; it blinks the transmitter's
// code, so it is identified and taken as a direct marker. The area-weighted direct bearing is
// then pulled halfway down to the water, and the two cones meet far short of the transmitter on
// the reflection cone: 7-10 m short at 19-24 m, 1.1 m below the line of sight, for seconds (the
// recorded reflection-water runs). The same blob spoils the marker baseline's spacing.
// The test: a "direct" blob below the horizon, within azimuth_tol_rad of one of the same
// transmitter's reflections, and nearer to it in elevation than to the transmitter's highest
// direct blob, is a reflection. A transmitter's real markers are a few centimetres to decimetres
// apart, its reflection 2 (z_o + h) / R below it, so at every range the rule tells them apart.
// The other way round, a glint identified by its blink code while its direct blob is not yet
// (fusion, 4 m out: the "direct" bearing 30 deg low, 2.7 m under the transmitter): a transmitter
// without a reflection whose only direct blob lies below the horizon with an unidentified blob
// straight above it at a mirror-consistent elevation is taken as seen in reflection only, i.e.
// not used this frame (nothing to build a direct cone on; the filters predict). And when that
// glint is even paired with the other glint as its "reflection" (the direct blob unidentified for a
// few frames: the pair less than a pixel apart in elevation), a pair that could only mirror a
// transmitter beyond max_pair_range_m is two glints: the upper is a reflection too.
#pragma once

#include <Eigen/Core>

#include <vector>

#include "estimator/sources/camera_frame.hpp"

namespace glint::estimator {

struct StrayReflectionParams {
  double azimuth_tol_rad = 0.035;  // 2 deg: the glints of LEDs ~0.35 m apart, 10 m out and beyond
  // A direct/reflection pair so flat that it would mirror a transmitter beyond this range is two
  // glints (1.5 m over the surface: less than 0.9 deg apart in elevation, 4 px of the fisheye).
  double max_pair_range_m = 200.0;
};

// The blobs' kinds with such strays turned into kReflection (same order as frame.blobs);
// bearings_G[k] is blob k's unit bearing in G (NaN: not usable, left as it is).
std::vector<BlobKind> correctedKinds(const BlobFrame& frame, const std::vector<Eigen::Vector3d>& bearings_G,
                                     const StrayReflectionParams& params = {});

}  // namespace glint::estimator

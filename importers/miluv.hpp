// MILUV (decargroup/miluv) recordings: quadcopters ifo00N with two UWB tags each, motion capture,
// a downward range finder. SRC holds tags.yaml (each tag's lever arm on its robot's body) and a
// folder per robot with mocap.csv (position, body-to-world quaternion), height.csv (range finder)
// and uwb_range.csv (range, from_id, to_id, ..., timestamp). Robot ifo00N gets id N.
//
// The excerpt has no onboard velocity estimate, so the odometry is made from motion capture:
// the body velocity (central difference over ±50 ms) in a gravity-aligned frame L_i turned by the
// robot's initial yaw plus a per-robot heading offset drawn from the seed (the heading nobody
// else knows), with white noise of odometry_noise_mps per axis added; yaw in L_i from the mocap
// attitude. Heights from height.csv. Inter-robot ranges (both ids tags of tags.yaml) are each
// kept once (both robots' files hold them); ranges to anchors (ids not in tags.yaml) are counted
// and not used (no anchor positions in the excerpt).
#pragma once

#include <cstdint>
#include <string>

#include "importers/dataset.hpp"

namespace glint::importers {

struct MiluvOptions {
  double odometry_noise_mps = 0.05;  // white noise per axis on the mocap-derived velocity
  uint64_t seed = 1;                 // noise and heading offsets
  double odometry_hz = 50.0;
};

// Throws ImportError ("file:line: problem") on anything it cannot trust.
Dataset importMiluv(const std::string& src_dir, const MiluvOptions& options = {});

}  // namespace glint::importers

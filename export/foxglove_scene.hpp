// Foxglove's well-known schemas (JSON encoding) derived from glint messages, so that a 3D panel
// shows the swarm without any set-up:
//   /tf                   foxglove.FrameTransforms from TRUTH: per aircraft i the frames
//                         "aircraft_i" (its body: truth position, heading yaw_rad) and
//                         "observer_i" (its L_i axes at its position: frame_yaw_rad), both in "world" (W)
//   /scene/REL_POSE_i     foxglove.SceneUpdate from REL_POSE_i: in "observer_i", an ellipsoid per
//                         valid estimate at the neighbour's estimated position with 2-sigma
//                         semi-axes from its covariance (green fresh, orange stale), a label i->j
//   /scene/formation      foxglove.SceneUpdate from FORMATION and the latest TRUTH: in "world",
//                         each aircraft's target (a ring) at the leader's true position plus its
//                         offset turned by the formation frame's yaw that best fits the true
//                         positions (least squares, as the controllers fit it in their frames)
// A relative pose is the neighbour's position relative to the observer in L_i axes
// (docs/frames.md), hence the observer frame: the observer's truth position with L_i's heading.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <glint/formation_t.hpp>
#include <glint/relative_poses_t.hpp>
#include <glint/truth_t.hpp>

namespace glint::exporter {

const char* frameTransformsSchema();
const char* sceneUpdateSchema();

// JSON text of one message each (empty: nothing to draw).
std::string frameTransformsJson(const glint::truth_t& truth);
std::string sceneUpdateJson(const glint::relative_poses_t& poses);
// The targets of formation placed on truth (empty when the leader is not in the truth).
std::string formationSceneJson(const glint::formation_t& formation, const glint::truth_t& truth);

// The yaw of the formation frame F in W that best fits the true positions to the offsets (about
// the leader, horizontal): atan2(sum of cross products, sum of dot products).
double fitFormationYaw(const std::vector<Eigen::Vector2d>& offsets_m, const std::vector<Eigen::Vector2d>& relative_m);

// The ellipse of a 2x2 covariance [a b; b c]: the semi-axes at k sigma and the major axis' angle.
struct Ellipse {
  double major_m = 0, minor_m = 0, angle_rad = 0;
};
Ellipse covarianceEllipse(double a, double b, double c, double k_sigma);

}  // namespace glint::exporter

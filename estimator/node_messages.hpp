// The estimator node's messages: glint's LCM types to the localizer's plain structs and its
// estimates back (the one place a relative_pose_t is filled), with the plausibility check every
// published pose passes.
#pragma once

#include <glint/agent_state_t.hpp>
#include <glint/blob_observation_t.hpp>
#include <glint/relative_poses_t.hpp>

#include <string>
#include <vector>

#include "estimator/localizer.hpp"

namespace glint::estimator {

AgentStateSample toSample(const glint::agent_state_t& msg);
BlobFrame toBlobFrame(const glint::blob_observation_t& msg);
// The one place a relative_pose_t is filled.
glint::relative_pose_t toMessage(int self_id, const LocalizedPose& pose);
glint::relative_poses_t toMessage(int self_id, const LocalizerOutput& out);
// Why a pose is not worth publishing as valid ("" when it is): non-finite numbers, or farther
// than any neighbour a swarm's radios reach (sanity/bounds.hpp: 1 km).
const char* implausiblePose(const glint::relative_pose_t& pose);
// Every valid but implausible pose becomes valid = false (numbers zeroed), a reason each.
void markImplausibleInvalid(glint::relative_poses_t* poses, std::vector<std::string>* reasons);

}  // namespace glint::estimator

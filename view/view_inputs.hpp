// glint messages -> the model's plain inputs (view/swarm_view.hpp), with the bounds every glint
// process applies on receipt (sanity/message_checks.hpp) and the view's own for what those do not
// cover (heartbeats, covariances). Each returns "" when the message is taken, else why not; the
// caller counts the refusal (Bus::reject), the model never sees it. Shared by the live process
// and the replayer, so both refuse the same messages.
#pragma once

#include <glint/formation_t.hpp>
#include <glint/pose_summary_t.hpp>
#include <glint/relative_poses_t.hpp>
#include <glint/status_t.hpp>
#include <glint/truth_t.hpp>

#include <string>

#include "view/swarm_view.hpp"

namespace glint::view {

const char* toInput(const glint::truth_t& m, TruthInput* out);
const char* toInput(const glint::relative_poses_t& m, const std::string& channel, EstimatesInput* out);
// A pose summary's compact fields back to estimates (the covariance from its standard deviations
// and x-y correlation; the other correlations zero).
const char* toInput(const glint::pose_summary_t& m, const std::string& channel, EstimatesInput* out);
const char* toInput(const glint::formation_t& m, FormationInput* out);
const char* toInput(const glint::status_t& m, const std::string& channel, StatusInput* out);

// REL_POSE_<i> -> i; -1 when the channel does not end in a valid aircraft id.
int channelId(const std::string& channel);

}  // namespace glint::view

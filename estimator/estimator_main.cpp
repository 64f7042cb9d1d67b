// glint-estimator --id I: relative poses of every neighbour of aircraft I (REL_POSE_<id>).
#include <glint/agent_state_t.hpp>
#include <glint/blob_observation_t.hpp>

#include "lcmtypes/runtime/process.hpp"

using glint::runtime::Process;

int main(int argc, char** argv) {
  return glint::runtime::processMain("glint-estimator", argc, argv, nullptr, [](Process& process) {
    process.bus().subscribe<glint::agent_state_t>(
        "AGENT_STATE_[0-9]+", [](const glint::agent_state_t&, const std::string&) {}, 1000);
    process.bus().subscribe<glint::blob_observation_t>(
        glint::runtime::channel("BLOBS", process.id()),
        [](const glint::blob_observation_t&, const std::string&) {}, 200);
  });
}

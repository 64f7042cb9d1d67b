// glint-agent --id I [--camera]: the onboard agent (agents/agent_process.hpp). Its camera is the
// aircraft's own: with --camera it reads the camera driver's frames on CAMERA_<I>. It builds
// and links without the simulator; the simulated camera (frames rendered from the simulator's
// truth, --scenario) is glint-sim-agent's.
#include "agents/agent_process.hpp"

int main(int argc, char** argv) {
  return glint::agents::agentMain(argc, argv, glint::agents::onboardCameraFactory());
}

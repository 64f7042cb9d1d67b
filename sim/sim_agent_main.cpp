// glint-sim-agent --id I [--camera] [--scenario S]: the agent (agents/agent_process.hpp) with a
// simulated camera, rendered from the simulator's TRUTH (sim/simulated_camera.hpp). The
// scenario's camera section sets the camera and scene; it reports as "glint-agent" (status
// channel STATUS_AGENT_<I>), because to the rest of the swarm it is that aircraft's agent.
// --camera-capture DIR: every rendered frame, lossless, in DIR/camera_<I>.mkv + .csv (docs/camera.md).
#include "agents/agent_process.hpp"
#include "sim/simulated_camera.hpp"

int main(int argc, char** argv) {
  return glint::agents::agentMain(argc, argv, glint::sim::simulatedCameraFactory());
}

// glint-agent --id I [--camera]: the onboard agent (agents/agent_process.hpp). Its camera is the
// aircraft's own: with --camera it reads the camera driver's frames on CAMERA_<I>. It builds
// and links without the simulator.
//
// The simulated camera (frames rendered from the simulator's truth) is glint-sim-agent's. A
// command line that still asks glint-agent for a scenario (--scenario, the launcher's old way
// of starting a simulated camera) is handed on unchanged to glint-sim-agent next to this
// executable, so existing swarm launches keep working while they move over.
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "agents/agent_process.hpp"

namespace {

bool asksForScenario(int argc, char** argv) {
  for (int k = 1; k < argc; ++k)
    if (std::strcmp(argv[k], "--scenario") == 0 || std::strncmp(argv[k], "--scenario=", 11) == 0) return true;
  return false;
}

// Replaces this process with glint-sim-agent from the same directory; returns only on failure.
int execSimAgent(int argc, char** argv) {
  char self[PATH_MAX];
  const ssize_t n = ::readlink("/proc/self/exe", self, sizeof(self) - 1);
  if (n <= 0) {
    std::fprintf(stderr, "glint-agent: error: --scenario needs glint-sim-agent (cannot locate this executable)\n");
    return 2;
  }
  self[n] = '\0';
  std::string path(self);
  path = path.substr(0, path.find_last_of('/') + 1) + "glint-sim-agent";
  std::vector<char*> args(argv, argv + argc);
  args[0] = path.data();
  args.push_back(nullptr);
  ::execv(path.c_str(), args.data());
  std::fprintf(stderr, "glint-agent: error: --scenario is for the simulated camera: cannot start %s: %s\n",
               path.c_str(), std::strerror(errno));
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  if (asksForScenario(argc, argv)) return execSimAgent(argc, argv);
  return glint::agents::agentMain(argc, argv, glint::agents::onboardCameraFactory());
}

// glint-controller --id I [--leader]: the leader-anchored formation controller (paper 001,
// Sec. III-D). Followers compute a command from every REL_POSE_<I> (10 Hz); the leader holds its
// place from its own odometry (ODOM_<I>). The shape comes from FORMATION (it may change during a
// run). No shape, no estimate or a stale one means hover; every command is bounded. The logic is
// ControllerProcess's, which glint-replay --controllers runs too.
#include "controller/controller_process.hpp"
#include "runtime/process.hpp"

int main(int argc, char** argv) {
  glint::controller::ControllerNodeOptions options;
  std::unique_ptr<glint::controller::ControllerProcess> controller;
  return glint::runtime::processMain(
      "glint-controller", argc, argv, [&](CLI::App& app) { glint::controller::addControllerOptions(app, options); },
      [&](glint::runtime::Process& process) {
        controller = std::make_unique<glint::controller::ControllerProcess>(process.bus(), process.id(), options, &process);
      });
}

// glint-estimator --id I [--estimator aml|ekf] [--tau S] [--joint on|off|auto] [--calib FILE ...]:
// the relative poses of every neighbour of aircraft I. Subscribes every AGENT_STATE_<j>
// (velocity, height, yaw, ranges) and publishes REL_POSE_<I> each time its own broadcast arrives
// (10 Hz, message time): per neighbour the UWB pose, with a camera (--calib, BLOBS_<I>) the
// reflection and marker-baseline estimates, and the fused pose, which says in `sources` what it
// rests on. A neighbour that falls silent is reported stale. The logic is EstimatorProcess's.
#include "estimator/estimator_process.hpp"
#include "runtime/process.hpp"

#include <chrono>

int main(int argc, char** argv) {
  glint::estimator::EstimatorSettings settings;
  std::unique_ptr<glint::estimator::EstimatorProcess> estimator;
  return glint::runtime::processMain(
      "glint-estimator", argc, argv,
      [&](CLI::App& app) { glint::estimator::addEstimatorOptions(app, settings); },
      [&](glint::runtime::Process& process) {
        estimator = std::make_unique<glint::estimator::EstimatorProcess>(process.bus(), process.id(), settings, &process);
        // It hears every aircraft's state (400 a second at forty aircraft) and publishes at
        // 10 Hz: in batches of 10 ms it wakes 100 times a second, not 400, its estimates at most
        // 10 ms later.
        process.bus().setBatchCycle(std::chrono::milliseconds(10));
      });
}

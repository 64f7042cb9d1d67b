// Time of one SwarmEstimator::estimates() call (10 Hz per observer in the estimator process) with
// five agents of the formation-converge scenario, pairwise only vs joint refinement, for hold
// (zero commands) and random flight. Each iteration adds the next 100 ms of broadcasts (not timed)
// and times the estimates() call, so the joint solve is warm-started as in the process.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "estimator/estimator_node.hpp"
#include "estimator/swarm_estimator.hpp"
#include "sensor_simulator.hpp"
#include "sim/scenario_path.hpp"

namespace {

using Batch = std::vector<glint::estimator::AgentStateSample>;  // broadcasts of one 100 ms

std::vector<Batch> record(bool hold, double duration_s) {
  auto scenario = glint::sim::loadScenario(glint::sim::resolveScenarioPath("formation-converge"));
  scenario.seed = 5;
  scenario.duration_s = duration_s;
  glint::estimator::testing::WorldSensorSimulator sensors(scenario);
  glint::sim::World& world = sensors.world();
  const int n = sensors.numAgents();
  std::mt19937_64 rng(5);
  std::normal_distribution<double> gauss(0.0, 0.25);
  std::vector<Eigen::Vector3d> cmd(n, Eigen::Vector3d::Zero());
  std::vector<Batch> batches(1);
  while (!sensors.done()) {
    if (world.utime() % 2000000 == 0)
      for (auto& c : cmd) c = hold ? Eigen::Vector3d::Zero() : Eigen::Vector3d(gauss(rng), gauss(rng), 0.2 * gauss(rng));
    for (int id = 0; id < n; ++id) world.setVelocityCommand(id, cmd[id], world.utime());
    for (const auto& msg : sensors.step(0.002).broadcasts) batches.back().push_back(glint::estimator::toSample(msg));
    if (world.utime() % 100000 == 0) batches.emplace_back();
  }
  return batches;
}

void BM_Estimates(benchmark::State& state) {
  const bool joint = state.range(0) != 0, hold = state.range(1) != 0;
  static const std::vector<Batch> streams[2] = {record(false, 60.0), record(true, 60.0)};
  const auto& batches = streams[hold ? 1 : 0];
  const size_t warmup = 150;  // 15 s: the window is full and the joint solve warm
  glint::estimator::SwarmEstimatorParams params;
  params.joint.enabled = joint;
  std::unique_ptr<glint::estimator::SwarmEstimator> est;
  size_t next = batches.size();
  int64_t now = 0;
  auto feed = [&](size_t k) {
    for (const auto& s : batches[k]) {
      est->addAgentState(s);
      now = std::max(now, s.utime);
    }
  };
  for (auto _ : state) {
    state.PauseTiming();
    if (next >= batches.size()) {
      est = std::make_unique<glint::estimator::SwarmEstimator>(0, params);
      for (next = 0; next < warmup; ++next) {
        feed(next);
        est->estimates(now);
      }
    }
    feed(next++);
    state.ResumeTiming();
    benchmark::DoNotOptimize(est->estimates(now));
  }
}

}  // namespace

BENCHMARK(BM_Estimates)->ArgNames({"joint", "hold"})->Args({0, 1})->Args({1, 1})->Args({0, 0})->Args({1, 0})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();

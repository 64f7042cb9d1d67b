// A scenario's faults and phases: parsed with the field named on every error, mapped to each
// process's faults (rules in order, windows adding up, a seed per process), and the figures per
// phase on a synthetic run whose answers are known.
#include <gtest/gtest.h>

#include <cmath>

#include "sim/scenario.hpp"
#include "sim/scenario_path.hpp"
#include "swarm/fault_plan.hpp"
#include "swarm/phase_eval.hpp"

using glint::swarm::FaultPlan;
using glint::swarm::faultsForProcess;
using glint::swarm::parseFaultPlan;

namespace {
std::string errorOf(const std::string& yaml) {
  try {
    parseFaultPlan(yaml, "s.yaml");
  } catch (const glint::sim::ScenarioError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(FaultPlan, TheFaultsScenarioLoadsAndGivesEachProcessItsFaults) {
  const std::string path = glint::sim::resolveScenarioPath("faults");
  EXPECT_NO_THROW(glint::sim::loadScenario(path));  // the scenario parser leaves both sections alone
  const FaultPlan plan = glint::swarm::loadFaultPlan(path);
  ASSERT_GE(plan.phases.size(), 5u);
  EXPECT_EQ(plan.phases[1].name, "leader-silent");
  EXPECT_DOUBLE_EQ(plan.phases[1].from_s, 30.0);
  EXPECT_DOUBLE_EQ(plan.phases[1].to_s, 40.0);
  const auto sim = faultsForProcess(plan, "glint-sim");
  EXPECT_DOUBLE_EQ(sim.loss, 0.05);
  EXPECT_FALSE(sim.clockFaults());
  const auto agent0 = faultsForProcess(plan, "glint-agent-0");
  ASSERT_EQ(agent0.mute.size(), 1u);
  EXPECT_DOUBLE_EQ(agent0.mute[0].from_s, 30.0);
  EXPECT_TRUE(faultsForProcess(plan, "glint-controller-0").mute.empty());  // its commands still fly it
  EXPECT_DOUBLE_EQ(faultsForProcess(plan, "glint-agent-1").clock_offset_ms, 50.0);
  EXPECT_DOUBLE_EQ(faultsForProcess(plan, "glint-controller-2").clock_drift_ppm, 100.0);
  EXPECT_EQ(faultsForProcess(plan, "glint-estimator-4").partition.size(), 1u);
  EXPECT_TRUE(faultsForProcess(plan, "glint-agent-4").partition.empty());
  // Every process its own stream, the same every time.
  EXPECT_NE(faultsForProcess(plan, "glint-agent-1").seed, faultsForProcess(plan, "glint-agent-2").seed);
  EXPECT_NE(faultsForProcess(plan, "glint-agent-1").seed, faultsForProcess(plan, "glint-estimator-1").seed);
  EXPECT_EQ(faultsForProcess(plan, "glint-agent-1").seed, faultsForProcess(plan, "glint-agent-1").seed);
}

TEST(FaultPlan, LaterRulesWinAndWindowsAddUp) {
  const FaultPlan plan = parseFaultPlan(R"(
faults:
  rules:
    - {processes: all, aircraft: all, loss: 0.2, mute_s: [[1, 2]]}
    - {processes: [estimator], aircraft: [3], loss: 0.4, burst_loss: 0.1, burst_length: 3, mute_s: [[5, 6]]}
)");
  const auto e3 = faultsForProcess(plan, "glint-estimator-3");
  EXPECT_DOUBLE_EQ(e3.loss, 0.4);
  EXPECT_DOUBLE_EQ(e3.burst_length, 3.0);
  EXPECT_EQ(e3.mute.size(), 2u);
  const auto e2 = faultsForProcess(plan, "glint-estimator-2");
  EXPECT_DOUBLE_EQ(e2.loss, 0.2);
  EXPECT_EQ(e2.mute.size(), 1u);
  // The launcher's own --fault-* are the base every rule goes over.
  glint::runtime::FaultSpec base;
  base.delay_ms = 40;
  EXPECT_DOUBLE_EQ(faultsForProcess(plan, "glint-agent-0", base).delay_ms, 40.0);
  EXPECT_FALSE(faultsForProcess(FaultPlan{}, "glint-agent-0").any());  // no plan: no faults
  EXPECT_THROW(faultsForProcess(plan, "glint-foo-1"), glint::sim::ScenarioError);
}

TEST(FaultPlan, EveryMistakeIsNamed) {
  EXPECT_NE(errorOf("faults: {rules: [{loss: 1.5}]}").find("faults.rules[0].loss: expected a finite number in [0, 0.95]"),
            std::string::npos);
  EXPECT_NE(errorOf("faults: {rules: [{los: 0.1}]}").find("faults.rules[0].los: unknown key"), std::string::npos);
  EXPECT_NE(errorOf("faults: {rules: [{processes: [pilot]}]}").find("unknown process kind 'pilot'"), std::string::npos);
  EXPECT_NE(errorOf("faults: {rules: [{mute_s: [[5, 3]]}]}").find("faults.rules[0].mute_s[0]: to_s must be after"),
            std::string::npos);
  EXPECT_NE(errorOf("faults: {rules: [{partition_s: [[.nan, 3]]}]}").find("partition_s[0]"), std::string::npos);
  EXPECT_NE(errorOf("faults: {rules: [{aircraft: [-1]}]}").find("aircraft"), std::string::npos);
  EXPECT_NE(errorOf("phases: [{name: a, from_s: 5, to_s: 4}]").find("phases[0]: to_s must be after from_s"),
            std::string::npos);
  EXPECT_NE(errorOf("phases: [{name: a, from_s: 5}]").find("phases[0]: expected {name, from_s, to_s}"), std::string::npos);
  EXPECT_NE(errorOf("faults: {seeds: 3}").find("faults.seeds: unknown key"), std::string::npos);
  EXPECT_NE(errorOf("faults: [1, 2]").find("s.yaml:1: faults: expected a mapping"), std::string::npos);
  // A burst loss the chain cannot give: refused when the process's faults are made.
  const FaultPlan bad = parseFaultPlan("faults: {rules: [{burst_loss: 0.9, burst_length: 1}]}");
  EXPECT_THROW(faultsForProcess(bad, "glint-agent-0"), glint::sim::ScenarioError);
}

TEST(PhaseFigures, HoverTimeResumeAndMeansOnAKnownRun) {
  using namespace glint::eval;
  RunReport report;
  // Formation error 0.1 m, up to 0.5 m during [10, 20) and back down linearly over 20..24 s.
  for (int k = 0; k < 400; ++k) {
    const double t = k * 0.1;
    double e = 0.1;
    if (t >= 10 && t < 20) e = 0.5;
    if (t >= 20 && t < 24) e = 0.5 - 0.4 * (t - 20) / 4;
    report.formation.t_s.push_back(t);
    report.formation.mean_err_m.push_back(e);
  }
  report.has_primary = true;
  report.primary = Source::kUwb;
  auto& src = report.sources[Source::kUwb];
  for (int k = 0; k < 400; ++k) src.bins.push_back(TimeBin{k * 0.1, k < 100 ? 0.3 : 0.2, 5.0, 4});
  // Followers 1 and 2 at 10 Hz: fly at 0.2 m/s, hover from 10.6 s (1) and 10.8 s (2) to 20 s.
  std::vector<CommandSample> cmds;
  for (int k = 0; k < 400; ++k) {
    const double t = k * 0.1 + 0.05;
    for (int id : {1, 2}) {
      const bool hover = t >= (id == 1 ? 10.6 : 10.8) && t < 20.0;
      cmds.push_back({t, id, hover ? 0.0 : 0.2, hover});
    }
  }
  const auto f = evaluatePhases(report, cmds, {{"calm", 0, 10}, {"silent", 10, 20}}, {1, 2});
  ASSERT_EQ(f.size(), 2u);
  EXPECT_NEAR(*f[0].rel_err_mean_m, 0.3, 1e-12);
  EXPECT_NEAR(*f[0].formation_err_mean_m, 0.1, 1e-12);
  EXPECT_FALSE(f[0].all_hovering_after_s.has_value());  // they flew all along
  EXPECT_NEAR(*f[1].formation_err_max_m, 0.5, 1e-12);
  EXPECT_NEAR(*f[1].all_hovering_after_s, 0.85, 1e-9);  // follower 2's first hover command at 10.85 s
  EXPECT_NEAR(f[1].hover_fraction, (94.0 + 92.0) / 200.0, 1e-12);
  EXPECT_NEAR(*f[1].formation_err_before_m, 0.1, 1e-12);
  // The 1 s trailing mean (~ the error 0.5 s before) is within 0.05 m of the 0.1 m before from
  // 24.0 s on: resumed 4 s after the end.
  ASSERT_TRUE(f[1].formation_resumed_after_s.has_value());
  EXPECT_NEAR(*f[1].formation_resumed_after_s, 4.0, 0.15);
  // Following again with the first command after the end (20.05 s).
  ASSERT_TRUE(f[1].following_after_s.has_value());
  EXPECT_NEAR(*f[1].following_after_s, 0.05, 1e-9);
}

// The ranging schedule (sim/ranging_schedule): the budget is kept, five aircraft stay on the
// paper's round robin, large swarms spend the slots on formation neighbours and the leader, every
// pair is still ranged, and new and lost pairs are served from the reserved slots.
#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "sim/ranging_schedule.hpp"
#include "sim/world.hpp"

namespace glint::sim {
namespace {

const std::string kScenarioDir = std::string(GLINT_SOURCE_DIR) + "/config/scenarios/";

std::vector<std::pair<int, int>> allPairs(int n) {
  std::vector<std::pair<int, int>> p;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) p.emplace_back(i, j);
  return p;
}

// Slot counts per pair over seconds_s of slots at the budget (every exchange succeeds).
std::vector<int> countSlots(RangingSchedule& sched, double budget_hz, double seconds_s, int64_t t0 = 0) {
  std::vector<int> counts(sched.pairs().size(), 0);
  const auto slot_us = static_cast<int64_t>(1e6 / budget_hz);
  const auto slots = static_cast<int64_t>(seconds_s * budget_hz);
  for (int64_t k = 1; k <= slots; ++k) {
    const std::size_t p = sched.next(t0 + k * slot_us);
    ++counts.at(p);
    sched.report(p, true, t0 + k * slot_us);
  }
  return counts;
}

TEST(SimRangingSchedule, FiveAircraftKeepTheRoundRobin) {
  const Scenario s = loadScenario(kScenarioDir + "formation-converge.yaml");
  RangingSchedule sched(s, allPairs(5));
  EXPECT_TRUE(sched.roundRobin());  // 25 Hz per pair >= 10 Hz
  for (int k = 0; k < 30; ++k) EXPECT_EQ(sched.next(4000 * (k + 1)), static_cast<std::size_t>(k % 10));
}

TEST(SimRangingSchedule, TwentyAircraftSpendTheBudgetOnNeighboursAndTheLeader) {
  const Scenario s = loadScenario(kScenarioDir + "formation-converge-20.yaml");
  ASSERT_EQ(s.numAgents(), 20);
  RangingSchedule sched(s, allPairs(20));
  ASSERT_FALSE(sched.roundRobin());
  // Warm-up: every pair's first exchanges (new pairs) come from the reserved slots.
  countSlots(sched, 250.0, 30.0);
  const std::vector<int> c = countSlots(sched, 250.0, 60.0, 30000000);
  int total = 0, priority_pairs = 0;
  double min_priority_hz = 1e9, max_background_hz = 0.0, min_background_hz = 1e9;
  for (std::size_t p = 0; p < c.size(); ++p) {
    total += c[p];
    const double hz = c[p] / 60.0;
    const auto [i, j] = sched.pairs()[p];
    if (i == s.leader_id) {
      EXPECT_TRUE(sched.isPriorityPair(p)) << i << "-" << j;
    }
    if (sched.isPriorityPair(p)) {
      ++priority_pairs;
      min_priority_hz = std::min(min_priority_hz, hz);
    } else {
      max_background_hz = std::max(max_background_hz, hz);
      min_background_hz = std::min(min_background_hz, hz);
    }
  }
  std::printf("%d priority pairs >= %.2f Hz, background %.2f..%.2f Hz\n", priority_pairs, min_priority_hz,
              min_background_hz, max_background_hz);
  EXPECT_EQ(total, 15000);  // the budget: 250 ranges/s, every slot used
  EXPECT_GT(priority_pairs, 19);   // the leader's 19 and the lattice neighbours
  EXPECT_LT(priority_pairs, 100);
  // Planned: 85 % of 250 = 212.5 slots/s; background 0.3 Hz, the rest shared by the priority pairs.
  EXPECT_GT(min_priority_hz, 2.0);
  EXPECT_GT(min_background_hz, 0.25);   // every pair is still ranged
  EXPECT_LT(max_background_hz, 0.6);    // reserved slots give a little more to some
  EXPECT_GT(min_priority_hz, 4.0 * max_background_hz);
}

TEST(SimRangingSchedule, NewPairsAreRangedEarly) {
  const Scenario s = loadScenario(kScenarioDir + "formation-converge-20.yaml");
  RangingSchedule sched(s, allPairs(20));
  // Background pairs alone would wait ~3 s each for a first range; the reserved slots give every
  // pair its first new_pair_ranges exchanges within ~15 s.
  const std::vector<int> c = countSlots(sched, 250.0, 15.0);
  for (std::size_t p = 0; p < c.size(); ++p) EXPECT_GE(c[p], s.ranging.new_pair_ranges) << p;
}

TEST(SimRangingSchedule, LostPairsAreRetriedSooner) {
  const Scenario s = loadScenario(kScenarioDir + "formation-converge-20.yaml");
  RangingSchedule sched(s, allPairs(20));
  countSlots(sched, 250.0, 30.0);
  // Pair 0-1 (leader) keeps failing from t = 30 s: its successes stop, so it becomes lost and the
  // reserved slots retry it far more often than its plan (~2.9 Hz).
  int tries = 0;
  for (int64_t k = 1; k <= 2500; ++k) {  // 10 s
    const int64_t t = 30000000 + k * 4000;
    const std::size_t p = sched.next(t);
    if (p == 0) ++tries;
    sched.report(p, p != 0, t);
  }
  EXPECT_GT(tries, 100);  // planned alone: ~29 in 10 s
}

TEST(SimRangingSchedule, WorldKeepsTheBudgetAndEveryPairAtScale) {
  Scenario s = loadScenario(kScenarioDir + "formation-converge-40.yaml");
  s.duration_s = 40.0;
  World w(s);
  std::map<std::pair<int, int>, int> per_pair;
  int total = 0;
  for (int step = 0; step < 20000; ++step) {  // 40 s
    for (const auto& r : w.step(0.002).ranges) {
      ++per_pair[{r.id_a, r.id_b}];
      ++total;
    }
  }
  EXPECT_EQ(total, 10000);
  EXPECT_EQ(per_pair.size(), 780u);  // every pair ranged at least once
}

TEST(SimRangingSchedule, ScenarioSettingsAreChecked) {
  EXPECT_THROW(parseScenario("num_agents: 10\nranging: {policy: fastest}\n"), ScenarioError);
  EXPECT_THROW(parseScenario("num_agents: 10\nranging: {reserved_fraction: 0.9}\n"), ScenarioError);
  EXPECT_THROW(parseScenario("num_agents: 10\nranging: {neighbours: -1}\n"), ScenarioError);
  EXPECT_THROW(parseScenario("num_agents: 10\nranging: {background_pair_hz: .nan}\n"), ScenarioError);
  EXPECT_THROW(parseScenario("num_agents: 10\nranging: {unknown: 1}\n"), ScenarioError);
  const Scenario ok = parseScenario("num_agents: 10\nranging: {policy: priority, neighbours: 3}\n");
  EXPECT_EQ(ok.ranging.policy, "priority");
  EXPECT_EQ(ok.ranging.neighbours, 3);
}

}  // namespace
}  // namespace glint::sim

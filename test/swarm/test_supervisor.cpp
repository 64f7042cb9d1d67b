// glint-launch's supervision: the restart policy (back-off, budget, the series starting again
// after a stable run), the scenario's scheduled kills (parsed and refused like hostile input),
// and the supervised set on real processes (a process that dies at once spends its budget
// without holding anyone up, then fails the run naming it).
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include "swarm/kill_schedule.hpp"
#include "swarm/supervised_set.hpp"
#include "swarm/supervisor.hpp"

using namespace glint::swarm;

TEST(RestartPolicy, BackOffDoublesUpToTheMaximumAndTheBudgetEndsIt) {
  RestartPolicy p;
  p.budget = 5;
  p.backoff_initial_s = 0.2;
  p.backoff_factor = 2.0;
  p.backoff_max_s = 0.7;
  p.stable_after_s = 10.0;
  Supervisor s(p);
  s.onStarted("glint-estimator-1", 0.0);
  const double expected[] = {0.2, 0.4, 0.7, 0.7, 0.7};
  double now = 1.0;
  for (int k = 0; k < 5; ++k) {
    const RestartDecision d = s.onDeath("glint-estimator-1", now);
    ASSERT_TRUE(d.restart) << k;
    EXPECT_DOUBLE_EQ(d.backoff_s, expected[k]) << k;
    EXPECT_DOUBLE_EQ(d.at_s, now + expected[k]);
    EXPECT_EQ(d.restart_number, k + 1);
    now = d.at_s;
    s.onStarted("glint-estimator-1", now);
    now += 0.5;  // dies again half a second later
  }
  EXPECT_FALSE(s.onDeath("glint-estimator-1", now).restart);  // budget spent
  EXPECT_EQ(s.restarts("glint-estimator-1"), 5);
  EXPECT_EQ(s.restarts("glint-agent-0"), 0);  // budgets are per process
  EXPECT_TRUE(s.onDeath("glint-agent-0", now).restart);
}

TEST(RestartPolicy, AStableRunStartsTheSeriesAgain) {
  RestartPolicy p;
  p.budget = 3;
  p.backoff_initial_s = 0.2;
  Supervisor s(p);
  s.onStarted("a", 0.0);
  EXPECT_DOUBLE_EQ(s.onDeath("a", 20.0).backoff_s, 0.2);
  s.onStarted("a", 20.2);
  EXPECT_DOUBLE_EQ(s.onDeath("a", 21.0).backoff_s, 0.4);  // up 0.8 s: the series goes on
  s.onStarted("a", 21.4);
  EXPECT_DOUBLE_EQ(s.onDeath("a", 60.0).backoff_s, 0.2);  // up 38 s: a new series
  s.onStarted("a", 60.2);
  EXPECT_FALSE(s.onDeath("a", 90.0).restart);  // but the budget is for the whole run
  EXPECT_EQ(s.restartCounts().at("a"), 3);
}

TEST(RestartPolicy, NoBudgetMeansADeathFailsTheRun) {
  RestartPolicy p;
  p.budget = 0;
  Supervisor s(p);
  s.onStarted("a", 0.0);
  EXPECT_FALSE(s.onDeath("a", 1.0).restart);
}

TEST(RestartPolicy, BadPoliciesAreRefused) {
  RestartPolicy p;
  EXPECT_EQ(checkPolicy(p), "");
  p.backoff_initial_s = std::nan("");
  EXPECT_NE(checkPolicy(p), "");
  p = RestartPolicy{};
  p.backoff_factor = 0.5;
  EXPECT_NE(checkPolicy(p).find("factor"), std::string::npos);
  p = RestartPolicy{};
  p.backoff_max_s = 0.05;  // below the first
  EXPECT_NE(checkPolicy(p).find("longest"), std::string::npos);
  p = RestartPolicy{};
  p.budget = -1;
  EXPECT_NE(checkPolicy(p).find("budget"), std::string::npos);
}

TEST(KillSchedule, ParsesAndSortsTheKills) {
  const auto kills = parseKills(R"(
name: x
kills:
  - {at_s: 20, process: glint-estimator-2, signal: KILL}
  - {at_s: 5.5, process: glint-agent-0, signal: SIGTERM}
  - {at_s: 12, process: glint-controller-1}
)",
                                "test.yaml", {0, 1, 2}, 30.0);
  ASSERT_EQ(kills.size(), 3u);
  EXPECT_DOUBLE_EQ(kills[0].at_s, 5.5);
  EXPECT_EQ(kills[0].process, "glint-agent-0");
  EXPECT_EQ(kills[0].signal, SIGTERM);
  EXPECT_EQ(kills[1].process, "glint-controller-1");
  EXPECT_EQ(kills[1].signal, SIGKILL);  // the default
  EXPECT_EQ(kills[2].signal_name, "KILL");
  EXPECT_TRUE(parseKills("name: x\n", "t.yaml", {0}, 10.0).empty());
}

TEST(KillSchedule, RefusesBadEntriesNamingTheLine) {
  const auto refused = [](const std::string& yaml) {
    try {
      parseKills(yaml, "s.yaml", {0, 1, 2}, 30.0);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(refused("kills:\n  - {at_s: 5, process: glint-sim}\n").find("s.yaml:2: kills: process 'glint-sim'"),
            std::string::npos);
  EXPECT_NE(refused("kills:\n  - {at_s: 5, process: glint-estimator-7}\n").find("not one of"), std::string::npos);
  EXPECT_NE(refused("kills:\n  - {at_s: .nan, process: glint-agent-1}\n").find("at_s"), std::string::npos);
  EXPECT_NE(refused("kills:\n  - {at_s: 31, process: glint-agent-1}\n").find("not in (0, 30"), std::string::npos);
  EXPECT_NE(refused("kills:\n  - {at_s: -1, process: glint-agent-1}\n").find("not in"), std::string::npos);
  EXPECT_NE(refused("kills:\n  - {at_s: soon, process: glint-agent-1}\n").find("expected a number"), std::string::npos);
  EXPECT_NE(refused("kills:\n  - {at_s: 3, process: glint-agent-1, signal: HUP}\n").find("signal 'HUP'"), std::string::npos);
  EXPECT_NE(refused("kills:\n  - {at_s: 3, process: glint-agent-1, when: now}\n").find("unknown key 'when'"), std::string::npos);
  EXPECT_NE(refused("kills:\n  - {process: glint-agent-1}\n").find("at_s"), std::string::npos);
  EXPECT_NE(refused("kills: {at_s: 3}\n").find("expected a list"), std::string::npos);
  EXPECT_NE(refused("kills:\n  - 3\n").find("mapping"), std::string::npos);
  std::string many = "kills:\n";
  for (int k = 0; k <= kMaxKills; ++k) many += "  - {at_s: 1, process: glint-agent-0}\n";
  EXPECT_NE(refused(many).find("more than"), std::string::npos);
}

namespace {

double nowS() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

}  // namespace

TEST(SupervisedSet, AProcessDyingAtOnceSpendsItsBudgetThenFailsTheRunNamingIt) {
  const auto dir = std::filesystem::path(::testing::TempDir()) / ("sup_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  RestartPolicy p;
  p.budget = 3;
  p.backoff_initial_s = 0.05;
  SupervisedSet set(p, dir.string());
  set.start("glint-agent-0", {"/bin/sh", "-c", "exit 3"}, true);
  set.start("glint-estimator-0", {"/bin/sleep", "30"}, true);
  std::string death;
  bool finished = false;
  const double t0 = nowS();
  double longest_poll_s = 0.0;
  while (death.empty() && nowS() - t0 < 10.0) {
    const double before = nowS();
    death = set.poll(nowS(), 1.0, &finished);
    longest_poll_s = std::max(longest_poll_s, nowS() - before);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_FALSE(finished);
  EXPECT_NE(death.find("glint-agent-0 (exit code 3; restart budget of 3 spent)"), std::string::npos) << death;
  EXPECT_LT(nowS() - t0, 0.05 + 0.1 + 0.2 + 1.5);  // the back-offs and little else
  EXPECT_LT(longest_poll_s, 0.05);                  // nothing blocks
  const auto record = set.record();
  EXPECT_EQ(record["restarts"]["glint-agent-0"], 3);
  EXPECT_EQ(record["restarts"]["glint-estimator-0"], 0);
  EXPECT_EQ(record["total"], 3);
  EXPECT_TRUE(std::filesystem::exists(dir / "glint-agent-0.restart3.log"));
  const auto crashed = set.stopAll();
  ASSERT_EQ(crashed.size(), 2u);  // the spent one, and sleep stopped by SIGTERM (not a clean exit)
  EXPECT_NE(crashed[0].find("glint-agent-0"), std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST(SupervisedSet, AKilledProcessIsRestartedAndTheSimulatorsEndFinishesTheRun) {
  const auto dir = std::filesystem::path(::testing::TempDir()) / ("sup2_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  SupervisedSet set(RestartPolicy{}, dir.string());
  // A process that stops cleanly on SIGTERM, as glint's do.
  set.start("glint-controller-1", {"/bin/sh", "-c", "trap 'exit 0' TERM; while true; do sleep 0.05; done"}, true);
  set.start("glint-sim", {"/bin/sh", "-c", "sleep 1.5"}, false, true);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  ASSERT_TRUE(set.signal("glint-controller-1", SIGKILL));
  set.noteKill("glint-controller-1", "KILL", 0.2, 0.21, true);
  bool finished = false;
  std::string death;
  const double t0 = nowS();
  bool restarted_seen = false;
  while (!finished && death.empty() && nowS() - t0 < 5.0) {
    death = set.poll(nowS(), nowS() - t0, &finished);
    restarted_seen = restarted_seen || set.record()["restarts"]["glint-controller-1"] == 1;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_TRUE(finished);
  EXPECT_EQ(death, "");
  EXPECT_TRUE(restarted_seen);
  EXPECT_TRUE(set.signal("glint-controller-1", 0));  // running again
  EXPECT_TRUE(set.stopAll().empty());                // and it stops cleanly
  const auto record = set.record();
  EXPECT_EQ(record["total"], 1);
  ASSERT_EQ(record["events"].size(), 2u);
  EXPECT_EQ(record["events"][0]["event"], "died");
  EXPECT_EQ(record["events"][0]["exit"], "killed by signal 9");
  EXPECT_EQ(record["events"][1]["event"], "restarted");
  EXPECT_EQ(record["kills"][0]["process"], "glint-controller-1");
  std::filesystem::remove_all(dir);
}

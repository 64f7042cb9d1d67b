// Supervision and warm restart end to end, in a private network namespace: glint-launch flies
// three aircraft (30 s at speed 2) while its scenario kills (SIGKILL) an estimator, an agent and
// a controller; each is restarted by the launcher, the run ends 0, the launcher's last lines give
// every kill's recovery figures, and glint-eval's summary.json counts the restarts and gives per
// kill (simulated time; swarm/recovery.hpp): the output back within 1 s, the restarted estimator
// resumed from its checkpoint with a valid estimate within 1 s and its error within 10 % of the
// others' within 2 s; the agent's (the others' estimates about it, and its own observer's) and
// the controller's (its follower's formation error) back within 10 % of their own level relative
// to the others (the ratio over the 5 s before the kill) within 2 s.
#include <gtest/gtest.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "process_harness.hpp"

namespace fs = std::filesystem;
using glint::testing::Child;
using glint::testing::InNamespace;

namespace {

std::string readFile(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

class SupervisedSwarm : public InNamespace {};

TEST_F(SupervisedSwarm, KilledProcessesAreRestartedAndRecover) {
  const std::string dir = ::testing::TempDir() + "/glint_supervised_" + std::to_string(getpid());
  fs::remove_all(dir);
  Child launch({glint::testing::binDir() + "/glint-launch", "--lcm-url", glint::testing::kTestLcmUrl, "--scenario",
                GLINT_TEST_SCENARIO, "--agents", "3", "--speed", "2", "--out", dir},
               logPath("supervised_launch"));
  const int code = launch.waitExit(std::chrono::seconds(90));
  if (code == -1) launch.stop(std::chrono::milliseconds(3000), SIGINT);
  const std::string output = launch.output();
  ASSERT_EQ(code, 0) << output;
  EXPECT_EQ(glint::testing::countOccurrences(output, "scheduled kill at"), 3) << output;
  // The restarted estimator resumed from its checkpoint.
  const std::string est_log = readFile(fs::path(dir) / "logs" / "glint-estimator-1.restart1.log");
  EXPECT_NE(est_log.find("resumed from the checkpoint"), std::string::npos) << est_log;

  Child eval({glint::testing::binDir() + "/glint-eval", dir + "/swarm.lcmlog", "--out", dir, "--processes",
              dir + "/processes.json", "--no-plots"},
             logPath("supervised_eval"));
  ASSERT_EQ(eval.waitExit(std::chrono::seconds(60)), 0) << eval.output();
  const auto summary = nlohmann::json::parse(readFile(fs::path(dir) / "summary.json"));
  const auto& restarts = summary.at("restarts");
  EXPECT_EQ(restarts.at("total"), 3) << restarts.dump(2);
  EXPECT_EQ(restarts.at("per_process").at("glint-estimator-1"), 1);
  EXPECT_EQ(restarts.at("per_process").at("glint-agent-2"), 1);
  EXPECT_EQ(restarts.at("per_process").at("glint-controller-2"), 1);
  EXPECT_EQ(summary.at("processes").at("crashed"), 0);
  ASSERT_EQ(restarts.at("recovery").size(), 3u) << restarts.dump(2);
  std::printf("%s\n", restarts.at("recovery").dump(2).c_str());
  for (const char* process : {"glint-estimator-1", "glint-agent-2", "glint-controller-2"})
    EXPECT_NE(output.find(std::string("recovery of ") + process + ": restarted after"), std::string::npos) << output;
  for (const auto& r : restarts.at("recovery")) {
    const std::string what = r.dump();
    ASSERT_TRUE(r.at("restarted_after_s").is_number()) << what;
    ASSERT_TRUE(r.at("output_back_after_s").is_number()) << what;
    EXPECT_LE(r.at("output_back_after_s").get<double>(), 1.0) << what;
    ASSERT_TRUE(r.at("error_ratio_first_2s").is_number()) << what;
    ASSERT_TRUE(r.at("error_ratio_before").is_number()) << what;
    // Over the first 2 s after the kill, what it affects is not much worse relative to the rest.
    EXPECT_LE(r.at("error_ratio_first_2s").get<double>(), 1.5 * std::max(1.0, r.at("error_ratio_before").get<double>()))
        << what;
  }
  const auto& est = restarts.at("recovery")[0];
  EXPECT_EQ(est.at("kind"), "estimator");
  ASSERT_TRUE(est.at("valid_estimate_back_after_s").is_number());
  EXPECT_LE(est.at("valid_estimate_back_after_s").get<double>(), 1.0) << est.dump();
  ASSERT_TRUE(est.at("error_back_after_s").is_number()) << est.dump();
  EXPECT_LE(est.at("error_back_after_s").get<double>(), 2.0) << est.dump();
  // The agent (two comparisons) and the controller, each against its own level.
  const auto& agent = restarts.at("recovery")[1];
  const auto& controller = restarts.at("recovery")[2];
  EXPECT_EQ(agent.at("kind"), "agent");
  EXPECT_EQ(controller.at("kind"), "controller");
  ASSERT_EQ(agent.at("errors").size(), 2u) << agent.dump();
  ASSERT_EQ(controller.at("errors").size(), 1u) << controller.dump();
  for (const auto* r : {&agent, &controller}) {
    for (const auto& e : r->at("errors")) {
      ASSERT_TRUE(e.at("back_vs_before_after_s").is_number()) << r->dump();
      EXPECT_LE(e.at("back_vs_before_after_s").get<double>(), 2.0) << r->dump();
    }
    ASSERT_TRUE(r->at("error_back_vs_before_after_s").is_number()) << r->dump();
    EXPECT_LE(r->at("error_back_vs_before_after_s").get<double>(), 2.0) << r->dump();
  }
  // Converged and accurate despite the kills.
  ASSERT_TRUE(summary.at("convergence_time_s").is_number());
  fs::remove_all(dir);
}

// A live swarm with injected faults (glint-launch, three aircraft over udpm in a private network
// namespace): with 20 % independent loss on every process it still converges; with its leader
// silent for 10 s of message time every follower hovers within 1 s and the formation resumes
// within 10 s of the leader's return. Short runs (about 10-16 s of wall time each).
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include "process_harness.hpp"

namespace fs = std::filesystem;
using namespace std::chrono_literals;

namespace {

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

nlohmann::json readJson(const std::string& path) {
  std::ifstream in(path);
  if (!in) return nullptr;
  return nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
}

class FaultySwarm : public glint::testing::InNamespace {
 protected:
  std::string dir() const { return ::testing::TempDir() + "/glint_faulty_" + std::to_string(getpid()); }

  // glint-launch with args, then glint-eval (with the run's phases when it has any); false with
  // the output of what failed.
  bool launchAndEval(std::vector<std::string> args, std::string* why) {
    fs::remove_all(dir());
    std::vector<std::string> argv{glint::testing::binDir() + "/glint-launch", "--lcm-url", glint::testing::kTestLcmUrl,
                                  "--out", dir()};
    argv.insert(argv.end(), args.begin(), args.end());
    glint::testing::Child launch(argv, dir() + ".launch.log");
    if (launch.waitExit(90000ms) != 0) {
      *why = "glint-launch failed:\n" + launch.output();
      return false;
    }
    std::vector<std::string> eval{glint::testing::binDir() + "/glint-eval", dir() + "/swarm.lcmlog", "--no-plots"};
    if (fs::exists(dir() + "/faults.json")) eval.insert(eval.end(), {"--phases", dir() + "/faults.json"});
    glint::testing::Child ev(eval, dir() + ".eval.log");
    if (ev.waitExit(60000ms) != 0) {
      *why = "glint-eval failed:\n" + ev.output();
      return false;
    }
    summary_ = readJson(dir() + "/summary.json");
    return summary_.is_object();
  }
  nlohmann::json summary_;
};

}  // namespace

TEST_F(FaultySwarm, TwentyPercentLossOnEveryProcessStillConverges) {
  std::string why;
  ASSERT_TRUE(launchAndEval({"--agents", "3", "--duration", "20", "--speed", "2", "--fault-loss", "0.2"}, &why)) << why;
  ASSERT_TRUE(summary_["convergence_time_s"].is_number()) << summary_.dump(2);
  EXPECT_LT(summary_["convergence_time_s"].get<double>(), 15.0);
  EXPECT_LE(summary_["relative_error_m"]["after_convergence"].get<double>(), 0.555);
  // Every process lost about a fifth of what it received, and says so in its exit log.
  for (const char* p : {"glint-sim", "glint-agent-1", "glint-estimator-2", "glint-controller-0"}) {
    const std::string log = readFile(dir() + "/logs/" + p + ".log");
    std::smatch m;
    ASSERT_TRUE(std::regex_search(log, m, std::regex("faults: of (\\d+) received lost (\\d+)"))) << p << ":\n" << log;
    const double seen = std::stod(m[1]), lost = std::stod(m[2]);
    ASSERT_GT(seen, 100) << p;
    const double sigma = std::sqrt(seen * 0.2 * 0.8);
    EXPECT_NEAR(lost, 0.2 * seen, 4 * sigma) << p;
  }
}

TEST_F(FaultySwarm, LeaderSilentTenSecondsFollowersHoverWithinOneSecondAndResume) {
  // formation-converge with the leader's radio (its agent and estimator) muted from 8 to 18 s.
  const std::string scenario = ::testing::TempDir() + "/glint_leader_silent_" + std::to_string(getpid()) + ".yaml";
  std::ofstream(scenario) << readFile(std::string(GLINT_SOURCE_DIR) + "/config/scenarios/formation-converge.yaml")
                          << "\nfaults:\n  rules:\n    - {processes: [agent, estimator], aircraft: [0], mute_s: [[8, 18]]}\n"
                          << "phases:\n  - {name: before, from_s: 0, to_s: 8}\n"
                          << "  - {name: leader-silent, from_s: 8, to_s: 18}\n"
                          << "  - {name: leader-back, from_s: 18, to_s: 30}\n";
  std::string why;
  ASSERT_TRUE(launchAndEval({"--scenario", scenario, "--agents", "3", "--duration", "30", "--speed", "2"}, &why)) << why;
  const auto& phases = summary_["phases"];
  ASSERT_EQ(phases.size(), 3u) << summary_.dump(2);
  const auto& silent = phases[1];
  ASSERT_TRUE(silent["all_followers_hovering_after_s"].is_number()) << silent.dump(2);
  EXPECT_LE(silent["all_followers_hovering_after_s"].get<double>(), 1.0) << silent.dump(2);
  EXPECT_GT(silent["follower_hover_fraction"].get<double>(), 0.85) << silent.dump(2);
  ASSERT_TRUE(silent["followers_following_after_end_s"].is_number()) << silent.dump(2);
  EXPECT_LE(silent["followers_following_after_end_s"].get<double>(), 1.0) << silent.dump(2);
  ASSERT_TRUE(silent["formation_resumed_after_end_s"].is_number()) << silent.dump(2);
  EXPECT_LE(silent["formation_resumed_after_end_s"].get<double>(), 10.0) << silent.dump(2);
  // The followers said why, and the leader's agent counted what it did not send.
  const std::string ctl = readFile(dir() + "/logs/glint-controller-1.log");
  EXPECT_NE(ctl.find("leader 0 lost: holding position"), std::string::npos) << ctl;
  EXPECT_NE(ctl.find("leader 0 heard again"), std::string::npos) << ctl;
  std::smatch m;
  const std::string agent0 = readFile(dir() + "/logs/glint-agent-0.log");
  ASSERT_TRUE(std::regex_search(agent0, m, std::regex("muted (\\d+) sent"))) << agent0;
  EXPECT_NEAR(std::stod(m[1]), 100, 5);  // 10 s of 10 Hz broadcasts
}

// A scenario that names a swarm key (swarm_key: path, relative to the scenario file): glint-launch
// refuses a missing, unreadable or too short key before starting anything, with the scenario and
// the reason; with a good key every child gets --swarm-key and signs with it, so glint-eval with
// that key hears every process's heartbeat and with another key none (multi-process, inside a
// private network namespace).
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "process_harness.hpp"

namespace fs = std::filesystem;
using glint::testing::Child;
using glint::testing::InNamespace;
using namespace std::chrono_literals;

namespace {

const std::string kHexKey = "3f9a0c6b21d84e57a2c1f06e9b3d7a48c5e12f0b6d9a3c7e81f4b2a05d6c9e37";

fs::path testDir() {
  static const fs::path d = fs::path(::testing::TempDir()) / ("glint_scenario_key_" + std::to_string(getpid()));
  fs::create_directories(d / "keys");
  return d;
}

// formation-converge with two aircraft, 2 s and the given swarm_key line.
std::string writeScenario(const std::string& name, const std::string& key_line) {
  const fs::path path = testDir() / (name + ".yaml");
  std::ofstream(path) << "name: " << name << "\nnum_agents: 2\nduration_s: 2\nseed: 3\n" << key_line << "\n";
  return path.string();
}

struct Launch {
  int exit_code = -1;
  std::string output;
};

Launch launch(const std::string& scenario, const std::string& out) {
  Child child({glint::testing::binDir() + "/glint-launch", "--lcm-url", glint::testing::kTestLcmUrl, "--scenario",
               scenario, "--speed", "1", "--out", out},
              out + ".launch.log");
  Launch l;
  l.exit_code = child.waitExit(60000ms);
  l.output = child.output();
  return l;
}

using glint::testing::readJson;  // process_harness.hpp

// glint-eval of the run's log with a key: its exit code, *summary its summary.json.
int evalWithKey(const std::string& run_dir, const std::string& key, nlohmann::json* summary) {
  const std::string out = run_dir + "/eval-" + fs::path(key).stem().string();
  Child eval({glint::testing::binDir() + "/glint-eval", run_dir + "/swarm.lcmlog", "--out", out, "--no-plots",
              "--swarm-key", key},
             out + ".log");
  const int code = eval.waitExit(60000ms);
  *summary = readJson(out + "/summary.json");
  return code;
}

}  // namespace

// Checked before anything starts (no bus is needed): exit 2, the scenario and what is wrong.
TEST(ScenarioKey, MissingUnreadableOrShortKeyIsAClearError) {
  std::ofstream(testDir() / "keys" / "short.key") << "0123456789abcdef\n";
  std::ofstream(testDir() / "keys" / "locked.key") << kHexKey << "\n";
  fs::permissions(testDir() / "keys" / "locked.key", fs::perms::none);
  struct Case {
    std::string name, key_line, needle;
  };
  const std::vector<Case> cases{
      {"missing", "swarm_key: keys/none.key", "cannot read the swarm key file"},
      {"short", "swarm_key: keys/short.key", "holds 8 bytes"},
      {"folder", "swarm_key: keys", "swarm key"},
      {"not_a_path", "swarm_key: [1, 2]", "swarm_key: expected the path of a key file"},
  };
  for (const auto& c : cases) {
    const std::string scenario = writeScenario(c.name, c.key_line);
    const Launch l = launch(scenario, (testDir() / ("run-" + c.name)).string());
    EXPECT_EQ(l.exit_code, 2) << c.name << ": " << l.output;
    EXPECT_NE(l.output.find("swarm_key"), std::string::npos) << c.name << ": " << l.output;
    EXPECT_NE(l.output.find(c.needle), std::string::npos) << c.name << ": " << l.output;
    EXPECT_NE(l.output.find(c.name + ".yaml"), std::string::npos) << c.name << ": " << l.output;
    EXPECT_FALSE(fs::exists(testDir() / ("run-" + c.name) / "processes.json")) << c.name << ": something started";
  }
  // Unreadable: root reads any file, so this case only says something when not root.
  if (geteuid() != 0) {
    const Launch l = launch(writeScenario("locked", "swarm_key: keys/locked.key"), (testDir() / "run-locked").string());
    EXPECT_EQ(l.exit_code, 2) << l.output;
    EXPECT_NE(l.output.find("cannot read the swarm key file"), std::string::npos) << l.output;
  }
}

class ScenarioKeyRun : public InNamespace {};

TEST_F(ScenarioKeyRun, EveryChildSignsWithTheScenarioKey) {
  std::ofstream(testDir() / "keys" / "swarm.key") << kHexKey << "\n";
  std::string other = kHexKey;
  std::reverse(other.begin(), other.end());
  std::ofstream(testDir() / "keys" / "other.key") << other << "\n";
  const std::string run_dir = (testDir() / "run-signed").string();
  const Launch l = launch(writeScenario("signed", "swarm_key: keys/swarm.key"), run_dir);
  ASSERT_EQ(l.exit_code, 0) << l.output;
  const std::string key = fs::canonical(testDir() / "keys" / "swarm.key").string();

  // Every child was started with the key, as an absolute path.
  const auto processes = readJson(run_dir + "/processes.json");
  ASSERT_TRUE(processes.is_object());
  ASSERT_EQ(processes["argv"].size(), 7u);  // 2 × (agent, estimator, controller) + simulator
  for (const auto& [name, argv] : processes["argv"].items()) {
    const auto args = argv.get<std::vector<std::string>>();
    const auto at = std::find(args.begin(), args.end(), "--swarm-key");
    ASSERT_NE(at, args.end()) << name;
    ASSERT_NE(at + 1, args.end()) << name;
    EXPECT_EQ(fs::canonical(*(at + 1)).string(), key) << name;
  }
  // ... and signed with it: with the key every process's heartbeat counts, with another none.
  nlohmann::json signed_summary, other_summary;
  ASSERT_EQ(evalWithKey(run_dir, key, &signed_summary), 0);
  ASSERT_TRUE(signed_summary.is_object());
  EXPECT_EQ(signed_summary["heartbeats"].size(), 9u) << signed_summary["heartbeats"].dump();  // 7, the launcher, the recorder
  EXPECT_GT(signed_summary["messages"]["TRUTH"].get<int>(), 50);
  // Another key: no TRUTH verifies, so there is nothing to evaluate (exit 1).
  EXPECT_EQ(evalWithKey(run_dir, (testDir() / "keys" / "other.key").string(), &other_summary), 1);
}

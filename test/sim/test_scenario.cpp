// Scenario files and generated scenarios: they load, they are what the paper describes, and
// broken files fail with a message that names the file and the field.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "sim/scenario.hpp"

namespace glint::sim {
namespace {

const std::string kScenarioDir = std::string(GLINT_SOURCE_DIR) + "/config/scenarios/";

Eigen::Vector3d rotZ(double yaw, const Eigen::Vector3d& v) {
  return {std::cos(yaw) * v.x() - std::sin(yaw) * v.y(), std::sin(yaw) * v.x() + std::cos(yaw) * v.y(),
          v.z()};
}

// Expects parseScenario(text) to throw a ScenarioError whose message contains every needle.
void expectError(const std::string& text, std::initializer_list<const char*> needles) {
  try {
    parseScenario(text, "broken.yaml");
    ADD_FAILURE() << "no error for:\n" << text;
  } catch (const ScenarioError& e) {
    const std::string msg = e.what();
    for (const char* n : needles) EXPECT_NE(msg.find(n), std::string::npos) << "message: " << msg;
  }
}

TEST(SimScenario, FormationConvergeIsPaperExperimentOne) {
  const Scenario s = loadScenario(kScenarioDir + "formation-converge.yaml");
  EXPECT_EQ(s.name, "formation-converge");
  ASSERT_EQ(s.numAgents(), 5);
  EXPECT_EQ(s.leader_id, 0);
  EXPECT_TRUE(s.formation_offsets_m[0].isZero());
  // A square of side 2 m around the leader.
  for (int i = 1; i <= 4; ++i) {
    EXPECT_NEAR(s.formation_offsets_m[i].norm(), std::sqrt(2.0), 1e-12);
    const int next = i % 4 + 1;
    EXPECT_NEAR((s.formation_offsets_m[i] - s.formation_offsets_m[next]).norm(), 2.0, 1e-12);
  }
  // Each follower starts 1-2 m off its place, even after the best rotation of the formation
  // about the leader (the start is not just a rotated square).
  const Eigen::Vector3d leader = s.agents[0].position_m;
  double best_cost = 1e300;
  for (int k = 0; k < 3600; ++k) {
    const double yaw = k * M_PI / 1800.0;
    double cost = 0.0;
    for (int i = 1; i <= 4; ++i) {
      cost += (s.agents[i].position_m - leader - rotZ(yaw, s.formation_offsets_m[i])).squaredNorm();
    }
    best_cost = std::min(best_cost, cost);
  }
  EXPECT_GT(std::sqrt(best_cost / 4.0), 1.0);
  for (int i = 1; i <= 4; ++i) {
    const double off = (s.agents[i].position_m - leader - rotZ(s.formation_yaw_rad, s.formation_offsets_m[i])).norm();
    EXPECT_GE(off, 1.0) << "agent " << i;
    EXPECT_LE(off, 2.0) << "agent " << i;
    EXPECT_GT(s.agents[i].position_m.z(), 0.5);
  }
  EXPECT_DOUBLE_EQ(s.noise.range_sigma_m, 0.10);
  EXPECT_NEAR(s.noise.heading_drift_max_rad, 3.0 * M_PI / 180.0, 1e-12);
  EXPECT_DOUBLE_EQ(s.rates.ranging_hz, 250.0);
  EXPECT_DOUBLE_EQ(s.takeoff_height_m, 0.0);
}

TEST(SimScenario, FormationHoldTakesOffInFormation) {
  const Scenario s = loadScenario(kScenarioDir + "formation-hold.yaml");
  EXPECT_EQ(s.name, "formation-hold");
  ASSERT_EQ(s.numAgents(), 5);
  EXPECT_DOUBLE_EQ(s.takeoff_height_m, 1.0);
  EXPECT_GT(s.takeoff_duration_s, 0.0);
  for (int i = 0; i < 5; ++i) {
    EXPECT_DOUBLE_EQ(s.agents[i].position_m.z(), 0.0);
    const Eigen::Vector3d rel = s.agents[i].position_m - s.agents[0].position_m;
    EXPECT_LT((rel.head<2>() - rotZ(s.formation_yaw_rad, s.formation_offsets_m[i]).head<2>()).norm(), 1e-12);
  }
}

TEST(SimScenario, MissingFileFails) {
  try {
    loadScenario(kScenarioDir + "no-such-scenario.yaml");
    FAIL() << "no error";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("no-such-scenario.yaml: cannot open"), std::string::npos);
  }
}

TEST(SimScenario, MalformedYamlFailsClearly) {
  expectError("name: x\nagents: [ {id: 0, position_m: [0, 0\n", {"broken.yaml", "YAML syntax error"});
  expectError("", {"broken.yaml", "empty"});
  expectError("- just\n- a list\n", {"broken.yaml", "expected a mapping"});
}

TEST(SimScenario, BadFieldsFailWithTheirName) {
  const std::string head = "leader_id: 0\nformation: {offsets_m: [[0,0,0],[1,0,0]]}\n";
  expectError(head + "agents:\n  - {position_m: [0, 0, 1]}\n  - {position_m: [1, 0]}\n",
              {"broken.yaml:5", "agents[1].position_m", "3 numbers"});
  expectError(head + "agents:\n  - {position_m: [0, 0, 1]}\n  - {position_m: [1, zero, 1]}\n",
              {"agents[1].position_m[1]", "expected a number"});
  expectError(head + "agents: [{position_m: [0,0,1]}, {position_m: [1,0,1]}]\nnosie: {}\n",
              {"nosie", "unknown key"});
  expectError(head + "agents: [{position_m: [0,0,1]}, {position_m: [1,0,1]}]\nnoise: {range_sigma_m: -1}\n",
              {"noise.range_sigma_m", ">= 0"});
  expectError(head + "agents: [{position_m: [0,0,1]}]\n", {"formation.offsets_m", "one offset per agent"});
  expectError("leader_id: 7\nformation: {offsets_m: [[0,0,0],[1,0,0]]}\n"
              "agents: [{position_m: [0,0,1]}, {position_m: [1,0,1]}]\n",
              {"leader_id", "not an agent id"});
  expectError(head + "agents: [{id: 0, position_m: [0,0,1]}, {id: 5, position_m: [1,0,1]}]\n",
              {"agents", "ids must be 0..N-1"});
  expectError(head + "agents: [{position_m: [0,0,1], yaw_rad: 1, yaw_deg: 2}, {position_m: [1,0,1]}]\n",
              {"agents[0].yaw", "either _rad or _deg"});
  expectError("agents: [{position_m: [0,0,1]}]\n", {"formation", "missing"});
  expectError("duration_s: 10\n", {"agents", "num_agents"});
}

TEST(SimScenario, NumAgentsGeneratesFromLayout) {
  const Scenario s = parseScenario("name: gen\nnum_agents: 8\nseed: 3\nlayout: {spacing_m: 1.5}\n");
  EXPECT_EQ(s.numAgents(), 8);
  EXPECT_EQ(s.formation_offsets_m.size(), 8u);
  EXPECT_DOUBLE_EQ(s.layout.spacing_m, 1.5);
  EXPECT_NEAR(s.formation_offsets_m[1].norm(), 1.5 / std::sqrt(2.0), 1e-12);
}

TEST(SimScenario, GeneratedFiveIsTheSquare) {
  const Scenario s = makeScenario(5);
  ASSERT_EQ(s.numAgents(), 5);
  EXPECT_TRUE(s.formation_offsets_m[0].isZero());
  for (int i = 1; i <= 4; ++i) {
    EXPECT_NEAR(std::abs(s.formation_offsets_m[i].x()), 1.0, 1e-12);
    EXPECT_NEAR(std::abs(s.formation_offsets_m[i].y()), 1.0, 1e-12);
  }
}

TEST(SimScenario, GeneratedLargeSwarmsAreSane) {
  for (int n : {2, 10, 20}) {
    const Scenario s = makeScenario(n, Layout{}, 11);
    ASSERT_EQ(s.numAgents(), n);
    for (int i = 0; i < n; ++i) {
      EXPECT_EQ(s.agents[i].id, i);
      for (int j = i + 1; j < n; ++j) {
        EXPECT_GT((s.formation_offsets_m[i] - s.formation_offsets_m[j]).norm(), 1.0);
        EXPECT_GT((s.agents[i].position_m - s.agents[j].position_m).head<2>().norm(), 0.5)
            << n << " agents: " << i << " and " << j << " start too close";
      }
      if (i > 0) {
        const double off = (s.agents[i].position_m - s.formation_offsets_m[i]).head<2>().norm();
        EXPECT_GE(off, 1.0 - 1e-9);
        EXPECT_LE(off, 2.0 + 1e-9);
      }
    }
  }
  // Deterministic under the seed, different for another seed.
  const Scenario a = makeScenario(10, Layout{}, 5), b = makeScenario(10, Layout{}, 5),
                 c = makeScenario(10, Layout{}, 6);
  EXPECT_EQ(a.agents[3].position_m, b.agents[3].position_m);
  EXPECT_NE(a.agents[3].position_m, c.agents[3].position_m);
}

TEST(SimScenario, ResizeKeepsEverythingButTheAgents) {
  const Scenario base = loadScenario(kScenarioDir + "formation-converge.yaml");
  const Scenario same = resizeScenario(base, 5);
  EXPECT_EQ(same.agents[4].position_m, base.agents[4].position_m);
  const Scenario big = resizeScenario(base, 10);
  EXPECT_EQ(big.numAgents(), 10);
  EXPECT_EQ(big.name, base.name);
  EXPECT_EQ(big.seed, base.seed);
  EXPECT_DOUBLE_EQ(big.noise.range_outlier_prob, base.noise.range_outlier_prob);
  EXPECT_DOUBLE_EQ(big.duration_s, base.duration_s);
  const Scenario hold = resizeScenario(loadScenario(kScenarioDir + "formation-hold.yaml"), 10);
  EXPECT_DOUBLE_EQ(hold.takeoff_height_m, 1.0);
  for (const auto& a : hold.agents) EXPECT_DOUBLE_EQ(a.position_m.z(), 0.0);
}

// swarm_key names the run's key file relative to the scenario file; a key that is not a path fails.
TEST(SimScenario, SwarmKeyIsRelativeToTheScenarioFile) {
  const std::string dir = ::testing::TempDir() + "/glint_scenario_key_" + std::to_string(::getpid());
  std::filesystem::create_directories(dir + "/keys");
  std::ifstream base(kScenarioDir + "formation-converge.yaml");
  std::stringstream text;
  text << base.rdbuf() << "\nswarm_key: keys/swarm.key\n";
  std::ofstream(dir + "/keyed.yaml") << text.str();
  const Scenario s = loadScenario(dir + "/keyed.yaml");
  EXPECT_EQ(s.swarm_key_path, std::filesystem::path(dir + "/keys/swarm.key").lexically_normal().string());
  EXPECT_EQ(loadScenario(kScenarioDir + "formation-converge.yaml").swarm_key_path, "");
  EXPECT_EQ(parseScenario("num_agents: 3\nswarm_key: /etc/glint/swarm.key\n").swarm_key_path, "/etc/glint/swarm.key");
  expectError("num_agents: 3\nswarm_key: [a, b]\n", {"broken.yaml", "swarm_key", "path of a key file"});
  expectError("num_agents: 3\nswarm_key: \"\"\n", {"swarm_key", "path of a key file"});
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace glint::sim

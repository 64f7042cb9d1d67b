// runSwarmKeyPath (swarm/swarm_key.hpp): which key a launched run signs with. The command line's
// key wins and is passed on as an absolute path; a scenario's key is checked before anything
// starts, and a missing, empty, short, odd-length, weak or oversized key file is one error naming
// the scenario and the field; no key at all is an unsigned run ("").
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "swarm/swarm_key.hpp"

namespace fs = std::filesystem;
using glint::swarm::runSwarmKeyPath;
using glint::swarm::SwarmConfig;

namespace {

const std::string kHexKey = "3f9a0c6b21d84e57a2c1f06e9b3d7a48c5e12f0b6d9a3c7e81f4b2a05d6c9e37";

fs::path testDir() {
  static const fs::path d = fs::path(::testing::TempDir()) / ("glint_swarm_key_" + std::to_string(getpid()));
  fs::create_directories(d);
  return d;
}

std::string writeFile(const std::string& name, const std::string& bytes) {
  const fs::path path = testDir() / name;
  std::ofstream(path, std::ios::binary) << bytes;
  return path.string();
}

SwarmConfig configWithKey(const std::string& key_path) {
  SwarmConfig c;
  c.scenario_path = "/scenarios/keyed.yaml";
  c.scenario.swarm_key_path = key_path;
  return c;
}

// The message of the error runSwarmKeyPath throws ("" when it does not throw).
std::string errorOf(const std::string& command_line_key, const SwarmConfig& config) {
  try {
    (void)runSwarmKeyPath(command_line_key, config);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(SwarmKeyPath, NoKeyAnywhereIsAnUnsignedRun) {
  EXPECT_EQ(runSwarmKeyPath("", SwarmConfig{}), "");
}

TEST(SwarmKeyPath, ScenarioKeyIsCheckedAndMadeAbsolute) {
  const std::string key = writeFile("good.key", kHexKey + "\n");
  EXPECT_EQ(runSwarmKeyPath("", configWithKey(key)), fs::absolute(key).string());
  // A relative path (as a scenario file would hold one before loadScenario) comes back absolute,
  // from the working directory.
  const fs::path cwd = fs::current_path();
  fs::current_path(testDir());
  const std::string got = runSwarmKeyPath("", configWithKey("good.key"));
  fs::current_path(cwd);
  EXPECT_EQ(got, (testDir() / "good.key").string());
  EXPECT_TRUE(fs::path(got).is_absolute());
}

TEST(SwarmKeyPath, CommandLineKeyWinsOverTheScenarioAndIsNotReadHere) {
  // The scenario's key is broken, but the command line names another: the scenario's is never
  // looked at (the children check the one they are handed).
  const SwarmConfig broken = configWithKey((testDir() / "missing.key").string());
  const std::string cli = writeFile("cli.key", kHexKey);
  EXPECT_EQ(runSwarmKeyPath(cli, broken), fs::absolute(cli).string());
  const fs::path cwd = fs::current_path();
  fs::current_path(testDir());
  const std::string got = runSwarmKeyPath("cli.key", broken);
  fs::current_path(cwd);
  EXPECT_EQ(got, (testDir() / "cli.key").string());
}

TEST(SwarmKeyPath, HostileScenarioKeysAreOneClearErrorNamingTheScenario) {
  struct Case {
    const char* name;
    std::string bytes;
    const char* says;  // part of the reason
  };
  const Case cases[] = {
      {"empty.key", "", "holds 0 bytes"},
      {"short.key", kHexKey.substr(0, 40), "holds 20 bytes"},   // 20 bytes of hex
      {"odd.key", kHexKey.substr(0, 63), "odd number of hex digits"},
      {"weak.key", std::string(64, 'a'), "weak"},               // 32 bytes of 0xaa
      {"phrase.key", "passwordpasswordpasswordpassword!", "weak"},  // 33 raw bytes, 8 distinct values
      {"huge.key", std::string(1 << 20, 'x'), "not a key file"},
  };
  for (const Case& c : cases) {
    const std::string path = writeFile(c.name, c.bytes);
    const std::string why = errorOf("", configWithKey(path));
    ASSERT_FALSE(why.empty()) << c.name << " was accepted";
    EXPECT_EQ(why.rfind("/scenarios/keyed.yaml: swarm_key: ", 0), 0u) << why;
    EXPECT_NE(why.find(path), std::string::npos) << why;
    EXPECT_NE(why.find(c.says), std::string::npos) << c.name << ": " << why.substr(0, 300);
  }
  const std::string missing = (testDir() / "nowhere" / "swarm.key").string();
  const std::string why = errorOf("", configWithKey(missing));
  EXPECT_EQ(why, "/scenarios/keyed.yaml: swarm_key: cannot read the swarm key file " + missing);
  // A directory where the file should be.
  const std::string dir_why = errorOf("", configWithKey(testDir().string()));
  EXPECT_EQ(dir_why.rfind("/scenarios/keyed.yaml: swarm_key: ", 0), 0u) << dir_why;
}

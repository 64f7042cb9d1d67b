// A run's buses.json read back (runtime/buses_file.cpp) and applied by --buses-file (runtime/process.cpp
// busUrls): the file glint-launch writes gives a hand-started process the launched swarm's buses,
// explicit options win, and hostile files are refused with the file and the fault named.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "runtime/buses_file.hpp"
#include "runtime/lcm_url.hpp"
#include "runtime/process.hpp"

namespace fs = std::filesystem;
using namespace glint::runtime;

namespace {

const std::string kSwarm = "udpm://239.255.76.67:7667?ttl=0";

class BusesFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("glint-buses-" + std::to_string(::getpid()) + "-" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& text) {
    const auto p = dir_ / "buses.json";
    std::ofstream(p, std::ios::binary) << text;
    return p.string();
  }
  // What glint-launch writes for aircraft 0..2 on kSwarm (swarm/launch_main.cpp SwarmBuses::write).
  std::string launched() {
    std::string onboard, link;
    for (int id = 0; id < 3; ++id) {
      const std::string sep = id ? ", " : "";
      onboard += sep + "\"" + std::to_string(id) + "\": \"" + onboardBusUrl(kSwarm, id) + "\"";
      link += sep + "\"" + std::to_string(id) + "\": \"" + linkBusUrl(kSwarm, id) + "\"";
    }
    return "{\"mode\": \"split\", \"swarm\": \"" + kSwarm + "\", \"sim\": \"" + simBusUrl(kSwarm) +
           "\", \"telemetry\": \"" + telemetryBusUrl(kSwarm) + "\", \"command\": \"" + commandBusUrl(kSwarm) +
           "\", \"onboard\": {" + onboard + "}, \"link\": {" + link +
           "}, \"placement\": \"CMD_VEL=link,ODOM=link,UWB_RANGE=link\", \"table\": {\"STATUS\": \"telemetry\"}}";
  }
  fs::path dir_;
};

TEST_F(BusesFileTest, ALaunchedRunsFileGivesEveryBus) {
  const BusesFile f = readBusesFile(write(launched()), kMaxAgentId);
  EXPECT_EQ(f.swarm, kSwarm);
  EXPECT_EQ(f.sim, simBusUrl(kSwarm));
  EXPECT_EQ(f.telemetry, telemetryBusUrl(kSwarm));
  EXPECT_EQ(f.command, commandBusUrl(kSwarm));
  EXPECT_EQ(f.placement, "CMD_VEL=link,ODOM=link,UWB_RANGE=link");
  ASSERT_EQ(f.onboard.size(), 3u);
  ASSERT_EQ(f.link.size(), 3u);
  EXPECT_EQ(f.onboard.at(2), onboardBusUrl(kSwarm, 2));
  EXPECT_EQ(f.link.at(1), linkBusUrl(kSwarm, 1));
  // A one-bus run's file names the swarm bus only.
  const BusesFile one = readBusesFile(write("{\"mode\": \"one\", \"swarm\": \"" + kSwarm + "\"}"), kMaxAgentId);
  EXPECT_EQ(one.swarm, kSwarm);
  EXPECT_TRUE(one.telemetry.empty() && one.onboard.empty() && one.placement.empty());
}

TEST_F(BusesFileTest, AnAircraftTakesItsOwnBusesAGroundToolEveryOne) {
  ProcessOptions aircraft;
  aircraft.id = 1;
  aircraft.buses_path = write(launched());
  const BusUrls a = busUrls(aircraft);
  EXPECT_EQ(a.swarm, kSwarm);
  EXPECT_EQ(a.telemetry, telemetryBusUrl(kSwarm));
  EXPECT_EQ(a.command, commandBusUrl(kSwarm));
  EXPECT_EQ(a.sim, simBusUrl(kSwarm));
  EXPECT_EQ(a.onboard, std::vector<std::string>{onboardBusUrl(kSwarm, 1)});
  ASSERT_EQ(a.links.size(), 1u);
  EXPECT_EQ(a.links.at(1), linkBusUrl(kSwarm, 1));
  EXPECT_EQ(a.placement.overrides(), "CMD_VEL=link,ODOM=link,UWB_RANGE=link");

  ProcessOptions ground;  // id -1: a ground tool or the simulator
  ground.buses_path = aircraft.buses_path;
  const BusUrls g = busUrls(ground);
  EXPECT_EQ(g.onboard.size(), 3u);
  EXPECT_EQ(g.links.size(), 3u);

  // What the command line names wins over the file.
  ProcessOptions named = aircraft;
  named.telemetry_url = "udpm://239.255.76.67:9000?ttl=0";
  named.onboard_urls = {"udpm://239.255.76.67:9001?ttl=0"};
  const BusUrls n = busUrls(named);
  EXPECT_EQ(n.telemetry, named.telemetry_url);
  EXPECT_EQ(n.onboard, named.onboard_urls);
  EXPECT_EQ(n.command, commandBusUrl(kSwarm));
}

TEST_F(BusesFileTest, HostileFilesAreRefusedWithTheFaultNamed) {
  const auto refused = [&](const std::string& text, const std::string& fault) {
    const std::string path = write(text);
    try {
      readBusesFile(path, kMaxAgentId);
      ADD_FAILURE() << "accepted: " << text.substr(0, 80);
    } catch (const std::runtime_error& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(path), std::string::npos) << what;
      EXPECT_NE(what.find(fault), std::string::npos) << what;
    }
  };
  refused("", "not a JSON object");
  refused("[1, 2]", "not a JSON object");
  refused("{\"swarm\": ", "not JSON");
  refused("{\"sim\": \"" + kSwarm + "\"}", "no swarm bus");
  refused("{\"swarm\": \"memq://\"}", "swarm");
  refused("{\"swarm\": \"udpm://239.255.76.67:70000\"}", "swarm");
  refused("{\"swarm\": \"udpm://239.255.76.67:7667?ttl=300\"}", "swarm");
  refused("{\"swarm\": {\"a\": 1}}", "swarm is not a URL");
  refused("{\"swarm\": \"" + kSwarm + "\", \"telemetry\": [1]}", "telemetry is not a URL");
  refused("{\"swarm\": \"" + kSwarm + "\", \"onboard\": [\"" + kSwarm + "\"]}", "onboard is not an object");
  refused("{\"swarm\": \"" + kSwarm + "\", \"onboard\": {\"-1\": \"" + kSwarm + "\"}}", "'-1' is not an aircraft id");
  refused("{\"swarm\": \"" + kSwarm + "\", \"link\": {\"1024\": \"" + kSwarm + "\"}}", "'1024' is not an aircraft id");
  refused("{\"swarm\": \"" + kSwarm + "\", \"link\": {\"99999999999\": \"" + kSwarm + "\"}}", "is not an aircraft id");
  refused("{\"swarm\": \"" + kSwarm + "\", \"link\": {\"2\": \"file:///etc/passwd\"}}", "link.2");
  refused("{\"swarm\": \"" + kSwarm + "\", \"placement\": {\"ODOM\": 1}}", "placement is not text");
  refused(std::string(static_cast<std::size_t>(kMaxBusesFileBytes) + 1, ' '), "more than a buses file's");
  EXPECT_THROW(readBusesFile((dir_ / "absent.json").string(), kMaxAgentId), std::runtime_error);
  // A placement the table refuses is refused where every placement is: in busUrls.
  ProcessOptions o;
  o.buses_path = write("{\"swarm\": \"" + kSwarm + "\", \"placement\": \"ODOM=nowhere\"}");
  EXPECT_THROW(busUrls(o), std::invalid_argument);
}

}  // namespace

// Every process and tool refuses a bad command line with exit code 2 and a line naming the option
// and what it accepts — before it starts anything: negative counts, NaN, inf, 1e308, zero speeds,
// gains of the wrong sign, a swarm too large, a run folder under a file. Inside a private network
// namespace, so that a regression that starts a process anyway reaches nothing.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "process_harness.hpp"

namespace fs = std::filesystem;
using glint::testing::InNamespace;

namespace {

struct ToolResult {
  int status;
  std::string err;
};

ToolResult run(const std::string& args) {
  const std::string err_path =
      (fs::temp_directory_path() / ("glint_options_" + std::to_string(::getpid()) + ".err")).string();
  const std::string cmd = "timeout 20 " + glint::testing::binDir() + "/" + args + " --lcm-url " +
                          "'" + glint::testing::kTestLcmUrl + "' < /dev/null > /dev/null 2> " + err_path;
  const int rc = std::system(cmd.c_str());
  std::ifstream in(err_path);
  std::stringstream ss;
  ss << in.rdbuf();
  fs::remove(err_path);
  return {WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, ss.str()};
}

}  // namespace

class BadOption : public InNamespace, public ::testing::WithParamInterface<std::pair<std::string, std::string>> {};

TEST_P(BadOption, IsRefusedWithExitCode2AndAReason) {
  const auto& [args, expected] = GetParam();
  const ToolResult r = run(args);
  EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
  EXPECT_NE(r.err.find(expected), std::string::npos) << args << ": expected '" << expected << "' in\n" << r.err;
}

INSTANTIATE_TEST_SUITE_P(
    EveryProcess, BadOption,
    ::testing::Values(
        std::pair<std::string, std::string>{"glint-launch --agents -1", "--agents: -1 is not in [1, 64]"},
        std::pair<std::string, std::string>{"glint-launch --agents 65", "--agents: 65 is not in [1, 64]"},
        std::pair<std::string, std::string>{"glint-launch --duration -5", "--duration: -5 is not in (0, 86400]"},
        std::pair<std::string, std::string>{"glint-launch --tau nan", "--tau: nan is not a finite number"},
        std::pair<std::string, std::string>{"glint-launch --speed 0", "--speed: 0 is not in [0.01, 100]"},
        std::pair<std::string, std::string>{"glint-launch --seed -3", "--seed"},
        std::pair<std::string, std::string>{"glint-launch --aircraft 0,0", "--aircraft: 0 is listed twice"},
        std::pair<std::string, std::string>{"glint-launch --aircraft 5", "--aircraft: 5 is not an aircraft of this scenario (0..4)"},
        std::pair<std::string, std::string>{"glint-launch --aircraft=-1", "--aircraft: '-1' is not an aircraft id"},
        std::pair<std::string, std::string>{"glint-launch --aircraft 0,,1", "--aircraft: '' is not an aircraft id"},
        std::pair<std::string, std::string>{"glint-launch --ttl 2", "--ttl: 2 is not in [0, 1]"},
        // Unsigned on a LAN only when asked for (every process: UnsignedOnALanNeedsInsecure).
        std::pair<std::string, std::string>{"glint-launch --ttl 1", "unsigned messages on a LAN"},
        std::pair<std::string, std::string>{"glint-launch --ttl 1 --aircraft 1,x", "--aircraft: 'x' is not an aircraft id"},
        std::pair<std::string, std::string>{"glint-launch --no-sim --wait-sim 0", "--wait-sim: 0 is not in (0, 86400]"},
        std::pair<std::string, std::string>{"glint-launch --no-sim --sim-silence nan", "--sim-silence: nan is not a finite"},
        std::pair<std::string, std::string>{"glint-launch --autopilot-address 300.1.1.1",
                                            "--autopilot-address: Each IP number must be between 0 and 255"},
        std::pair<std::string, std::string>{"glint-launch --scenario formation-converge --autopilot-address 10.0.0.1",
                                            "--autopilot-address: scenario formation-converge has no autopilot section"},
        std::pair<std::string, std::string>{"glint-controller --id 1 --k-xy -5", "--k-xy: -5 is not in [0, 20]"},
        std::pair<std::string, std::string>{"glint-controller --id 1 --v-max 1e308", "--v-max: 1e308 is not in (0, 20]"},
        std::pair<std::string, std::string>{"glint-controller --id 1 --timeout inf", "--timeout: inf is not a finite"},
        std::pair<std::string, std::string>{"glint-controller --id -1", "--id: -1 is not in [0, 1023]"},
        std::pair<std::string, std::string>{"glint-estimator --id 0 --tau nan", "--tau: nan is not a finite number"},
        std::pair<std::string, std::string>{"glint-estimator --id 0 --stale-after -1", "--stale-after: -1 is not in"},
        std::pair<std::string, std::string>{"glint-estimator --id 0 --camera-pitch 7", "--camera-pitch: 7 is not in"},
        std::pair<std::string, std::string>{"glint-estimator --id 0 --marker-spacing inf", "--marker-spacing"},
        std::pair<std::string, std::string>{"glint-agent --id 0 --rate nan", "--rate: nan is not a finite number"},
        std::pair<std::string, std::string>{"glint-agent --id 0 --camera --frame-rate 0", "--frame-rate: 0 is not in"},
        std::pair<std::string, std::string>{"glint-agent --id 0 --camera --threshold 255", "--threshold: 255 is not in"},
        std::pair<std::string, std::string>{"glint-sim-agent --id 0 --rate 1e308", "--rate: 1e308 is not in"},
        std::pair<std::string, std::string>{"glint-sim --speed 0", "--speed: 0 is not in [0.01, 100]"},
        std::pair<std::string, std::string>{"glint-sim --agents 1000", "--agents: 1000 is not in [1, 64]"},
        std::pair<std::string, std::string>{"glint-sim --step-ms nan", "--step-ms: nan is not a finite number"},
        std::pair<std::string, std::string>{"glint-sim --duration -1", "--duration: -1 is not in"},
        std::pair<std::string, std::string>{"glint-sim --autopilot-address localhost", "--autopilot-address: Invalid IPV4"},
        std::pair<std::string, std::string>{"glint-sim --scenario formation-converge --autopilot-address 10.0.0.1",
                                            "--autopilot-address: scenario formation-converge has no autopilot section"},
        std::pair<std::string, std::string>{"glint-status --duration nan", "--duration: nan is not a finite number"},
        std::pair<std::string, std::string>{"glint-replay /dev/null --out /tmp/x.lcmlog --tau -1", "--tau: -1 is not in"},
        std::pair<std::string, std::string>{"glint-replay /dev/null --out /tmp/x.lcmlog --anchor-after nan",
                                            "--anchor-after: nan is not a finite number"}),
    [](const ::testing::TestParamInfo<std::pair<std::string, std::string>>& info) {
      return "case" + std::to_string(info.index);
    });

TEST_F(InNamespace, LaunchReportsARunFolderUnderAFile) {
  const fs::path file = fs::temp_directory_path() / ("glint_options_file_" + std::to_string(::getpid()));
  std::ofstream(file) << "not a folder\n";
  const ToolResult r = run("glint-launch --scenario formation-converge --out " + (file / "run").string());
  fs::remove(file);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("glint-launch: error: cannot create the run folder"), std::string::npos) << r.err;
}

// Every process refuses to run unsigned on a LAN (udpm ttl >= 1) unless told --insecure; with a
// key or --insecure it starts.
TEST_F(InNamespace, UnsignedOnALanNeedsInsecure) {
  const std::string lan = "'udpm://239.255.76.67:7667?ttl=1&recv_buf_size=4194304'";
  const std::string err = ::testing::TempDir() + "/glint_insecure_" + std::to_string(::getpid()) + ".err";
  for (const char* process : {"glint-agent --id 0", "glint-estimator --id 0", "glint-controller --id 0", "glint-sim"}) {
    const std::string base = glint::testing::binDir() + "/" + process + " --lcm-url " + lan;
    const int refused = std::system((base + " < /dev/null > /dev/null 2> " + err).c_str());
    EXPECT_TRUE(WIFEXITED(refused) && WEXITSTATUS(refused) == 2) << process;
    std::ifstream in(err);
    std::stringstream text;
    text << in.rdbuf();
    EXPECT_NE(text.str().find("unsigned messages on a LAN"), std::string::npos) << process << ": " << text.str();
    // --insecure: it runs (and stops on SIGTERM from timeout: exit 124).
    const int ran = std::system(("timeout -s TERM 1 " + base + " --insecure > /dev/null 2>&1").c_str());
    EXPECT_TRUE(WIFEXITED(ran) && WEXITSTATUS(ran) == 124) << process << " with --insecure";
  }
  std::remove(err.c_str());
}

// Identities on the command line: a LAN with them needs no --insecure; a key that is not the
// process's own, half of the pair, an unknown identity, a world-readable key or --swarm-key
// beside them is refused at start with one line naming the problem.
TEST_F(InNamespace, IdentitiesAreCheckedAtStart) {
  const std::string dir = ::testing::TempDir() + "/glint_identities_" + std::to_string(::getpid());
  std::filesystem::remove_all(dir);
  ASSERT_EQ(std::system((glint::testing::binDir() + "/glint-keys make --aircraft 2 --out " + dir + " > /dev/null").c_str()), 0);
  const std::string lan = "'udpm://239.255.76.67:7667?ttl=1&recv_buf_size=4194304'";
  const std::string controller = glint::testing::binDir() + "/glint-controller --id 1 --lcm-url " + lan;
  const std::string err = dir + ".err";
  auto run = [&](const std::string& args, int* code) {
    const int status = std::system(("timeout -s TERM 1 " + controller + " " + args + " < /dev/null > /dev/null 2> " + err).c_str());
    *code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    std::ifstream in(err);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
  };
  int code = 0;
  run("--identities " + dir, &code);
  EXPECT_EQ(code, 124);  // ran until stopped: signed with its own key, on a LAN
  const std::string keys = dir + "/keys/";
  const std::vector<std::pair<std::string, std::string>> refused{
      {"--identities " + dir + " --identity-key " + keys + "glint-controller-0.key", "is not glint-controller/1's"},
      {"--identity-key " + keys + "glint-controller-1.key", "need both the key and the permissions"},
      {"--identities " + dir + " --swarm-key " + keys + "glint-controller-1.key", "excludes"},
      {"--identities /nonexistent", "cannot read"},
  };
  for (const auto& [args, why] : refused) {
    const std::string text = run(args, &code);
    EXPECT_EQ(code, 2) << args << ": " << text;
    EXPECT_NE(text.find(why), std::string::npos) << args << ": " << text;
  }
  // An identity the permissions do not know: controller 1 against a one-aircraft swarm's.
  const std::string one = dir + "-one";
  std::filesystem::remove_all(one);
  ASSERT_EQ(std::system((glint::testing::binDir() + "/glint-keys make --aircraft 1 --out " + one + " > /dev/null").c_str()), 0);
  std::string text = run("--identity-key " + keys + "glint-controller-1.key --permissions " + one + "/permissions.yaml", &code);
  EXPECT_EQ(code, 2) << text;
  EXPECT_NE(text.find("has no identity glint-controller/1"), std::string::npos) << text;
  std::filesystem::remove_all(one);
  ::chmod((keys + "glint-controller-1.key").c_str(), 0644);
  text = run("--identities " + dir, &code);
  EXPECT_EQ(code, 2) << text;
  EXPECT_NE(text.find("chmod 600"), std::string::npos) << text;
  std::filesystem::remove_all(dir);
  std::remove(err.c_str());
}

// glint-keys: make (keys 0600 in a 0700 folder, never overwritten), add, and check finding a key
// that is not its identity's.
TEST(GlintKeys, MakesAddsAndChecks) {
  const std::string dir = ::testing::TempDir() + "/glint_keys_" + std::to_string(::getpid());
  std::filesystem::remove_all(dir);
  const std::string keys_tool = glint::testing::binDir() + "/glint-keys";
  auto run = [&](const std::string& args, std::string* out) {
    const std::string path = dir + ".out";
    const int status = std::system((keys_tool + " " + args + " > " + path + " 2>&1").c_str());
    std::ifstream in(path);
    std::stringstream text;
    text << in.rdbuf();
    *out = text.str();
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  };
  std::string out;
  ASSERT_EQ(run("make --aircraft 2 --out " + dir, &out), 0) << out;
  EXPECT_NE(out.find("17 identities for 2 aircraft"), std::string::npos) << out;  // 5 swarm-wide + 6 per aircraft
  struct stat st {};
  ASSERT_EQ(::stat((dir + "/keys").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0700u);
  ASSERT_EQ(::stat((dir + "/keys/glint-estimator-1.key").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  EXPECT_EQ(run("make --aircraft 2 --out " + dir, &out), 2) << out;  // never over existing keys
  EXPECT_NE(out.find("never overwritten"), std::string::npos) << out;
  ASSERT_EQ(run("add " + dir + " --name ground-station --publish FORMATION --publish 'STATUS_GROUND_.*'", &out), 0) << out;
  ASSERT_EQ(run("check " + dir, &out), 0) << out;
  EXPECT_NE(out.find("18 identities, 0 without a key here, 0 wrong"), std::string::npos) << out;
  EXPECT_NE(out.find("ground-station"), std::string::npos) << out;
  EXPECT_EQ(run("add " + dir + " --name x --publish '('", &out), 2) << out;  // not a regex: no key left behind
  EXPECT_FALSE(std::filesystem::exists(dir + "/keys/x.key"));
  // One key swapped for another's: check names it.
  std::filesystem::copy_file(dir + "/keys/glint-agent-0.key", dir + "/keys/glint-agent-1.key",
                             std::filesystem::copy_options::overwrite_existing);
  EXPECT_EQ(run("check " + dir, &out), 1) << out;
  EXPECT_NE(out.find("KEY MISMATCH"), std::string::npos) << out;
  std::filesystem::remove_all(dir);
}

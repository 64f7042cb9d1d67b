// End to end: a synthetic LCM log (TRUTH, REL_POSE_*, FORMATION, some garbage) with known
// errors, evaluated by the glint-eval binary; summary.json and the CSV files checked.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>
#include <nlohmann/json.hpp>

#include <glint/formation_t.hpp>
#include <glint/relative_poses_t.hpp>
#include <glint/truth_t.hpp>

#include "eval_fixture.hpp"
#include "swarm/eval.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr double kPi = 3.14159265358979323846;
using glint::eval::testing::kT0;  // t_s counts from the first TRUTH
using glint::eval::testing::writeEvent;
using glint::eval::testing::writeMsg;

// The synthetic world: three agents flying together at a constant velocity, in a shape turned
// 0.5 rad in W, agent 2 0.2 m too high; odometry frames drifting at 0.01 rad/s, agent 2's across ±pi.
struct World {
  static constexpr int kAgents = 3;
  Eigen::Vector3d offset(int id) const {  // frame F
    return id == 0 ? Eigen::Vector3d(0, 0, 0) : id == 1 ? Eigen::Vector3d(1, 0, 0) : Eigen::Vector3d(0, 1, 0);
  }
  Eigen::Vector3d position(int id, double t_s) const {  // frame W
    const Eigen::Vector3d leader(1.0 + 0.1 * t_s, -2.0 + 0.05 * t_s, 1.0);
    Eigen::Vector3d p = leader + glint::eval::rotZ(0.5, offset(id));
    if (id == 2) p.z() += 0.2;
    return p;
  }
  double frameYaw(int id, double t_s) const {  // heading of L_id in W, unwrapped
    const double base[kAgents] = {0.5, -1.0, 3.1};
    return base[id] + 0.01 * t_s;
  }
};

// big_offset_until_s: estimates are (3, 4, 0) m off in L_i before it, (0.3, 0.4, 0) m after.
// The heading is 5° off throughout.
void writeLog(const fs::path& path, double big_offset_until_s, double small_offset_scale = 1.0) {
  lcm::LogFile log(path.string(), "w");
  ASSERT_TRUE(log.good());
  const World w;

  glint::formation_t formation{};
  formation.utime = kT0;
  formation.sender_id = -1;
  formation.leader_id = 0;
  formation.num_agents = World::kAgents;
  for (int id = 0; id < World::kAgents; ++id) {
    formation.agent_id.push_back(id);
    const Eigen::Vector3d f = w.offset(id);
    formation.offset_m.push_back({f.x(), f.y(), f.z()});
  }
  writeMsg(log, "FORMATION", formation);

  // 20 s: TRUTH at 50 Hz; REL_POSE_<i> at 10 Hz, 5 ms after a TRUTH sample (interpolation).
  for (int m = 0; m <= 1000; ++m) {
    const int64_t utime = kT0 + 20000LL * m;
    const double t_s = 0.02 * m;
    glint::truth_t truth{};
    truth.utime = utime;
    truth.sender_id = -1;
    truth.num_agents = World::kAgents;
    for (int id = 0; id < World::kAgents; ++id) {
      const Eigen::Vector3d p = w.position(id, t_s);
      truth.agent_id.push_back(id);
      truth.position_m.push_back({p.x(), p.y(), p.z()});
      truth.vel_mps.push_back({0.1, 0.05, 0.0});
      truth.yaw_rad.push_back(glint::eval::wrapAngle(w.frameYaw(id, t_s) + 0.3));
      truth.frame_yaw_rad.push_back(glint::eval::wrapAngle(w.frameYaw(id, t_s)));  // crosses ±pi
    }
    writeMsg(log, "TRUTH", truth);

    if (m % 5 == 0 && m < 1000) {
      const int64_t est_utime = utime + 5000;
      const double te_s = t_s + 0.005;
      const Eigen::Vector3d offset_m = te_s < big_offset_until_s ? Eigen::Vector3d(3, 4, 0)
                                                                  : Eigen::Vector3d(0.3, 0.4, 0) * small_offset_scale;
      for (int i = 0; i < World::kAgents; ++i) {
        glint::relative_poses_t msg{};
        msg.utime = est_utime;
        msg.sender_id = i;
        for (int j = 0; j < World::kAgents; ++j) {
          if (j == i) continue;
          glint::relative_pose_t pose{};
          pose.utime = est_utime;
          pose.sender_id = i;
          pose.target_id = j;
          pose.source = glint::relative_pose_t::SOURCE_UWB;
          pose.valid = true;
          const Eigen::Vector3d d_local =
              glint::eval::rotZ(-w.frameYaw(i, te_s), w.position(j, te_s) - w.position(i, te_s)) + offset_m;
          for (int a = 0; a < 3; ++a) pose.position_m[a] = d_local[a];
          double yaw = std::fmod(w.frameYaw(j, te_s) - w.frameYaw(i, te_s) + 5.0 * kPi / 180.0, 2 * kPi);
          if (yaw < 0) yaw += 2 * kPi;
          pose.yaw_rad = yaw;
          msg.poses.push_back(pose);
        }
        // An invalid and a stale pose: not evaluated.
        glint::relative_pose_t invalid{};
        invalid.utime = est_utime;
        invalid.sender_id = i;
        invalid.target_id = 7;
        invalid.source = glint::relative_pose_t::SOURCE_UWB;
        invalid.valid = false;
        msg.poses.push_back(invalid);
        glint::relative_pose_t stale = msg.poses.front();
        stale.stale = true;
        for (double& v : stale.position_m) v += 100.0;
        msg.poses.push_back(stale);
        msg.num_poses = static_cast<int32_t>(msg.poses.size());
        writeMsg(log, "REL_POSE_" + std::to_string(i), msg);
      }
    }
  }
  // Garbage (glint-eval says so with exit 3 unless --tolerate-corrupt): a short foreign message on TRUTH, a truncated REL_POSE_1, an unknown channel.
  writeEvent(log, "TRUTH", kT0 + 5000000, {1, 2, 3, 4, 5, 6, 7});
  glint::relative_poses_t one{};
  one.utime = kT0;
  one.num_poses = 0;
  std::vector<uint8_t> bytes(static_cast<std::size_t>(one.getEncodedSize()));
  one.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  bytes.resize(bytes.size() - 3);
  writeEvent(log, "REL_POSE_1", kT0 + 6000000, bytes);
  writeEvent(log, "SOMETHING_ELSE", kT0 + 7000000, {0, 0, 0});
}

fs::path tempRoot() { return fs::temp_directory_path() / ("glint_eval_test_" + std::to_string(getpid())); }

// Removes this process's output folder at the end unless GLINT_KEEP_TEST_OUTPUT is set.
class TempCleanup : public ::testing::Environment {
 public:
  void TearDown() override {
    if (std::getenv("GLINT_KEEP_TEST_OUTPUT") == nullptr) {
      std::error_code ec;
      fs::remove_all(tempRoot(), ec);
    }
  }
};
[[maybe_unused]] ::testing::Environment* const kTempCleanup = ::testing::AddGlobalTestEnvironment(new TempCleanup);

fs::path tempDir(const std::string& name) {
  const fs::path dir = tempRoot() / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

int runEval(const std::string& args) {
  const std::string cmd = std::string(GLINT_BIN_DIR) + "/glint-eval " + args + " > /dev/null";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

json readJson(const fs::path& path) {
  std::ifstream in(path);
  return json::parse(in);
}

int countLines(const fs::path& path) {
  std::ifstream in(path);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) ++n;
  return n;
}

bool havePlotPython() {
  for (const char* py : {"python3", "/usr/bin/python3"}) {
    const std::string cmd = std::string(py) + " -c 'import matplotlib, numpy' > /dev/null 2>&1";
    if (std::system(cmd.c_str()) == 0) return true;
  }
  return false;
}

}  // namespace

TEST(EvalTool, KnownErrorsEndToEnd) {
  const fs::path dir = tempDir("known");
  writeLog(dir / "run.lcmlog", /*big_offset_until_s=*/5.0);
  {
    std::ofstream p(dir / "processes.json");
    p << R"({"started": 10, "crashed": 1, "names": ["glint-sim", "glint-agent 0"]})";
  }
  const fs::path out = dir / "out";
  ASSERT_EQ(runEval((dir / "run.lcmlog").string() + " --out " + out.string() + " --processes " +
                    (dir / "processes.json").string() + " --scenario-name synthetic --no-plots 2>/dev/null"),
            3);  // the garbage below was skipped: said with exit 3, the figures are written all the same
  const json s = readJson(out / "summary.json");

  EXPECT_EQ(s["scenario"], "synthetic");
  EXPECT_EQ(s["agents"], 3);
  EXPECT_NEAR(s["duration_s"].get<double>(), 20.0, 1e-9);
  // 200 REL_POSE times x 3 observers x 2 targets; the invalid and stale poses are not counted.
  EXPECT_EQ(s["num_estimates"], 1200);
  EXPECT_EQ(s["estimates"]["invalid"], 600);
  EXPECT_EQ(s["estimates"]["stale"], 600);
  EXPECT_EQ(s["estimates"]["without_truth"], 0);
  EXPECT_EQ(s["decode_errors"]["total"], 2);
  EXPECT_EQ(s["decode_errors"]["per_channel"]["TRUTH"], 1);
  EXPECT_EQ(s["decode_errors"]["per_channel"]["REL_POSE_1"], 1);

  // 5 m error in the bins 0..49 (t < 5 s), 0.5 m from 5 s. The trailing 2 s average (20 bins,
  // keys k-19..k) is below 0.75 m once it holds at most one 5 m bin: 5 n + 0.5 (20 - n) < 15 ->
  // n <= 1, i.e. from bin 68 (bins 49..68): 6.8 s.
  EXPECT_EQ(s["convergence"]["source"], "uwb");
  ASSERT_TRUE(s["convergence_time_s"].is_number());
  EXPECT_NEAR(s["convergence_time_s"].get<double>(), 6.8, 1e-9);
  EXPECT_NEAR(s["relative_error_m"]["mean"].get<double>(), (50 * 5.0 + 150 * 0.5) / 200, 1e-6);
  EXPECT_NEAR(s["relative_error_m"]["after_convergence"].get<double>(), 0.5, 1e-6);
  EXPECT_NEAR(s["heading_error_deg"]["mean"].get<double>(), 5.0, 1e-6);
  EXPECT_NEAR(s["heading_error_deg"]["after_convergence"].get<double>(), 5.0, 1e-6);
  // Eq. 34: agent 1 exact, agent 2 0.2 m too high -> mean 0.1 m at every TRUTH sample.
  EXPECT_NEAR(s["formation_error_m"]["mean"].get<double>(), 0.1, 1e-6);
  EXPECT_NEAR(s["formation_error_m"]["after_convergence"].get<double>(), 0.1, 1e-6);
  EXPECT_NEAR(s["formation"]["final_yaw_deg"].get<double>(), 0.5 * 180 / kPi, 1e-6);
  // MAE per axis in L_i over all estimates: x (50*3 + 150*0.3)/200, y (50*4 + 150*0.4)/200.
  ASSERT_TRUE(s["mae_m"].contains("uwb"));
  EXPECT_NEAR(s["mae_m"]["uwb"][0].get<double>(), 0.975, 1e-6);
  EXPECT_NEAR(s["mae_m"]["uwb"][1].get<double>(), 1.3, 1e-6);
  EXPECT_NEAR(s["mae_m"]["uwb"][2].get<double>(), 0.0, 1e-6);
  EXPECT_NEAR(s["mae_after_convergence_m"]["uwb"][0].get<double>(), 0.3, 1e-6);
  EXPECT_FALSE(s["mae_m"].contains("fused"));

  EXPECT_EQ(s["processes"]["started"], 10);
  EXPECT_EQ(s["processes"]["crashed"], 1);
  EXPECT_EQ(s["processes"]["names"].size(), 2u);
  EXPECT_TRUE(s["log"].get<std::string>().find("run.lcmlog") != std::string::npos);

  EXPECT_EQ(countLines(out / "relative_error.csv"), 1 + 1200);
  EXPECT_EQ(countLines(out / "trajectories.csv"), 1 + 1001 * 3);
  EXPECT_EQ(countLines(out / "formation_error.csv"), 1 + 1001 * 2);
  EXPECT_GT(countLines(out / "errors_over_time.csv"), 200);
  std::ifstream rel(out / "relative_error.csv");
  std::string header;
  std::getline(rel, header);
  EXPECT_EQ(header, "t_s,observer,target,source,err_x,err_y,err_z,err_norm_m,heading_err_deg");
  EXPECT_FALSE(fs::exists(out / "trajectories.png"));

  // Traffic: every record's bytes, summed per channel and per kind, against the log file itself
  // (a record is a 28-byte header, the channel and the message).
  const json& t = s["traffic"];
  int64_t channel_bytes = 0, header_bytes = 0;
  for (const auto& [channel, c] : t["per_channel"].items()) {
    channel_bytes += c["bytes"].get<int64_t>();
    header_bytes += c["messages"].get<int64_t>() * (28 + static_cast<int64_t>(channel.size()));
  }
  EXPECT_EQ(t["bytes"].get<int64_t>(), channel_bytes);
  EXPECT_EQ(channel_bytes + header_bytes, static_cast<int64_t>(fs::file_size(dir / "run.lcmlog")));
  int64_t kind_bytes = 0;
  for (const auto& [kind, k] : t["per_kind"].items()) kind_bytes += k["bytes"].get<int64_t>();
  EXPECT_EQ(kind_bytes, channel_bytes);
  EXPECT_TRUE(t["per_kind"].contains("REL_POSE"));
  EXPECT_EQ(t["per_kind"]["REL_POSE"]["messages"].get<int64_t>(), t["per_channel"]["REL_POSE_0"]["messages"].get<int64_t>() +
                                                                  t["per_channel"]["REL_POSE_1"]["messages"].get<int64_t>() +
                                                                  t["per_channel"]["REL_POSE_2"]["messages"].get<int64_t>());
}

TEST(EvalTool, NeverConvergingGivesNullsAndDefaultsToTheLogFolder) {
  const fs::path dir = tempDir("never");
  writeLog(dir / "run.lcmlog", /*big_offset_until_s=*/0.0, /*small_offset_scale=*/2.0);  // 1 m throughout
  ASSERT_EQ(runEval((dir / "run.lcmlog").string() + " --no-plots --tolerate-corrupt"), 0);
  const json s = readJson(dir / "summary.json");
  EXPECT_TRUE(s["convergence_time_s"].is_null());
  EXPECT_TRUE(s["relative_error_m"]["after_convergence"].is_null());
  EXPECT_TRUE(s["heading_error_deg"]["after_convergence"].is_null());
  EXPECT_TRUE(s["formation_error_m"]["after_convergence"].is_null());
  EXPECT_NEAR(s["relative_error_m"]["mean"].get<double>(), 1.0, 1e-6);
  EXPECT_EQ(s["processes"]["started"], 0);
  EXPECT_EQ(s["processes"]["crashed"], 0);
  EXPECT_EQ(s["scenario"], "unknown");
}

TEST(EvalTool, RefusesALogWithoutTruth) {
  const fs::path dir = tempDir("notruth");
  {
    lcm::LogFile log((dir / "empty.lcmlog").string(), "w");
    ASSERT_TRUE(log.good());
    writeEvent(log, "TRUTH", kT0, {9, 9, 9});
  }
  EXPECT_EQ(runEval((dir / "empty.lcmlog").string() + " --no-plots 2>/dev/null"), 1);
  EXPECT_EQ(runEval((dir / "missing.lcmlog").string() + " --no-plots 2>/dev/null"), 1);
  EXPECT_EQ(runEval("--no-such-option 2>/dev/null"), 2);
}

TEST(EvalTool, WritesPlots) {
  if (!havePlotPython()) GTEST_SKIP() << "no python3 with matplotlib and numpy";
  const fs::path dir = tempDir("plots");
  writeLog(dir / "run.lcmlog", 5.0);
  ASSERT_EQ(runEval((dir / "run.lcmlog").string() + " --out " + (dir / "out").string() + " --tolerate-corrupt 2>/dev/null"), 0);
  for (const char* png : {"trajectories.png", "relative_error.png", "formation_error.png", "errors_over_time.png"}) {
    ASSERT_TRUE(fs::exists(dir / "out" / png)) << png;
    EXPECT_GT(fs::file_size(dir / "out" / png), 5000u) << png;
  }
  const json s = readJson(dir / "out" / "summary.json");
  EXPECT_EQ(s["plots"].size(), 4u);
}

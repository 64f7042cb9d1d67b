// glint-export mcap against an implementation that is not ours: @mcap/core (test/export/node)
// reads the file twice — its stream reader over every record with every CRC checked, its indexed
// reader through the summary, chunk indexes and message indexes — and the test compares what it
// found with the LCM log the file came from: message counts per channel, schemas that parse,
// log times in order, the statistics, and the values of decoded messages (nested structs, fixed
// and variable arrays, a non-finite double, bytes as base64, strings with escapes). Signed,
// unknown, undecodable, corrupt and cut-off records in the log are counted and skipped.
#include <gtest/gtest.h>
#include <unistd.h>

#include <glint/formation_t.hpp>
#include <glint/image_t.hpp>
#include <glint/relative_poses_t.hpp>
#include <glint/status_t.hpp>
#include <glint/truth_t.hpp>
#include <glint/uwb_range_t.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>

#include "export/foxglove_scene.hpp"
#include "export/mcap_export.hpp"
#include "process_harness.hpp"
#include "export/mcap_writer.hpp"
#include "runtime/identity.hpp"
#include "runtime/log_file.hpp"
#include "runtime/signing.hpp"

using glint::testing::InNamespace;

namespace {

const std::string kPeerDir = GLINT_MCAP_PEER_DIR;

std::string peerMissing() {
  if (std::system("node --version > /dev/null 2>&1") != 0) return "node is not installed";
  if (access((kPeerDir + "/node_modules/@mcap/core/package.json").c_str(), R_OK) != 0)
    return "@mcap/core is not installed in " + kPeerDir + "/node_modules";
  return "";
}

// What @mcap/core read (read_mcap.mjs's JSON).
nlohmann::json readWithMcapCore(const std::string& path) {
  const std::string out = path + ".json";
  const std::string cmd = "cd '" + kPeerDir + "' && node read_mcap.mjs '" + path + "' > '" + out + "' 2> '" + out + ".err'";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::ifstream in(out);
  return nlohmann::json::parse(in);
}

std::string tempPath(const std::string& name) {
  return ::testing::TempDir() + "/glint_mcap_" + std::to_string(getpid()) + "_" + name;
}

template <class Msg>
void writeMessage(glint::runtime::LogWriter& w, int64_t t_us, const std::string& channel, const Msg& m,
                  glint::runtime::MessageSigner* signer = nullptr) {
  std::vector<uint8_t> bytes(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  if (signer != nullptr) signer->sign(channel, &bytes);
  w.write(t_us, channel, bytes.data(), static_cast<uint32_t>(bytes.size()));
}

}  // namespace

TEST(McapExport, AHandMadeLogReadsBackInMcapCoreWithItsValues) {
  if (const auto why = peerMissing(); !why.empty()) GTEST_SKIP() << why << " (run scripts/setup)";
  const std::string log = tempPath("log.lcmlog"), mcap = tempPath("out.mcap");
  constexpr int kTruth = 300, kRanges = 1200, kPoses = 100;
  {
    glint::runtime::LogWriter w(log);
    glint::runtime::MessageSigner signer(glint::runtime::IdentityKey::generate(), "glint-estimator/1", 1);
    for (int k = 0; k < kTruth; ++k) {
      glint::truth_t t{};
      t.utime = 1'000'000 + k * 10'000;
      t.num_agents = 2;
      t.agent_id = {0, 1};
      t.position_m = {{double(k), 0, 1}, {0, double(k), 1.5}};
      t.vel_mps = {{0, 0, 0}, {0, 0, 0}};
      t.yaw_rad = {0.1, 0.2};
      t.frame_yaw_rad = {0, 0};
      writeMessage(w, 1'700'000'000'000'000 + k, "TRUTH", t);
      for (int j = 0; j < kRanges / kTruth; ++j) {
        glint::uwb_range_t r{};
        r.utime = t.utime + j;
        r.sender_id = -1;
        r.initiator_id = 0;
        r.responder_id = 1;
        r.range_m = k == 7 && j == 0 ? NAN : 3.0 + j;
        writeMessage(w, 1'700'000'000'000'000 + k, "UWB_RANGE", r);
      }
      if (k % 3 == 0 && k / 3 < kPoses) {  // signed, with a nested pose each
        glint::relative_poses_t p{};
        p.utime = t.utime;
        p.sender_id = 1;
        p.num_poses = 1;
        glint::relative_pose_t pose{};
        pose.target_id = 0;
        pose.valid = true;
        pose.position_m[0] = -1.25;
        pose.covariance[0] = 0.04;  // xx: 2-sigma semi-axis 0.4 m along x
        pose.covariance[5] = 0.01;  // yy: 0.2 m along y
        pose.covariance[15] = 0.5;
        p.poses.push_back(pose);
        writeMessage(w, 1'700'000'000'000'000 + k, "REL_POSE_1", p, &signer);
      }
    }
    glint::image_t image{};
    image.utime = 2'000'000;
    image.width_px = 2;
    image.height_px = 2;
    image.row_stride_bytes = 2;
    image.size_bytes = 4;
    image.data = {0, 255, 16, 7};
    writeMessage(w, 1'700'000'000'100'000, "CAMERA_0", image);
    glint::status_t status{};
    status.utime = 1'700'000'000'200'000;  // the wall clock: placed at the newest message time
    status.process = "glint-\"quoted\"\n";
    status.detail = "x";
    writeMessage(w, 1'700'000'000'200'000, "STATUS_X_ALL", status);
    const uint8_t junk[16] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16};
    w.write(1'700'000'000'300'000, "LCM_SELF_TEST", junk, sizeof(junk));  // no glint type
    std::vector<uint8_t> cut(static_cast<std::size_t>(image.getEncodedSize()));
    image.encode(cut.data(), 0, static_cast<int>(cut.size()));
    cut.resize(cut.size() - 3);  // its fingerprint, too few bytes: the checked decoder refuses it
    w.write(1'700'000'000'400'000, "CAMERA_0", cut.data(), static_cast<uint32_t>(cut.size()));
    w.flush();
  }
  {
    std::ofstream tail(log, std::ios::app | std::ios::binary);  // a last record cut off
    tail.write("\xED\xA1\xDA\x01\x00\x00", 6);
  }
  const auto counts = glint::exporter::exportMcap(log, mcap, /*compress=*/false);
  EXPECT_EQ(counts.messages, kTruth + kRanges + kPoses + 2);
  EXPECT_EQ(counts.scene_messages, kTruth + kPoses);
  EXPECT_EQ(counts.unknown_type, 1);
  EXPECT_EQ(counts.decode_errors, 1);
  EXPECT_EQ(counts.truncated_tail_bytes, 6);

  const auto r = readWithMcapCore(mcap);
  ASSERT_TRUE(r["errors"].empty()) << r["errors"].dump();
  EXPECT_TRUE(r["stream"]["done"].get<bool>());
  EXPECT_EQ(r["stream"]["messages"].get<int64_t>(), counts.messages + counts.scene_messages);
  const auto& ix = r["indexed"];
  EXPECT_EQ(ix["messages"].get<int64_t>(), counts.messages + counts.scene_messages);
  EXPECT_EQ(ix["per_topic"]["TRUTH"].get<int>(), kTruth);
  EXPECT_EQ(ix["per_topic"]["UWB_RANGE"].get<int>(), kRanges);
  EXPECT_EQ(ix["per_topic"]["REL_POSE_1"].get<int>(), kPoses);
  EXPECT_EQ(ix["per_topic"]["CAMERA_0"].get<int>(), 1);
  EXPECT_TRUE(ix["monotone"].get<bool>());
  EXPECT_EQ(ix["bad_json"].get<int>(), 0);
  for (const auto& s : ix["schemas"]) {  // every schema parsed in @mcap/core as a JSON Schema object
    const auto name = s.get<std::string>();
    EXPECT_TRUE(name.rfind("glint.", 0) == 0 || name.rfind("foxglove.", 0) == 0) << name;
  }
  EXPECT_EQ(ix["statistics"]["message_count"].get<int64_t>(), counts.messages + counts.scene_messages);
  EXPECT_EQ(ix["statistics"]["start_ns"].get<std::string>(), "1000000000");  // message time, in ns
  EXPECT_NE(ix["data_section_crc"].get<int64_t>(), 0);

  // Values: nested struct and arrays, base64 bytes, escapes; a NaN range is null.
  const auto& first = ix["first"];
  const auto& pose = first["REL_POSE_1"]["data"]["poses"][0];
  EXPECT_EQ(pose["position_m"][0].get<double>(), -1.25);
  EXPECT_EQ(pose["covariance"].size(), 16u);
  EXPECT_EQ(pose["covariance"][15].get<double>(), 0.5);
  EXPECT_TRUE(pose["valid"].get<bool>());
  EXPECT_EQ(first["TRUTH"]["data"]["position_m"][1][2].get<double>(), 1.5);
  EXPECT_EQ(first["CAMERA_0"]["data"]["data"].get<std::string>(), "AP8QBw==");
  EXPECT_EQ(first["STATUS_X_ALL"]["data"]["process"].get<std::string>(), "glint-\"quoted\"\n");
  EXPECT_EQ(first["STATUS_X_ALL"]["log_time"].get<std::string>(), "3990003000");  // the newest message time (a range)
  EXPECT_EQ(first["UWB_RANGE"]["publish_time"].get<std::string>(), "1700000000000000000");

  // The 3D scene: frame transforms from TRUTH, an ellipsoid per estimate in the observer's frame.
  EXPECT_EQ(ix["per_topic"]["/tf"].get<int>(), kTruth);
  EXPECT_EQ(ix["per_topic"]["/scene/REL_POSE_1"].get<int>(), kPoses);
  const auto& tf = first["/tf"]["data"]["transforms"];
  ASSERT_EQ(tf.size(), 4u);  // aircraft_0, observer_0, aircraft_1, observer_1
  EXPECT_EQ(tf[2]["child_frame_id"].get<std::string>(), "aircraft_1");
  EXPECT_EQ(tf[2]["translation"]["z"].get<double>(), 1.5);
  EXPECT_NEAR(tf[3]["rotation"]["z"].get<double>(), 0.0, 1e-12);  // observer_1: frame_yaw 0
  const auto& entity = first["/scene/REL_POSE_1"]["data"]["entities"][0];
  EXPECT_EQ(entity["frame_id"].get<std::string>(), "observer_1");
  EXPECT_NEAR(entity["spheres"][0]["size"]["x"].get<double>(), 0.8, 1e-12);
  EXPECT_NEAR(entity["spheres"][0]["size"]["y"].get<double>(), 0.4, 1e-12);
  EXPECT_EQ(entity["spheres"][0]["pose"]["position"]["x"].get<double>(), -1.25);
  EXPECT_EQ(entity["texts"][0]["text"].get<std::string>(), "1\u21920");
}

TEST_F(InNamespace, McapExportOfASwarmLogHasEveryRecordOnItsChannel) {
  if (const auto why = peerMissing(); !why.empty()) GTEST_SKIP() << why << " (run scripts/setup)";
  // A recorded swarm run from glint-launch, 5 aircraft, 4 s.
  const std::string dir = tempPath("run");
  glint::testing::Child launch({glint::testing::binDir() + "/glint-launch", "--lcm-url", glint::testing::kTestLcmUrl,
                                "--duration", "4", "--speed", "2", "--out", dir},
                               dir + ".log");
  ASSERT_EQ(launch.waitExit(std::chrono::seconds(60)), 0) << launch.output();
  const std::string log = dir + "/swarm.lcmlog", mcap = dir + "/swarm.mcap";
  std::map<std::string, int64_t> per_channel;
  {
    glint::runtime::LogReader reader(log);
    glint::runtime::LogRecord record;
    while (reader.next(&record))
      if (record.channel != "LCM_SELF_TEST") ++per_channel[record.channel];
  }
  const auto counts = glint::exporter::exportMcap(log, mcap);
  EXPECT_EQ(counts.decode_errors, 0);
  const auto r = readWithMcapCore(mcap);
  ASSERT_TRUE(r["errors"].empty()) << r["errors"].dump();
  EXPECT_TRUE(r["stream"]["done"].get<bool>());
  const auto& ix = r["indexed"];
  EXPECT_TRUE(ix["monotone"].get<bool>());
  ASSERT_GT(per_channel.size(), 20u);
  for (const auto& [channel, n] : per_channel) EXPECT_EQ(ix["per_topic"].value(channel, int64_t{-1}), n) << channel;
  std::size_t scene_topics = 0;
  for (const auto& [topic, n] : ix["per_topic"].items()) scene_topics += topic.rfind("/", 0) == 0 ? 1 : 0;
  EXPECT_EQ(ix["per_topic"].size(), per_channel.size() + scene_topics);
  EXPECT_EQ(scene_topics, 7u);  // /tf, five observers' estimates, the formation
  std::printf("%lld messages on %zu channels, %u chunks, %.1f MB of MCAP from %.1f MB of LCM log\n",
              static_cast<long long>(counts.messages), per_channel.size(), counts.chunks, counts.mcap_bytes / 1e6,
              counts.lcm_bytes / 1e6);
}

// The 3D scene's geometry on its own: the covariance ellipse of a rotated covariance, and the
// formation's targets placed on the truth by the fitted yaw.
TEST(FoxgloveScene, EllipseAndFormationTargets) {
  // diag(0.09, 0.01) turned by 0.6 rad: 2-sigma semi-axes 0.6 and 0.2 m, the major axis at 0.6 rad.
  const double a = 0.6, c = std::cos(a), s = std::sin(a);
  const double xx = 0.09 * c * c + 0.01 * s * s, yy = 0.09 * s * s + 0.01 * c * c, xy = (0.09 - 0.01) * c * s;
  const auto e = glint::exporter::covarianceEllipse(xx, xy, yy, 2.0);
  EXPECT_NEAR(e.major_m, 0.6, 1e-12);
  EXPECT_NEAR(e.minor_m, 0.2, 1e-12);
  EXPECT_NEAR(e.angle_rad, 0.6, 1e-12);

  // Three aircraft exactly in the shape, turned by 0.7 rad about the leader (aircraft 5 at (2, 3)).
  const double yaw = 0.7;
  glint::formation_t f{};
  f.leader_id = 5;
  f.num_agents = 3;
  f.agent_id = {5, 6, 7};
  f.offset_m = {{0, 0, 0}, {2, 0, 0}, {0, -1.5, 0.5}};
  glint::truth_t t{};
  t.utime = 1'000'000;
  t.num_agents = 3;
  t.agent_id = {7, 5, 6};  // any order
  const auto place = [&](const std::vector<double>& o) {
    return std::vector<double>{2 + std::cos(yaw) * o[0] - std::sin(yaw) * o[1], 3 + std::sin(yaw) * o[0] + std::cos(yaw) * o[1],
                               1 + o[2]};
  };
  t.position_m = {place(f.offset_m[2]), {2, 3, 1}, place(f.offset_m[1])};
  t.vel_mps = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
  t.yaw_rad = {0, 0, 0};
  t.frame_yaw_rad = {0, 0, 0};
  const auto scene = nlohmann::json::parse(glint::exporter::formationSceneJson(f, t));
  const auto& spheres = scene["entities"][0]["spheres"];
  ASSERT_EQ(spheres.size(), 3u);
  for (int k = 0; k < 3; ++k) {  // each target on its aircraft
    const auto want = place(f.offset_m[k]);
    EXPECT_NEAR(spheres[k]["pose"]["position"]["x"].get<double>(), want[0], 1e-12) << k;
    EXPECT_NEAR(spheres[k]["pose"]["position"]["y"].get<double>(), want[1], 1e-12) << k;
    EXPECT_NEAR(spheres[k]["pose"]["position"]["z"].get<double>(), want[2], 1e-12) << k;
  }
  EXPECT_EQ(scene["entities"][0]["frame_id"], "world");
  f.leader_id = 9;  // a leader the truth does not hold: nothing to draw
  EXPECT_TRUE(glint::exporter::formationSceneJson(f, t).empty());
}

// The simulated camera (sim/simulated_camera) feeding the agent's detector front end, as
// glint-sim-agent runs them: TRUTH + own ODOM in -> 60 Hz blob_observation_t out, with the
// observer's height and attitude, classes and the transmitter's blink-code id; and the same
// over a memq:// bus through AgentProcess.
#include <gtest/gtest.h>

#include <glint/blob_observation_t.hpp>

#include <cmath>

#include "agents/agent_process.hpp"
#include "camera_test_scene.hpp"

using glint::testing::Body;
using glint::testing::cameraSetup;
using glint::testing::odomAt;
using glint::testing::runFrontEnd;
using glint::testing::SimulatedFrontEnd;
using glint::testing::truthAt;

TEST(SimulatedCamera, RendersSixtyHertzBlobObservationsWithIds) {
  const std::vector<Body> bodies = {{{0, 0, 1.25}, 0.0, 0.0}, {{5.0, 0.5, 1.0}, M_PI, 0.0}};
  SimulatedFrontEnd fe(cameraSetup("floor-pvc", "compact", 20.0));
  const auto frames = runFrontEnd(fe, bodies, 2.0);
  // 2 s of 60 Hz frames (0 .. 2 s inclusive).
  ASSERT_EQ(frames.size(), 121u);
  int with_ids = 0;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const auto& m = frames[k].blobs;
    EXPECT_EQ(m.utime, std::llround(k * 1e6 / 60.0));
    EXPECT_EQ(m.sender_id, 0);
    EXPECT_EQ(m.image_height_px, 480);
    EXPECT_EQ(m.image_width_px, 752);
    EXPECT_NEAR(m.height_m, 1.25, 1e-9);
    EXPECT_EQ(m.num_blobs, static_cast<int>(m.blobs.size()));
    EXPECT_FALSE(frames[k].image.has_value());  // images stay inside unless asked for
    bool direct = false, reflection = false;
    for (const auto& b : m.blobs) {
      EXPECT_NE(b.blob_class, glint::blob_t::CLASS_BACKGROUND);
      if (b.transmitter_id == 1 && b.blob_class == glint::blob_t::CLASS_DIRECT) direct = true;
      if (b.transmitter_id == 1 && b.blob_class == glint::blob_t::CLASS_REFLECTION) {
        reflection = true;
        EXPECT_GT(b.extent_v_px + b.extent_h_px, 0.0);
      }
      EXPECT_TRUE(b.transmitter_id == -1 || b.transmitter_id == 1);
    }
    if (direct && reflection) ++with_ids;
  }
  // After one code period (8 frames) the id is known whenever the LED is lit (5 of 8 bits).
  EXPECT_GT(with_ids, 40);
  EXPECT_EQ(fe.camera().framesDropped(), 0);
  EXPECT_EQ(fe.camera().framesRendered(), 121);
}

TEST(SimulatedCamera, PublishesImagesOnlyWhenAsked) {
  const std::vector<Body> bodies = {{{0, 0, 1.25}, 0.0, 0.0}, {{5.0, 0.0, 1.0}, M_PI, 0.0}};
  auto setup = cameraSetup("floor-pvc", "compact", 20.0);
  setup.keep_images = true;
  SimulatedFrontEnd fe(setup);
  const auto frames = runFrontEnd(fe, bodies, 0.1);
  ASSERT_FALSE(frames.empty());
  ASSERT_TRUE(frames[0].image.has_value());
  EXPECT_EQ(frames[0].image->size_bytes, 752 * 480);
  EXPECT_EQ(static_cast<int>(frames[0].image->data.size()), 752 * 480);
  // The published image is the rendered one, pixel for pixel.
  const cv::Mat& last = fe.camera().lastFrame().image;
  const auto& img = *frames.back().image;
  EXPECT_TRUE(std::equal(img.data.begin(), img.data.end(), last.data));
}

TEST(SimulatedCamera, RefusesBadInput) {
  SimulatedFrontEnd fe(cameraSetup("floor-pvc", "compact", 20.0));
  std::vector<glint::agents::CameraFrame> frames;
  const std::vector<Body> bodies = {{{0, 0, 1.25}, 0.0, 0.0}, {{5.0, 0.0, 1.0}, M_PI, 0.0}};
  EXPECT_EQ(fe.addTruth(truthAt(100000, bodies), &frames), "");
  EXPECT_NE(fe.addTruth(truthAt(100000, bodies), &frames), "");  // not increasing
  auto bad = truthAt(200000, bodies);
  bad.position_m[1][0] = NAN;
  EXPECT_NE(fe.addTruth(bad, &frames), "");
  auto odom = odomAt(1000, bodies[0], 0);
  odom.height_m = INFINITY;
  EXPECT_NE(fe.addOdometry(odom), "");
  EXPECT_THROW(glint::sim::surfaceByName("lava"), std::invalid_argument);
  EXPECT_THROW(glint::sim::markersByName("ring", 0.35), std::invalid_argument);
}

TEST(SimulatedCamera, FramesWithoutOdometryOrAcrossTruthGapsAreDropped) {
  const std::vector<Body> bodies = {{{0, 0, 1.25}, 0.0, 0.0}, {{5.0, 0.0, 1.0}, M_PI, 0.0}};
  SimulatedFrontEnd fe(cameraSetup("floor-pvc", "compact", 20.0));
  std::vector<glint::agents::CameraFrame> frames;
  // Truth without any odometry: frames are due but the height is unknown.
  for (int64_t u = 0; u <= 100000; u += 20000) EXPECT_EQ(fe.addTruth(truthAt(u, bodies), &frames), "");
  EXPECT_TRUE(frames.empty());
  EXPECT_EQ(fe.camera().framesDropped(), 7);  // frames 0..6 (0 .. 100 ms)
  // Odometry from now on, then a 0.5 s truth gap: the frames inside it are dropped.
  for (int64_t u = 120000; u <= 200000; u += 20000) {
    fe.addOdometry(odomAt(u + 1, bodies[0], 0));
    fe.addTruth(truthAt(u, bodies), &frames);
  }
  const auto before = frames.size();
  EXPECT_GT(before, 0u);
  for (int64_t u = 220000; u <= 700000; u += 20000) fe.addOdometry(odomAt(u + 1, bodies[0], 0));
  fe.addTruth(truthAt(700000, bodies), &frames);
  EXPECT_EQ(frames.size(), before);
  EXPECT_EQ(fe.camera().framesDropped(), 7 + 30);  // frames 13..42 (216.7 .. 700 ms)
}

TEST(SimulatedCamera, AgentProcessPublishesRenderedBlobsOverMemq) {
  // glint-sim-agent's wiring without its process: TRUTH and ODOM_0 on a memq:// bus in,
  // BLOBS_0 (60 Hz) and AGENT_STATE_0 (10 Hz) out.
  glint::runtime::LcmBus bus("memq://");
  const auto setup = cameraSetup("floor-pvc", "compact", 20.0);
  glint::agents::AgentSettings settings;
  settings.id = 0;
  glint::agents::AgentProcess agent(bus, settings,
                                    std::make_unique<glint::sim::SimulatedCamera>(setup.description, setup.camera));
  std::vector<glint::blob_observation_t> blobs;
  int states = 0;
  bus.subscribe<glint::blob_observation_t>("BLOBS_0", [&](const glint::blob_observation_t& m, const std::string&) {
    blobs.push_back(m);
  }, 1000);
  bus.subscribe<glint::agent_state_t>("AGENT_STATE_0", [&](const glint::agent_state_t&, const std::string&) { ++states; }, 100);
  const std::vector<Body> bodies = {{{0, 0, 1.25}, 0.0, 0.0}, {{5.0, 0.5, 1.0}, M_PI, 0.0}};
  // Direct use of the camera for the reference frames: same settings, same seed.
  SimulatedFrontEnd reference(setup);
  std::vector<glint::agents::CameraFrame> expected;
  for (int64_t u = 0; u <= 1000000; u += 20000) {
    bus.publish("ODOM_0", odomAt(u + 1, bodies[0], 0));
    bus.publish("TRUTH", truthAt(u, bodies));
    while (bus.spinOnce(0) > 0) {}
    reference.addOdometry(odomAt(u + 1, bodies[0], 0));
    reference.addTruth(truthAt(u, bodies), &expected);
  }
  ASSERT_EQ(blobs.size(), 61u);
  ASSERT_EQ(expected.size(), 61u);
  for (std::size_t k = 0; k < blobs.size(); ++k) {
    EXPECT_EQ(blobs[k].utime, expected[k].blobs.utime);
    ASSERT_EQ(blobs[k].num_blobs, expected[k].blobs.num_blobs) << k;
    for (int b = 0; b < blobs[k].num_blobs; ++b) {
      EXPECT_EQ(blobs[k].blobs[b].row_px, expected[k].blobs.blobs[b].row_px);
      EXPECT_EQ(blobs[k].blobs[b].transmitter_id, expected[k].blobs.blobs[b].transmitter_id);
    }
  }
  EXPECT_EQ(states, 10);
  EXPECT_EQ(agent.blobFramesPublished(), 61);
  EXPECT_EQ(bus.counters().rejected, 0);
}

// One TRUTH with a far-future time once froze the camera ("out of order" ever after) and could
// start a render loop over the gap: refused alone, the frames go on.
TEST(SimulatedCamera, FarFutureTruthIsRefusedAndFramesGoOn) {
  const std::vector<Body> bodies = {{{0, 0, 1.25}, 0.0, 0.0}, {{5.0, 0.0, 1.0}, M_PI, 0.0}};
  SimulatedFrontEnd fe(cameraSetup("floor-pvc", "compact", 20.0));
  std::vector<glint::agents::CameraFrame> frames;
  for (int64_t u = 0; u <= 200000; u += 20000) {
    fe.addOdometry(odomAt(u + 1, bodies[0], 0));
    EXPECT_EQ(fe.addTruth(truthAt(u, bodies), &frames), "");
  }
  const auto before = frames.size();
  EXPECT_NE(fe.addTruth(truthAt(int64_t{4'000'000'000'000'000}, bodies), &frames), "");
  EXPECT_NE(fe.addTruth(truthAt(int64_t{1} << 62, bodies), &frames), "");  // beyond the bounds
  EXPECT_EQ(frames.size(), before);
  for (int64_t u = 220000; u <= 400000; u += 20000) {
    fe.addOdometry(odomAt(u + 1, bodies[0], 0));
    EXPECT_EQ(fe.addTruth(truthAt(u, bodies), &frames), "") << u;
  }
  EXPECT_EQ(frames.size() - before, 12u);  // 60 Hz over the next 200 ms
}

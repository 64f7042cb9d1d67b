// agents/blob_publishing.hpp: a detector frame on BLOBS_<i> over a memq:// bus -- published as it
// is; a frame the detector capped counts once as a rejected input and its capped blobs as dropped.
#include <gtest/gtest.h>

#include <glint/blob_observation_t.hpp>

#include <vector>

#include "agents/blob_publishing.hpp"

using glint::agents::CameraFrame;
using glint::agents::publishBlobs;

namespace {
CameraFrame frame(int blobs, int capped) {
  CameraFrame f;
  f.blobs.utime = 1000;
  f.blobs.sender_id = 3;
  for (int k = 0; k < blobs; ++k) {
    glint::blob_t b{};
    b.row_px = k;
    b.col_px = 2.0 * k;
    b.area_px = 10 + k;
    b.transmitter_id = k;
    f.blobs.blobs.push_back(b);
  }
  f.blobs.num_blobs = blobs;
  f.capped_blobs = capped;
  return f;
}
void drain(glint::runtime::Bus& bus) {
  while (bus.spinOnce(0) > 0) {
  }
}
}  // namespace

TEST(BlobPublishing, FrameGoesOutAsItIs) {
  glint::runtime::LcmBus bus("memq://");
  std::vector<glint::blob_observation_t> got;
  bus.subscribe<glint::blob_observation_t>("BLOBS_3", [&](const glint::blob_observation_t& m, const std::string&) {
    got.push_back(m);
  }, 10);
  publishBlobs(bus, "BLOBS_3", frame(4, 0));
  drain(bus);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].utime, 1000);
  ASSERT_EQ(got[0].num_blobs, 4);
  EXPECT_EQ(got[0].blobs[3].col_px, 6.0);
  EXPECT_EQ(got[0].blobs[2].area_px, 12);
  EXPECT_EQ(bus.counters().published, 1);
  EXPECT_EQ(bus.counters().rejected, 0);
  EXPECT_EQ(bus.counters().dropped, 0);
}

TEST(BlobPublishing, CappedFrameCountsOnceAndItsBlobsAsDropped) {
  glint::runtime::LcmBus bus("memq://");
  int got = 0;
  bus.subscribe<glint::blob_observation_t>("BLOBS_1", [&](const glint::blob_observation_t& m, const std::string&) {
    EXPECT_EQ(m.num_blobs, 2);
    ++got;
  }, 10);
  publishBlobs(bus, "BLOBS_1", frame(2, 7));
  publishBlobs(bus, "BLOBS_1", frame(2, 3));
  publishBlobs(bus, "BLOBS_1", frame(2, 0));
  drain(bus);
  EXPECT_EQ(got, 3);  // still published, with the largest blobs kept
  EXPECT_EQ(bus.counters().published, 3);
  EXPECT_EQ(bus.counters().rejected, 2);
  EXPECT_EQ(bus.counters().dropped, 10);
}

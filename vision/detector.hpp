// Per-camera detection pipeline of paper 000 (Sec. III): binarize, connected components, then
// classify each blob as direct light, its reflection, or background, and identify transmitters
// by their blink codes across frames.
//
// Rules (and what is assumed where the paper is brief):
// - Sun: a saturated region (value >= saturation_value, area >= sun_min_area_px) is background;
//   any other blob whose centroid lies within sun_margin_px of it is dropped (UVDAR's rule).
// - Background: a blob of area >= background_min_area_px (sky, lamps up close), or a blob tracked
//   at the same place and lit in more than background_persist_frames consecutive frames. A blink
//   code always has dark bits, so a transmitter is never lit that long (checked against the
//   code set); a static lamp and its reflection are.
// - Reflection: the mirror image of a transmitter at (x, y, h) in a horizontal surface is
//   (x, y, -2 z_o - h): it has the same azimuth in the gravity-aligned frame and a lower
//   elevation, below the horizon. With a camera model the pairing uses exactly that (so roll,
//   pitch and the fisheye's curved "verticals" are accounted for); without one it falls back to
//   "same column, lower in the image", i.e. it assumes zero roll and pitch (the paper's hovering
//   observer, < 0.06 rad). The upper blob of a pair is direct, the lower its reflection, and the
//   reflection takes the direct blob's transmitter id.
// - Blob cap: tracking and reflection pairing compare blobs pairwise, so a frame of tens of
//   thousands of specks (noise, a textured bright scene) would take seconds and gigabytes. Past
//   max_blobs only the largest max_blobs are kept (ties: the first in scan order), the rest are
//   counted (cappedCount) and the frame says so; a real scene has a few dozen.
// - Identification: blobs are tracked by nearest neighbour within track_gate_px; each track
//   records one bit per frame (lit / dark / erased for a dropped frame) and its last p bits are
//   matched against the code set at every cyclic shift. With a code set, pairs need an
//   identified upper blob, and two known ids must agree.
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

#include "vision/blink_code.hpp"
#include "vision/blob.hpp"

namespace glint::vision {

class OcamModel;

struct DetectorConfig {
  int threshold = 40;            // binarization: lit when value > threshold
  int min_area_px = 1;           // no minimum by default
  // Sun suppression.
  int saturation_value = 255;
  int sun_min_area_px = 100;     // a close LED can saturate a few tens of pixels; the sun more
  double sun_margin_px = 25.0;
  // Background.
  int background_min_area_px = 400;
  int background_persist_frames = 30;  // 0.5 s at 60 Hz; must exceed the codes' longest lit run
  // Tracking.
  double track_gate_px = 4.0;    // max centroid shift between sightings
  int track_max_missed_frames = -1;  // -1: the codes' longest dark run + 2 (2 without codes)
  // Reflection pairing.
  double pair_azimuth_tol_rad = 0.05;  // ~3 deg, with a camera model
  double pair_col_tol_px = 6.0;        // without a camera model
  double mount_pitch_rad = 0.0;        // camera pitched down from body x (> 0: down), with a model
  // Reflection extent (p_v, p_h): value > sigma in the reflection's box grown by this margin.
  int sigma = 40;
  int extent_margin_px = 10;
  // Identification.
  int code_max_erasures = 1;     // dropped frames tolerated inside one code window
  // Blobs kept per frame (the largest); the others are dropped and counted.
  int max_blobs = 512;
};

class Detector {
 public:
  // model and codes are optional and must outlive the detector. Throws std::invalid_argument
  // when background_persist_frames does not exceed the codes' longest run of ones.
  explicit Detector(DetectorConfig config = {}, const OcamModel* model = nullptr,
                    const CodeSet* codes = nullptr);
  ~Detector();
  Detector(Detector&&) noexcept;
  Detector& operator=(Detector&&) noexcept;

  // One frame. frame_index counts camera frames: a jump of k > 1 means k - 1 dropped frames
  // (erased bits). roll/pitch: the observer's attitude at exposure (see camera_frames.hpp),
  // used only with a camera model. Returns the frame's blobs (sun-suppressed ones removed),
  // valid until the next call.
  const std::vector<Blob>& process(const cv::Mat& mono8, std::int64_t frame_index,
                                   double roll_rad = 0.0, double pitch_rad = 0.0);

  int suppressedCount() const { return suppressed_; }  // in the last frame
  int cappedCount() const { return capped_; }          // in the last frame: dropped by max_blobs
  std::size_t trackCount() const;
  void reset();
  const DetectorConfig& config() const { return cfg_; }

 private:
  struct Track;
  void capBlobs();
  void suppressSun(const cv::Mat& mono8);
  void updateTracks(std::int64_t frame_index);
  void pairReflections(double roll_rad, double pitch_rad);
  void measureExtents(const cv::Mat& mono8);

  DetectorConfig cfg_;
  const OcamModel* model_;
  const CodeSet* codes_;
  BlobExtractor extractor_;
  std::vector<Blob> blobs_;
  std::vector<int> blob_track_;  // track index per blob
  std::vector<Track> tracks_;
  cv::Mat sat_, sat_labels_, sat_stats_, sat_centroids_;
  std::int64_t last_frame_ = 0;
  bool have_frame_ = false;
  int suppressed_ = 0;
  int capped_ = 0;
};

// One image without history: size and sun rules, geometric pairing, no ids. *capped (when
// given): the blobs dropped by config.max_blobs.
std::vector<Blob> detectSingleFrame(const cv::Mat& mono8, const DetectorConfig& config,
                                    const OcamModel* model = nullptr, double roll_rad = 0.0,
                                    double pitch_rad = 0.0, int* capped = nullptr);

}  // namespace glint::vision

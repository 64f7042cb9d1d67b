#include "vision/detector.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <tuple>

#include "vision/camera_frames.hpp"
#include "vision/ocam_model.hpp"

namespace glint::vision {

struct Detector::Track {
  double row = 0.0, col = 0.0;
  std::vector<std::int8_t> bits;  // oldest first, at most the code length
  int lit_run = 0;                // consecutive lit frames (erased frames do not break it)
  int missed = 0;                 // consecutive dark frames
  bool background = false;        // sticky once lit too long
  int id = -1;
};

Detector::Detector(DetectorConfig config, const OcamModel* model, const CodeSet* codes)
    : cfg_(config), model_(model), codes_(codes && codes->size() > 0 ? codes : nullptr) {
  if (codes_ && cfg_.background_persist_frames <= codes_->maxOneRun())
    throw std::invalid_argument(
        "Detector: background_persist_frames must exceed the codes' longest run of ones");
  if (cfg_.track_max_missed_frames < 0)
    cfg_.track_max_missed_frames = codes_ ? codes_->maxZeroRun() + 2 : 2;
}

Detector::~Detector() = default;
Detector::Detector(Detector&&) noexcept = default;
Detector& Detector::operator=(Detector&&) noexcept = default;

std::size_t Detector::trackCount() const { return tracks_.size(); }

void Detector::reset() {
  tracks_.clear();
  blobs_.clear();
  have_frame_ = false;
  suppressed_ = 0;
  capped_ = 0;
}

const std::vector<Blob>& Detector::process(const cv::Mat& mono8, std::int64_t frame_index,
                                           double roll_rad, double pitch_rad) {
  extractor_.extract(mono8, cfg_.threshold, blobs_, cfg_.min_area_px);
  capBlobs();
  suppressSun(mono8);
  for (auto& b : blobs_)
    if (b.area_px >= cfg_.background_min_area_px) b.cls = BlobClass::Background;
  updateTracks(frame_index);
  pairReflections(roll_rad, pitch_rad);
  measureExtents(mono8);
  return blobs_;
}

void Detector::capBlobs() {
  capped_ = 0;
  const std::size_t cap = static_cast<std::size_t>(std::max(cfg_.max_blobs, 0));
  if (blobs_.size() <= cap) return;
  std::vector<std::size_t> order(blobs_.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  // The largest first, ties in scan order; then the kept ones back in scan order.
  std::nth_element(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(cap), order.end(),
                   [this](std::size_t a, std::size_t b) {
                     return blobs_[a].area_px != blobs_[b].area_px ? blobs_[a].area_px > blobs_[b].area_px : a < b;
                   });
  order.resize(cap);
  std::sort(order.begin(), order.end());
  std::vector<Blob> kept;
  kept.reserve(cap);
  for (const std::size_t k : order) kept.push_back(blobs_[k]);
  capped_ = static_cast<int>(blobs_.size() - cap);
  blobs_.swap(kept);
}

void Detector::suppressSun(const cv::Mat& mono8) {
  suppressed_ = 0;
  if (blobs_.empty()) return;
  // >= saturation_value; cheap when nothing is saturated, the common case.
  cv::threshold(mono8, sat_, cfg_.saturation_value - 1, 255, cv::THRESH_BINARY);
  if (cv::countNonZero(sat_) < cfg_.sun_min_area_px) return;
  const int n = cv::connectedComponentsWithStats(sat_, sat_labels_, sat_stats_, sat_centroids_, 8,
                                                 CV_32S, cv::CCL_GRANA);
  std::vector<char> is_sun(blobs_.size(), 0), drop(blobs_.size(), 0);
  const double m = cfg_.sun_margin_px, m2 = m * m;
  const int mi = static_cast<int>(std::ceil(m));
  for (int s = 1; s < n; ++s) {
    const int* st = sat_stats_.ptr<int>(s);
    if (st[cv::CC_STAT_AREA] < cfg_.sun_min_area_px) continue;
    const int top = st[cv::CC_STAT_TOP], left = st[cv::CC_STAT_LEFT];
    const int bottom = top + st[cv::CC_STAT_HEIGHT] - 1, right = left + st[cv::CC_STAT_WIDTH] - 1;
    // The blob that contains the saturated region is the sun itself: background.
    int sun_blob = -1;
    bool found = false;
    for (int r = top; r <= bottom && !found; ++r) {
      const int* lr = sat_labels_.ptr<int>(r);
      for (int c = left; c <= right; ++c)
        if (lr[c] == s) { sun_blob = extractor_.blobAt(r, c); found = true; break; }
    }
    for (std::size_t k = 0; k < blobs_.size(); ++k) {
      if (static_cast<int>(k) == sun_blob) { is_sun[k] = 1; continue; }
      const Blob& b = blobs_[k];
      if (b.row < top - m || b.row > bottom + m || b.col < left - m || b.col > right + m) continue;
      // Exact distance to the region's pixels, in a window of radius m around the centroid.
      const int rc = static_cast<int>(std::lround(b.row)), cc = static_cast<int>(std::lround(b.col));
      for (int r = std::max(top, rc - mi); r <= std::min(bottom, rc + mi) && !drop[k]; ++r) {
        const int* lr = sat_labels_.ptr<int>(r);
        for (int c = std::max(left, cc - mi); c <= std::min(right, cc + mi); ++c) {
          if (lr[c] != s) continue;
          const double dr = r - b.row, dc = c - b.col;
          if (dr * dr + dc * dc <= m2) { drop[k] = 1; break; }
        }
      }
    }
  }
  std::size_t w = 0;
  for (std::size_t k = 0; k < blobs_.size(); ++k) {
    if (drop[k]) { ++suppressed_; continue; }
    if (is_sun[k]) blobs_[k].cls = BlobClass::Background;
    blobs_[w++] = blobs_[k];
  }
  blobs_.resize(w);
}

void Detector::updateTracks(std::int64_t frame_index) {
  const std::size_t window = codes_ ? static_cast<std::size_t>(codes_->length()) : 1;
  auto push = [window](Track& t, std::int8_t bit) {
    t.bits.push_back(bit);
    if (t.bits.size() > window) t.bits.erase(t.bits.begin());
  };
  // Dropped frames: an erased bit each, for every track (capped: longer gaps erase the window).
  const std::int64_t gap = have_frame_ ? frame_index - last_frame_ : 1;
  const std::int64_t erased = std::clamp<std::int64_t>(gap - 1, 0, static_cast<std::int64_t>(window));
  for (auto& t : tracks_)
    for (std::int64_t i = 0; i < erased; ++i) push(t, kErasedBit);
  last_frame_ = frame_index;
  have_frame_ = true;

  // Greedy nearest-neighbour association inside the gate.
  const double g2 = cfg_.track_gate_px * cfg_.track_gate_px;
  std::vector<std::tuple<double, int, int>> cand;  // (dist^2, blob, track)
  for (std::size_t b = 0; b < blobs_.size(); ++b)
    for (std::size_t t = 0; t < tracks_.size(); ++t) {
      const double dr = blobs_[b].row - tracks_[t].row, dc = blobs_[b].col - tracks_[t].col;
      const double d2 = dr * dr + dc * dc;
      if (d2 <= g2) cand.emplace_back(d2, static_cast<int>(b), static_cast<int>(t));
    }
  std::sort(cand.begin(), cand.end());
  std::vector<int> blob_track(blobs_.size(), -1), track_blob(tracks_.size(), -1);
  for (const auto& [d2, b, t] : cand) {
    (void)d2;
    if (blob_track[static_cast<std::size_t>(b)] >= 0 || track_blob[static_cast<std::size_t>(t)] >= 0) continue;
    blob_track[static_cast<std::size_t>(b)] = t;
    track_blob[static_cast<std::size_t>(t)] = b;
  }
  for (std::size_t t = 0; t < tracks_.size(); ++t) {
    if (track_blob[t] >= 0) continue;
    Track& tr = tracks_[t];
    push(tr, 0);
    tr.lit_run = 0;
    ++tr.missed;
  }
  for (std::size_t b = 0; b < blobs_.size(); ++b) {
    if (blob_track[b] < 0) {
      blob_track[b] = static_cast<int>(tracks_.size());
      tracks_.emplace_back();
    }
    Track& tr = tracks_[static_cast<std::size_t>(blob_track[b])];
    Blob& blob = blobs_[b];
    tr.row = blob.row;
    tr.col = blob.col;
    push(tr, 1);
    ++tr.lit_run;
    tr.missed = 0;
    if (tr.lit_run > cfg_.background_persist_frames) tr.background = true;
    tr.id = -1;
    if (codes_) tr.id = codes_->match(tr.bits, 0, cfg_.code_max_erasures).id;
    if (tr.background) blob.cls = BlobClass::Background;
    blob.transmitter_id = blob.cls == BlobClass::Background ? -1 : tr.id;
  }
  tracks_.erase(std::remove_if(tracks_.begin(), tracks_.end(),
                               [this](const Track& t) {
                                 return t.missed > cfg_.track_max_missed_frames;
                               }),
                tracks_.end());
}

void Detector::pairReflections(double roll_rad, double pitch_rad) {
  const std::size_t n = blobs_.size();
  std::vector<double> az(n, 0.0), el(n, 0.0);
  if (model_)
    for (std::size_t k = 0; k < n; ++k) {
      const Eigen::Vector3d g =
          pixelToGravity(*model_, blobs_[k].row, blobs_[k].col, roll_rad, pitch_rad, cfg_.mount_pitch_rad);
      az[k] = std::atan2(g.y(), g.x());
      el[k] = std::atan2(g.z(), std::hypot(g.x(), g.y()));
    }
  // (cost, vertical separation, upper, lower)
  std::vector<std::tuple<double, double, int, int>> cand;
  for (std::size_t u = 0; u < n; ++u) {
    const Blob& bu = blobs_[u];
    if (bu.cls == BlobClass::Background) continue;
    if (codes_ && bu.transmitter_id < 0) continue;  // the direct blob must be identified
    for (std::size_t l = 0; l < n; ++l) {
      const Blob& bl = blobs_[l];
      if (l == u || bl.cls == BlobClass::Background) continue;
      if (bl.transmitter_id >= 0 && bl.transmitter_id != bu.transmitter_id) continue;
      double cost, sep;
      if (model_) {
        // Same azimuth (gravity frame), lower, and below the horizon.
        double daz = std::remainder(az[u] - az[l], 2.0 * M_PI);
        cost = std::abs(daz);
        sep = el[u] - el[l];
        if (cost > cfg_.pair_azimuth_tol_rad || sep <= 0.0 || el[l] >= 0.0) continue;
      } else {
        // Assumes zero roll and pitch: same column, lower in the image.
        cost = std::abs(bu.col - bl.col);
        sep = bl.row - bu.row;
        if (cost > cfg_.pair_col_tol_px || sep <= 0.0) continue;
      }
      cand.emplace_back(cost, sep, static_cast<int>(u), static_cast<int>(l));
    }
  }
  std::sort(cand.begin(), cand.end());
  std::vector<char> used(n, 0);
  for (const auto& [cost, sep, u, l] : cand) {
    (void)cost;
    (void)sep;
    const auto uu = static_cast<std::size_t>(u), ll = static_cast<std::size_t>(l);
    if (used[uu] || used[ll]) continue;
    used[uu] = used[ll] = 1;
    blobs_[uu].cls = BlobClass::Direct;
    blobs_[uu].partner = l;
    blobs_[ll].cls = BlobClass::Reflection;
    blobs_[ll].partner = u;
    blobs_[ll].transmitter_id = blobs_[uu].transmitter_id;
  }
  for (auto& b : blobs_) {
    if (b.cls != BlobClass::Unknown) continue;
    // Without codes every bright non-background blob is taken as a marker; with codes only an
    // identified one is.
    if (!codes_ || b.transmitter_id >= 0) b.cls = BlobClass::Direct;
  }
}

void Detector::measureExtents(const cv::Mat& mono8) {
  for (auto& b : blobs_) {
    if (b.cls != BlobClass::Reflection) continue;
    Box box{b.box.row - cfg_.extent_margin_px, b.box.col - cfg_.extent_margin_px,
            b.box.height + 2 * cfg_.extent_margin_px, b.box.width + 2 * cfg_.extent_margin_px};
    if (b.partner >= 0) {
      // Keep the direct blob out of the local box when it lies above the reflection.
      const Box& d = blobs_[static_cast<std::size_t>(b.partner)].box;
      const int top = std::min(std::max(box.row, d.bottom() + 1), b.box.row);
      box.height -= top - box.row;
      box.row = top;
    }
    measureReflectionExtent(mono8, cfg_.sigma, box, b);
  }
}

std::vector<Blob> detectSingleFrame(const cv::Mat& mono8, const DetectorConfig& config,
                                    const OcamModel* model, double roll_rad, double pitch_rad, int* capped) {
  Detector d(config, model, nullptr);
  std::vector<Blob> blobs = d.process(mono8, 0, roll_rad, pitch_rad);
  if (capped) *capped = d.cappedCount();
  return blobs;
}

}  // namespace glint::vision

#include "vision/blob.hpp"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstring>
#include <stdexcept>

namespace glint::vision {

const char* toString(BlobClass cls) {
  switch (cls) {
    case BlobClass::Direct: return "direct";
    case BlobClass::Reflection: return "reflection";
    case BlobClass::Background: return "background";
    case BlobClass::Unknown: break;
  }
  return "unknown";
}

void binarize(const cv::Mat& mono8, int threshold, cv::Mat& lit) {
  if (mono8.type() != CV_8UC1) throw std::invalid_argument("binarize: image must be mono8");
  // THRESH_BINARY sets dst = maxval where src > thresh: exactly "lit when value > threshold".
  cv::threshold(mono8, lit, threshold, 255, cv::THRESH_BINARY);
}

namespace {

// Intensity-weighted centroid of component `label` (labels of the full frame, band rows filled),
// scanning only its box. Weight w = value - threshold, an integer >= 1 for every lit pixel:
//  - subtracting the threshold removes the pedestal that every lit pixel shares. With w = value
//    the pedestal (>= threshold DN on each pixel) pulls the estimate back toward the plain mean of
//    the binary mask, whose quantisation is what limits small blobs (3-9 px) to ~0.4-0.5 px worst
//    case; the faint edge pixels just above the threshold are the noisiest and the most
//    quantised, and (value - threshold) gives them the least say.
//  - it stays strictly positive on the mask (lit means value > threshold), so the sum never
//    vanishes and a binary-valued blob (all pixels equal) gives exactly the unweighted mean.
// Sums are exact 64-bit integers relative to the box corner; one division at the end.
void weightedCentroid(const cv::Mat& mono8, const cv::Mat& labels, int label, int threshold, Blob& b) {
  std::int64_t sw = 0, swr = 0, swc = 0;
  for (int dr = 0; dr < b.box.height; ++dr) {
    const int row = b.box.row + dr;
    const std::int32_t* lab = labels.ptr<std::int32_t>(row) + b.box.col;
    const std::uint8_t* val = mono8.ptr<std::uint8_t>(row) + b.box.col;
    std::int64_t rw = 0, rwc = 0;
    for (int dc = 0; dc < b.box.width; ++dc) {
      if (lab[dc] != label) continue;
      const int w = static_cast<int>(val[dc]) - threshold;
      rw += w;
      rwc += static_cast<std::int64_t>(w) * dc;
    }
    sw += rw;
    swr += rw * dr;
    swc += rwc;
  }
  const double inv = 1.0 / static_cast<double>(sw);  // sw >= area_px >= 1
  b.row = b.box.row + static_cast<double>(swr) * inv;
  b.col = b.box.col + static_cast<double>(swc) * inv;
}

}  // namespace

void BlobExtractor::extract(const cv::Mat& mono8, int threshold, std::vector<Blob>& out,
                            int min_area_px) {
  out.clear();
  bands_.clear();
  binarize(mono8, threshold, lit_);
  // Which rows hold a lit pixel (cv::reduce is ~30x slower than this word-wise OR).
  const int rows = lit_.rows;
  row_lit_.assign(static_cast<std::size_t>(rows), 0);
  for (int r = 0; r < rows; ++r) {
    const std::uint8_t* p = lit_.ptr<std::uint8_t>(r);
    std::uint64_t acc = 0;
    int c = 0;
    for (; c + 8 <= lit_.cols; c += 8) {
      std::uint64_t w;
      std::memcpy(&w, p + c, 8);
      acc |= w;
    }
    for (; c < lit_.cols; ++c) acc |= p[c];
    row_lit_[static_cast<std::size_t>(r)] = acc != 0;
  }
  labels_.create(lit_.size(), CV_32S);  // only the bands' rows are written
  for (int r = 0; r < rows;) {
    if (!row_lit_[static_cast<std::size_t>(r)]) { ++r; continue; }
    int r1 = r;
    while (r1 + 1 < rows && row_lit_[static_cast<std::size_t>(r1 + 1)]) ++r1;
    const cv::Rect roi(0, r, lit_.cols, r1 - r + 1);
    cv::Mat band_labels = labels_(roi);  // written in place: size and type match
    const int n = cv::connectedComponentsWithStats(lit_(roi), band_labels, stats_, centroids_, 8,
                                                   CV_32S, cv::CCL_GRANA);
    Band band{r, r1 - r + 1, std::vector<int>(static_cast<std::size_t>(n), -1)};
    for (int label = 1; label < n; ++label) {
      const int* s = stats_.ptr<int>(label);
      if (s[cv::CC_STAT_AREA] < min_area_px) continue;
      Blob b;
      b.area_px = s[cv::CC_STAT_AREA];
      b.box = {s[cv::CC_STAT_TOP] + r, s[cv::CC_STAT_LEFT], s[cv::CC_STAT_HEIGHT], s[cv::CC_STAT_WIDTH]};
      weightedCentroid(mono8, labels_, label, threshold, b);
      band.label_to_blob[static_cast<std::size_t>(label)] = static_cast<int>(out.size());
      out.push_back(b);
    }
    bands_.push_back(std::move(band));
    r = r1 + 1;
  }
}

int BlobExtractor::blobAt(int row, int col) const {
  if (row < 0 || col < 0 || row >= labels_.rows || col >= labels_.cols) return -1;
  for (const Band& b : bands_) {
    if (row < b.row0) return -1;
    if (row >= b.row0 + b.rows) continue;
    const int label = labels_.at<int>(row, col);
    return label > 0 ? b.label_to_blob[static_cast<std::size_t>(label)] : -1;
  }
  return -1;
}

std::vector<Blob> findBlobs(const cv::Mat& mono8, int threshold, int min_area_px) {
  BlobExtractor ex;
  std::vector<Blob> out;
  ex.extract(mono8, threshold, out, min_area_px);
  return out;
}

bool measureReflectionExtent(const cv::Mat& mono8, int sigma, const Box& local_box, Blob& blob) {
  const int r0 = std::max(0, local_box.row), c0 = std::max(0, local_box.col);
  const int r1 = std::min(mono8.rows - 1, local_box.bottom());
  const int c1 = std::min(mono8.cols - 1, local_box.right());
  // Ties (several pixels equally far along one axis) go to the one nearest the other axis, so
  // p_v sits on the blob's vertical through the centroid and p_h on its horizontal.
  double best_v = -1.0, best_v_off = 0.0, best_h = -1.0, best_h_off = 0.0;
  int pv_r = -1, pv_c = -1, ph_r = -1, ph_c = -1;
  for (int r = r0; r <= r1; ++r) {
    const std::uint8_t* p = mono8.ptr<std::uint8_t>(r);
    const double dv = std::abs(r - blob.row);
    for (int c = c0; c <= c1; ++c) {
      if (p[c] <= sigma) continue;
      const double dh = std::abs(c - blob.col);
      if (dv > best_v || (dv == best_v && dh < best_v_off)) {
        best_v = dv;
        best_v_off = dh;
        pv_r = r;
        pv_c = c;
      }
      if (dh > best_h || (dh == best_h && dv < best_h_off)) {
        best_h = dh;
        best_h_off = dv;
        ph_r = r;
        ph_c = c;
      }
    }
  }
  if (pv_r < 0) return false;
  blob.pv_row = pv_r;
  blob.pv_col = pv_c;
  blob.ph_row = ph_r;
  blob.ph_col = ph_c;
  blob.extent_v_px = best_v;
  blob.extent_h_px = best_h;
  return true;
}

}  // namespace glint::vision

// Blobs: bright connected regions of a mono8 UV image. Pixels are (row, col), 0-based, rows
// pointing down (pixel centres at integers, the convention OCamCalib uses too); a centroid is
// the mean of its lit pixels' indices weighted by (value - threshold), see blob.cpp.
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

namespace glint::vision {

// Values match glint::blob_t::CLASS_*.
enum class BlobClass : std::int8_t { Unknown = 0, Direct = 1, Reflection = 2, Background = 3 };
const char* toString(BlobClass cls);  // "unknown", "direct", "reflection", "background"

struct Box {
  int row = 0, col = 0;        // top-left
  int height = 0, width = 0;
  int bottom() const { return row + height - 1; }  // last row inside
  int right() const { return col + width - 1; }
};

struct Blob {
  double row = 0.0, col = 0.0;  // centroid, px, weighted by (value - threshold)
  int area_px = 0;              // lit pixels
  Box box;
  BlobClass cls = BlobClass::Unknown;
  int transmitter_id = -1;      // from the blink code, -1 unknown
  double extent_v_px = 0.0;     // reflections: |p_v.row - row|, 0 if not measured
  double extent_h_px = 0.0;     // reflections: |p_h.col - col|
  // Reflections: the farthest pixels above sigma vertically (p_v) and horizontally (p_h);
  // -1 if not measured. These are what the reflection estimator's Eqs. 7-8 take.
  int pv_row = -1, pv_col = -1, ph_row = -1, ph_col = -1;
  int partner = -1;             // index of the paired direct/reflection blob in the frame, -1 none
};

// Static binarization: lit (255) where value > threshold, else 0. mono8 in, mono8 out.
void binarize(const cv::Mat& mono8, int threshold, cv::Mat& lit);

// Connected components of the binarized image (cv::connectedComponentsWithStats, CCL_GRANA,
// 8-connectivity). Components cannot cross a row without lit pixels, so the labelling runs on
// each band of consecutive lit rows separately: same result, and a frame of a few small LEDs
// costs a fraction of a full-frame pass. Keeps its buffers between calls, so one extractor per
// camera thread.
class BlobExtractor {
 public:
  // Blobs with area >= min_area_px, band by band from the top (OpenCV's label order inside a band).
  void extract(const cv::Mat& mono8, int threshold, std::vector<Blob>& out, int min_area_px = 1);
  const cv::Mat& lit() const { return lit_; }
  // Index in the last output of the blob that holds pixel (row, col), -1 if none (dark, or
  // below min_area_px). Valid until the next call.
  int blobAt(int row, int col) const;

 private:
  struct Band {
    int row0, rows;
    std::vector<int> label_to_blob;  // band-local label -> output index, -1 filtered
  };
  cv::Mat lit_, labels_, stats_, centroids_;
  std::vector<std::uint8_t> row_lit_;
  std::vector<Band> bands_;
};

std::vector<Blob> findBlobs(const cv::Mat& mono8, int threshold, int min_area_px = 1);

// p_v, p_h of paper 000 (Sec. III): inside `local_box` (clipped to the image), the pixels with
// value > sigma farthest from the blob's centroid along rows (p_v) and along columns (p_h).
// Fills the blob's pv_*, ph_*, extent_*; returns false (fields untouched) if no pixel exceeds sigma.
bool measureReflectionExtent(const cv::Mat& mono8, int sigma, const Box& local_box, Blob& blob);

}  // namespace glint::vision

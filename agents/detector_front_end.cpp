#include "agents/detector_front_end.hpp"

#include <algorithm>
#include <memory>

namespace glint::agents {

const vision::CodeSet& swarmCodeSet() {
  static const vision::CodeSet codes = vision::CodeSet::generate(8, 2, 8, 3, 3);
  return codes;
}

DetectorFrontEnd::DetectorFrontEnd(int observer_id, const CameraDescription& camera, bool keep_images)
    : observer_id_(observer_id),
      camera_id_(camera.camera_id),
      threshold_(camera.detector.threshold),
      keep_images_(keep_images),
      model_(camera.model),
      detector_(std::make_unique<vision::Detector>(camera.detector, &model_, &swarmCodeSet())) {}

DetectorFrontEnd::~DetectorFrontEnd() = default;

image_t toImageMessage(const cv::Mat& mono8, std::int64_t utime, int sender_id, int camera_id) {
  image_t img{};
  img.utime = utime;
  img.sender_id = sender_id;
  img.camera_id = camera_id;
  img.width_px = mono8.cols;
  img.height_px = mono8.rows;
  img.row_stride_bytes = mono8.cols;
  img.pixel_format = image_t::FORMAT_MONO8;
  img.size_bytes = mono8.rows * mono8.cols;
  img.data.resize(static_cast<std::size_t>(img.size_bytes));
  for (int r = 0; r < mono8.rows; ++r)
    std::copy(mono8.ptr<uint8_t>(r), mono8.ptr<uint8_t>(r) + mono8.cols,
              img.data.begin() + static_cast<std::ptrdiff_t>(r) * mono8.cols);
  return img;
}

CameraFrame DetectorFrontEnd::process(const CameraImage& frame) {
  const auto& blobs = detector_->process(frame.image, frame.frame_index, frame.roll_rad, frame.pitch_rad);
  ++frames_;
  CameraFrame f;
  f.capped_blobs = detector_->cappedCount();
  blob_observation_t& m = f.blobs;
  m.utime = frame.utime;
  m.sender_id = observer_id_;
  m.camera_id = camera_id_;
  m.image_height_px = frame.image.rows;
  m.image_width_px = frame.image.cols;
  m.threshold = threshold_;
  m.height_m = frame.height_m;
  m.roll_rad = frame.roll_rad;
  m.pitch_rad = frame.pitch_rad;
  for (const auto& bl : blobs) {
    blob_t x{};
    x.row_px = bl.row;
    x.col_px = bl.col;
    x.area_px = bl.area_px;
    x.box_row_px = bl.box.row;
    x.box_col_px = bl.box.col;
    x.box_height_px = bl.box.height;
    x.box_width_px = bl.box.width;
    x.blob_class = static_cast<int8_t>(bl.cls);
    x.transmitter_id = bl.transmitter_id;
    x.extent_v_px = bl.extent_v_px;
    x.extent_h_px = bl.extent_h_px;
    m.blobs.push_back(x);
  }
  m.num_blobs = static_cast<int32_t>(m.blobs.size());
  if (keep_images_) f.image = toImageMessage(frame.image, frame.utime, observer_id_, camera_id_);
  return f;
}

}  // namespace glint::agents

#include "agents/camera_front_end.hpp"

#include <cmath>
#include <stdexcept>

namespace glint::agents {

const vision::CodeSet& swarmCodeSet() {
  static const vision::CodeSet codes = vision::CodeSet::generate(8, 2, 8, 3, 3);
  return codes;
}

sim::SurfaceConfig surfaceByName(const std::string& name) {
  if (name == "floor-pvc") return sim::SurfaceConfig::floorPvc();
  if (name == "floor-tiles") return sim::SurfaceConfig::floorTiles();
  if (name == "water-calm") return sim::SurfaceConfig::waterCalm();
  if (name == "water-rough") return sim::SurfaceConfig::waterRough();
  if (name == "none") return sim::SurfaceConfig::none();
  throw std::invalid_argument("unknown surface '" + name + "'");
}

sim::MarkerLayout markersByName(const std::string& name, double spacing_m, double intensity_scale) {
  sim::MarkerLayout m;
  if (name == "compact") m = sim::MarkerLayout::compactArray();
  else if (name == "arms") m = sim::MarkerLayout::arms(4, spacing_m);
  else throw std::invalid_argument("unknown marker layout '" + name + "'");
  for (auto& led : m.leds) led.intensity_scale *= intensity_scale;
  return m;
}

namespace {

sim::TruthEvent toTruthEvent(const truth_t& msg) {
  sim::TruthEvent e;
  e.utime = msg.utime;
  for (int k = 0; k < msg.num_agents; ++k) {
    sim::AgentTruth a;
    a.id = msg.agent_id[k];
    a.position_m = Eigen::Vector3d(msg.position_m[k][0], msg.position_m[k][1], msg.position_m[k][2]);
    a.vel_mps = Eigen::Vector3d(msg.vel_mps[k][0], msg.vel_mps[k][1], msg.vel_mps[k][2]);
    a.yaw_rad = msg.yaw_rad[k];
    a.frame_yaw_offset_rad = msg.frame_yaw_rad[k];
    e.agents.push_back(a);
  }
  return e;
}

double lerpAngle(double a, double b, double u) {
  const double d = std::remainder(b - a, 2.0 * M_PI);
  return a + u * d;
}

}  // namespace

CameraFrontEnd::CameraFrontEnd(const vision::OcamModel& model, CameraFrontEndConfig config)
    : model_(model), cfg_(std::move(config)) {
  renderer_ = std::make_unique<sim::CameraRenderer>(model_, cfg_.render, &swarmCodeSet());
  detector_ = std::make_unique<vision::Detector>(cfg_.detector, &model_, &swarmCodeSet());
}

CameraFrontEnd::~CameraFrontEnd() = default;

std::int64_t CameraFrontEnd::frameUtime(std::int64_t k) const {
  return static_cast<std::int64_t>(std::llround(static_cast<double>(k) * 1e6 / cfg_.render.frame_rate_hz));
}

std::string CameraFrontEnd::addOdometry(const odometry_t& odom) {
  if (odom.sender_id != cfg_.observer_id) return {};
  if (!std::isfinite(odom.height_m) || !std::isfinite(odom.roll_rad) || !std::isfinite(odom.pitch_rad))
    return "odometry height/attitude not finite";
  if (!odom_.empty() && odom.utime <= odom_.back().utime) return "odometry out of order";
  odom_.push_back(odom);
  while (odom_.size() > 64) odom_.pop_front();
  return {};
}

std::string CameraFrontEnd::addTruth(const truth_t& msg, std::vector<CameraFrame>* out) {
  if (msg.num_agents < 0 || static_cast<int>(msg.agent_id.size()) != msg.num_agents) return "truth arrays malformed";
  if (last_truth_ && msg.utime <= last_truth_->utime) return "truth out of order";
  sim::TruthEvent e = toTruthEvent(msg);
  for (const auto& a : e.agents)
    if (!a.position_m.allFinite() || !std::isfinite(a.yaw_rad)) return "truth not finite";
  bool has_self = false;
  for (const auto& a : e.agents) has_self |= a.id == cfg_.observer_id;
  if (!has_self) return "truth lacks the observer";
  prev_truth_ = std::move(last_truth_);
  last_truth_ = std::move(e);
  if (!prev_truth_) {
    // First sample: start at the first frame at or after it.
    next_frame_ = static_cast<std::int64_t>(std::ceil(last_truth_->utime * 1e-6 * cfg_.render.frame_rate_hz - 1e-9));
    if (frameUtime(next_frame_) == last_truth_->utime) renderFrame(next_frame_++, out);
    return {};
  }
  const bool gap = (last_truth_->utime - prev_truth_->utime) * 1e-6 > cfg_.max_truth_gap_s;
  while (frameUtime(next_frame_) <= last_truth_->utime) {
    if (gap) {
      ++frames_dropped_;
      ++next_frame_;
      continue;
    }
    renderFrame(next_frame_++, out);
  }
  return {};
}

void CameraFrontEnd::renderFrame(std::int64_t k, std::vector<CameraFrame>* out) {
  const std::int64_t t_us = frameUtime(k);
  // Truth interpolated to the exposure time (world frame).
  const sim::TruthEvent& b = *last_truth_;
  const sim::TruthEvent& a = prev_truth_ ? *prev_truth_ : b;
  const double span = static_cast<double>(b.utime - a.utime);
  const double u = span > 0 ? std::clamp((t_us - a.utime) / span, 0.0, 1.0) : 1.0;
  sim::TruthEvent at;
  at.utime = t_us;
  for (const auto& tb : b.agents) {
    sim::AgentTruth x = tb;
    for (const auto& ta : a.agents) {
      if (ta.id != tb.id) continue;
      x.position_m = ta.position_m + u * (tb.position_m - ta.position_m);
      x.vel_mps = ta.vel_mps + u * (tb.vel_mps - ta.vel_mps);
      x.yaw_rad = lerpAngle(ta.yaw_rad, tb.yaw_rad, u);
    }
    at.agents.push_back(x);
  }
  // Own odometry at exposure: the two samples around t (or the latest one before it).
  const odometry_t* o0 = nullptr;
  const odometry_t* o1 = nullptr;
  for (const auto& o : odom_) {
    if (o.utime <= t_us) o0 = &o;
    else if (!o1) o1 = &o;
  }
  if (!o0 && o1) o0 = o1;
  if (!o0 || std::abs(t_us - o0->utime) * 1e-6 > cfg_.max_odometry_age_s) {
    ++frames_dropped_;  // height above the surface unknown: no usable frame
    return;
  }
  double height_m = o0->height_m, roll_rad = o0->roll_rad, pitch_rad = o0->pitch_rad;
  if (o1 && o1 != o0 && o1->utime > o0->utime) {
    const double v = static_cast<double>(t_us - o0->utime) / static_cast<double>(o1->utime - o0->utime);
    height_m += v * (o1->height_m - o0->height_m);
    roll_rad += v * (o1->roll_rad - o0->roll_rad);
    pitch_rad += v * (o1->pitch_rad - o0->pitch_rad);
  }
  const sim::AgentTruth* self = nullptr;
  for (const auto& x : at.agents)
    if (x.id == cfg_.observer_id) self = &x;
  const sim::BodyPose observer = sim::poseFromTruth(*self, roll_rad, pitch_rad);
  const auto transmitters = sim::transmittersFromTruth(at, cfg_.observer_id);
  renderer_->render(observer, transmitters, k, frame_);
  const auto& blobs = detector_->process(frame_.image, k, roll_rad, pitch_rad);
  ++frames_rendered_;

  CameraFrame f;
  blob_observation_t& m = f.blobs;
  m.utime = t_us;
  m.sender_id = cfg_.observer_id;
  m.camera_id = cfg_.camera_id;
  m.image_height_px = frame_.image.rows;
  m.image_width_px = frame_.image.cols;
  m.threshold = cfg_.detector.threshold;
  m.height_m = height_m;
  m.roll_rad = roll_rad;
  m.pitch_rad = pitch_rad;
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
  if (cfg_.keep_images) {
    image_t img{};
    img.utime = t_us;
    img.sender_id = cfg_.observer_id;
    img.camera_id = cfg_.camera_id;
    img.width_px = frame_.image.cols;
    img.height_px = frame_.image.rows;
    img.row_stride_bytes = frame_.image.cols;
    img.pixel_format = image_t::FORMAT_MONO8;
    img.size_bytes = frame_.image.rows * frame_.image.cols;
    img.data.resize(static_cast<std::size_t>(img.size_bytes));
    for (int r = 0; r < frame_.image.rows; ++r)
      std::copy(frame_.image.ptr<uint8_t>(r), frame_.image.ptr<uint8_t>(r) + frame_.image.cols,
                img.data.begin() + static_cast<std::ptrdiff_t>(r) * frame_.image.cols);
    f.image = std::move(img);
  }
  f.truth_spots = frame_.spots;
  out->push_back(std::move(f));
}

}  // namespace glint::agents

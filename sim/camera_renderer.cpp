#include "sim/camera_renderer.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <stdexcept>

#include "geometry/rotation.hpp"
#include "vision/camera_frames.hpp"

namespace glint::sim {

namespace {

// A stateless hash for per-frame noise offsets and per-id phases: a frame depends on its index
// only, never on the order frames were rendered in.
using geometry::splitmix64;

Eigen::Vector2d slopeToward(const Eigen::Vector3d& led_m, const Eigen::Vector3d& cam_m,
                            const Eigen::Vector2d& q_m) {
  // Facet slope (dz/dx, dz/dy) at surface point q that mirrors the LED into the camera: the
  // facet normal is the half vector of the unit directions to both.
  const Eigen::Vector3d q(q_m.x(), q_m.y(), 0.0);
  const Eigen::Vector3d h = (led_m - q).normalized() + (cam_m - q).normalized();
  return {-h.x() / h.z(), -h.y() / h.z()};
}

}  // namespace

const char* toString(SpotKind kind) {
  switch (kind) {
    case SpotKind::Led: return "led";
    case SpotKind::Reflection: return "reflection";
    case SpotKind::Lamp: return "lamp";
    case SpotKind::LampReflection: return "lamp_reflection";
    case SpotKind::Sun: return "sun";
  }
  return "unknown";
}

// ---- presets -------------------------------------------------------------------------------

MarkerLayout MarkerLayout::compactArray(int num_leds) {
  MarkerLayout m;
  LedMarker led;
  led.intensity_scale = std::max(1, num_leds);
  m.leds.push_back(led);
  return m;
}

MarkerLayout MarkerLayout::arms(int num_arms, double spacing_m, double height_m, bool isotropic) {
  MarkerLayout m;
  const int n = std::max(1, num_arms);
  // Adjacent tips spacing_m apart on a circle: radius = spacing / (2 sin(pi / n)).
  const double radius_m = n == 1 ? 0.0 : spacing_m / (2.0 * std::sin(M_PI / n));
  for (int k = 0; k < n; ++k) {
    const double a = M_PI / n + 2.0 * M_PI * k / n;
    LedMarker led;
    led.position_body_m = {radius_m * std::cos(a), radius_m * std::sin(a), height_m};
    if (!isotropic) led.axis_body = {std::cos(a), std::sin(a), 0.0};
    m.leds.push_back(led);
  }
  return m;
}

SurfaceConfig SurfaceConfig::floorPvc() {
  SurfaceConfig s;
  s.refractive_index = 1.54;
  s.slope_sigma_rad = 0.004;
  return s;
}

SurfaceConfig SurfaceConfig::floorTiles() {
  SurfaceConfig s;
  s.refractive_index = 1.5;
  s.slope_sigma_rad = 0.002;
  return s;
}

SurfaceConfig SurfaceConfig::waterCalm() {
  SurfaceConfig s;
  s.refractive_index = 1.33;
  s.slope_sigma_rad = 0.01;
  s.waves = {{0.005, 4.0, 0.3, 0.8}, {0.003, 1.5, 1.9, 0.5}};
  return s;
}

SurfaceConfig SurfaceConfig::waterRough() {
  SurfaceConfig s;
  s.refractive_index = 1.33;
  s.slope_sigma_rad = 0.03;
  s.waves = {{0.02, 3.0, 0.2, 1.5}, {0.012, 1.2, 1.1, 1.0}, {0.008, 0.6, -0.7, 0.7}};
  return s;
}

SurfaceConfig SurfaceConfig::none() {
  SurfaceConfig s;
  s.reflective = false;
  return s;
}

// ---- free functions ------------------------------------------------------------------------

double uvdarIntensity(double distance_m, double cos_angle) {
  const double d = distance_m + 0.0154;
  return std::max(0.0, cos_angle) * (1.34 + 31.47 / (d * d));
}

Eigen::Matrix3d worldFromBody(double yaw_rad, double roll_rad, double pitch_rad) {
  return (Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch_rad, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

BodyPose poseFromTruth(const AgentTruth& truth, double roll_rad, double pitch_rad) {
  BodyPose p;
  p.position_m = truth.position_m;
  p.yaw_rad = truth.yaw_rad;
  p.roll_rad = roll_rad;
  p.pitch_rad = pitch_rad;
  return p;
}

std::vector<TransmitterState> transmittersFromTruth(const TruthEvent& truth, int observer_id) {
  std::vector<TransmitterState> out;
  for (const auto& a : truth.agents) {
    if (a.id == observer_id) continue;
    TransmitterState t;
    t.id = a.id;
    t.pose = poseFromTruth(a);
    out.push_back(t);
  }
  return out;
}

// ---- renderer ------------------------------------------------------------------------------

struct CameraRenderer::Source {
  SpotKind kind = SpotKind::Led;
  SpotKind reflection_kind = SpotKind::Reflection;
  int id = -1, led = -1;
  bool lit = true, reflect = true;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  // world
  Eigen::Vector3d axis = Eigen::Vector3d::Zero();        // world, zero: isotropic
  double intensity_scale = 1.0;
};

CameraRenderer::CameraRenderer(const vision::OcamModel& model, CameraRenderConfig config,
                               const vision::CodeSet* codes)
    : model_(model), cfg_(std::move(config)), codes_(codes && codes->size() > 0 ? codes : nullptr) {
  height_ = model_.height();
  width_ = model_.width();
  if (height_ <= 0 || width_ <= 0) throw std::invalid_argument("CameraRenderer: calibration without image size");
  if (!(cfg_.frame_rate_hz > 0.0) || !(cfg_.psf_sigma_px > 0.0) || !(cfg_.exposure_ms >= 0.0) ||
      !(cfg_.led_gain_dn_per_ms >= 0.0) || !(cfg_.read_noise_dn >= 0.0) ||
      !(cfg_.max_glint_sigma_px > 0.0) || !(cfg_.min_render_dn > 0.0) ||
      !(cfg_.surface.slope_sigma_rad >= 0.0) || !(cfg_.surface.refractive_index >= 1.0))
    throw std::invalid_argument("CameraRenderer: invalid config value");

  // Image circle: rays within fov_half_angle of the optical axis (model -Z).
  mask_.create(height_, width_, CV_8UC1);
  const double cos_fov = std::cos(cfg_.fov_half_angle_rad);
  for (int r = 0; r < height_; ++r) {
    auto* m = mask_.ptr<std::uint8_t>(r);
    for (int c = 0; c < width_; ++c) {
      const Eigen::Vector3d v = model_.cam2world(r, c);
      m[c] = (-v.z() / v.norm() >= cos_fov) ? 255 : 0;
    }
  }

  // Noise pattern: dark level + Gaussian read noise, with slack for the per-frame shift.
  const std::size_t n = static_cast<std::size_t>(height_) * static_cast<std::size_t>(width_);
  noise_slack_ = static_cast<std::size_t>(width_) * 64 + 17;
  noise_.resize(n + noise_slack_);
  std::mt19937_64 rng(splitmix64(cfg_.seed ^ 0x6E6F697365ULL));
  std::normal_distribution<double> normal(0.0, 1.0);
  for (auto& v : noise_) {
    const double x = cfg_.dark_level_dn + cfg_.read_noise_dn * normal(rng);
    v = static_cast<std::uint8_t>(std::clamp(std::lround(x), 0L, 255L));
  }
  std::mt19937_64 wrng(splitmix64(cfg_.seed ^ 0x7761766573ULL));
  std::uniform_real_distribution<double> uni(0.0, 2.0 * M_PI);
  for (std::size_t k = 0; k < cfg_.surface.waves.size(); ++k) wave_phase_.push_back(uni(wrng));
  acc_ = cv::Mat::zeros(height_, width_, CV_32FC1);
}

Eigen::Matrix3d CameraRenderer::cameraFromWorld(const BodyPose& o) const {
  const Eigen::Matrix3d world_from_cam =
      worldFromBody(o.yaw_rad, o.roll_rad, o.pitch_rad) *
      Eigen::AngleAxisd(cfg_.mount_pitch_rad, Eigen::Vector3d::UnitY()).toRotationMatrix();
  return world_from_cam.transpose();
}

bool CameraRenderer::pixelOf(const Eigen::Matrix3d& cam_from_world, const Eigen::Vector3d& dir_world,
                             Eigen::Vector2d& px) const {
  const Eigen::Vector3d v = cam_from_world * dir_world;  // camera frame (FLU-like)
  const double n = v.norm();
  if (!(n > 0.0) || v.x() < n * std::cos(cfg_.fov_half_angle_rad)) return false;
  px = model_.world2cam(vision::bodyToModel(v));
  if (!(px.x() >= 0.0 && px.x() <= height_ - 1 && px.y() >= 0.0 && px.y() <= width_ - 1)) return false;
  const int r = static_cast<int>(std::lround(px.x())), c = static_cast<int>(std::lround(px.y()));
  return mask_.at<std::uint8_t>(r, c) != 0;
}

std::optional<Eigen::Vector2d> CameraRenderer::project(const BodyPose& observer,
                                                       const Eigen::Vector3d& point_m) const {
  Eigen::Vector2d px;
  if (!pixelOf(cameraFromWorld(observer), point_m - observer.position_m, px)) return std::nullopt;
  return px;
}

int CameraRenderer::codePhase(int transmitter_id) const {
  if (!codes_) return 0;
  const std::uint64_t h = splitmix64(cfg_.seed * 0x2545F4914F6CDD1DULL + static_cast<std::uint64_t>(transmitter_id));
  return static_cast<int>(h % static_cast<std::uint64_t>(codes_->length()));
}

bool CameraRenderer::blinkBit(int transmitter_id, int code_phase, std::int64_t frame_index) const {
  if (!codes_) return true;
  const int n = static_cast<int>(codes_->size());
  const auto& code = codes_->code(((transmitter_id % n) + n) % n);
  const std::int64_t p = codes_->length();
  const std::int64_t phase = code_phase >= 0 ? code_phase : codePhase(transmitter_id);
  const std::int64_t i = (((frame_index + phase) % p) + p) % p;
  return code[static_cast<std::size_t>(i)] != 0;
}

Eigen::Vector2d CameraRenderer::waveSlope(const Eigen::Vector2d& q_m, double time_s) const {
  Eigen::Vector2d s = Eigen::Vector2d::Zero();
  for (std::size_t k = 0; k < cfg_.surface.waves.size(); ++k) {
    const SurfaceWave& w = cfg_.surface.waves[k];
    const Eigen::Vector2d dir(std::cos(w.direction_rad), std::sin(w.direction_rad));
    const double arg = 2.0 * M_PI * (dir.dot(q_m) - w.speed_mps * time_s) / w.wavelength_m + wave_phase_[k];
    s += w.slope_amplitude_rad * std::cos(arg) * dir;
  }
  return s;
}

void CameraRenderer::addGaussian(const Eigen::Vector2d& c, const Eigen::Matrix2d& cov, double energy) {
  const double det = cov.determinant();
  if (!(energy > 0.0) || !(det > 0.0)) return;
  const double peak = energy / (2.0 * M_PI * std::sqrt(det));
  if (peak <= cfg_.min_render_dn) return;
  const double k = std::sqrt(2.0 * std::log(peak / cfg_.min_render_dn));
  const double hr = std::min(k * std::sqrt(cov(0, 0)), 4.0 * cfg_.max_glint_sigma_px);
  const double hc = std::min(k * std::sqrt(cov(1, 1)), 4.0 * cfg_.max_glint_sigma_px);
  const int r0 = std::max(0, static_cast<int>(std::floor(c.x() - hr)));
  const int r1 = std::min(height_ - 1, static_cast<int>(std::ceil(c.x() + hr)));
  const int c0 = std::max(0, static_cast<int>(std::floor(c.y() - hc)));
  const int c1 = std::min(width_ - 1, static_cast<int>(std::ceil(c.y() + hc)));
  if (r0 > r1 || c0 > c1) return;
  const Eigen::Matrix2d inv = cov.inverse();
  const float a = static_cast<float>(-0.5 * inv(0, 0)), b = static_cast<float>(-inv(0, 1)),
              d = static_cast<float>(-0.5 * inv(1, 1));
  const float pk = static_cast<float>(peak);
  for (int r = r0; r <= r1; ++r) {
    float* row = acc_.ptr<float>(r);
    const float dr = static_cast<float>(r - c.x());
    const float base = a * dr * dr;
    const float lin = b * dr;
    for (int col = c0; col <= c1; ++col) {
      const float dc = static_cast<float>(col - c.y());
      row[col] += pk * std::exp(base + (lin + d * dc) * dc);
    }
  }
  patches_.emplace_back(c0, r0, c1 - c0 + 1, r1 - r0 + 1);
}

void CameraRenderer::addSun(const Eigen::Vector2d& c) {
  const double R = cfg_.sun.radius_px, h = std::max(0.5, cfg_.sun.halo_px);
  const double peak = 4000.0;
  const double ext = R + h * std::sqrt(2.0 * std::log(peak / cfg_.min_render_dn));
  const int r0 = std::max(0, static_cast<int>(std::floor(c.x() - ext)));
  const int r1 = std::min(height_ - 1, static_cast<int>(std::ceil(c.x() + ext)));
  const int c0 = std::max(0, static_cast<int>(std::floor(c.y() - ext)));
  const int c1 = std::min(width_ - 1, static_cast<int>(std::ceil(c.y() + ext)));
  if (r0 > r1 || c0 > c1) return;
  for (int r = r0; r <= r1; ++r) {
    float* row = acc_.ptr<float>(r);
    for (int col = c0; col <= c1; ++col) {
      const double d = std::hypot(r - c.x(), col - c.y()) - R;
      row[col] += static_cast<float>(d <= 0.0 ? peak : peak * std::exp(-0.5 * d * d / (h * h)));
    }
  }
  patches_.emplace_back(c0, r0, c1 - c0 + 1, r1 - r0 + 1);
}

void CameraRenderer::renderSource(const Source& s, const BodyPose& observer,
                                  const Eigen::Matrix3d& cam_from_world, double time_s,
                                  RenderedFrame& out) {
  const Eigen::Vector3d& C = observer.position_m;
  const Eigen::Vector3d& P = s.position_m;
  const double gain = cfg_.led_gain_dn_per_ms * cfg_.exposure_ms;
  const double psf2 = cfg_.psf_sigma_px * cfg_.psf_sigma_px;
  auto emission = [&](const Eigen::Vector3d& toward) {  // cos factor from the LED towards a point
    if (s.axis.squaredNorm() == 0.0) return 1.0;
    const Eigen::Vector3d d = toward - P;
    const double n = d.norm();
    return n > 0.0 ? s.axis.dot(d) / n : 0.0;
  };

  // Direct image.
  Eigen::Vector2d px;
  const Eigen::Vector3d to_led = P - C;
  if (pixelOf(cam_from_world, to_led, px)) {
    const double d = to_led.norm();
    const double I = s.intensity_scale * uvdarIntensity(d, emission(C));
    const double radius = cfg_.led_radius_scale * std::sqrt(I / M_PI);
    const double var = psf2 + 0.25 * radius * radius;
    const double energy = gain * I;
    RenderedSpot spot;
    spot.kind = s.kind;
    spot.transmitter_id = s.id;
    spot.led = s.led;
    spot.lit = s.lit;
    spot.row_px = spot.specular_row_px = px.x();
    spot.col_px = spot.specular_col_px = px.y();
    spot.energy_dn = energy;
    spot.peak_dn = energy / (2.0 * M_PI * var);
    spot.sigma_major_px = spot.sigma_minor_px = std::sqrt(var);
    spot.range_m = d;
    spot.point_m = P;
    out.spots.push_back(spot);
    if (s.lit) addGaussian(px, Eigen::Matrix2d::Identity() * var, energy);
  }

  // Reflection on z = 0.
  if (!s.reflect || !cfg_.surface.reflective || !(C.z() > 0.0) || !(P.z() > 0.0)) return;
  const Eigen::Vector2d Cxy = C.head<2>(), Pxy = P.head<2>();
  const Eigen::Vector2d q0 = Cxy + (Pxy - Cxy) * (C.z() / (C.z() + P.z()));  // specular point
  const Eigen::Vector3d q03(q0.x(), q0.y(), 0.0);
  const double path_m = (P - q03).norm() + (C - q03).norm();
  const double step_m = 1e-4 * std::max(0.1, path_m);
  Eigen::Matrix2d Js, Ju;
  Eigen::Vector2d spec_px;
  if (!pixelOf(cam_from_world, q03 - C, spec_px)) {
    // The flat-mirror point is out of view; a wave-shifted glint may not be, but it is rare
    // enough to skip (its centre must be in view to be listed anyway).
    return;
  }
  for (int k = 0; k < 2; ++k) {
    Eigen::Vector2d e = Eigen::Vector2d::Zero();
    e[k] = step_m;
    Js.col(k) = (slopeToward(P, C, q0 + e) - slopeToward(P, C, q0 - e)) / (2.0 * step_m);
    Eigen::Vector2d pa, pb;
    const Eigen::Vector3d e3(e.x(), e.y(), 0.0);
    if (!pixelOf(cam_from_world, q03 + e3 - C, pa) || !pixelOf(cam_from_world, q03 - e3 - C, pb)) return;
    Ju.col(k) = (pa - pb) / (2.0 * step_m);
  }
  if (!(std::abs(Js.determinant()) > 1e-12)) return;
  const Eigen::Matrix2d Js_inv = Js.inverse();
  // Glint centre: where the facets' mean (wave) slope mirrors the LED into the camera.
  Eigen::Vector2d qc = q0;
  if (!cfg_.surface.waves.empty()) qc = q0 + Js_inv * waveSlope(q0, time_s);
  Eigen::Vector2d centre_px = spec_px;
  if (qc != q0 && !pixelOf(cam_from_world, Eigen::Vector3d(qc.x(), qc.y(), 0.0) - C, centre_px)) return;

  const Eigen::Vector3d v = (C - q03).normalized();
  const double incidence = std::acos(std::clamp(v.z(), -1.0, 1.0));
  const double R = fresnelReflectance(incidence, 1.0, cfg_.surface.refractive_index);
  const double I = s.intensity_scale * uvdarIntensity(path_m, emission(q03));
  const double radius = cfg_.led_radius_scale * std::sqrt(I / M_PI);
  const double sig_s = cfg_.surface.slope_sigma_rad;
  const Eigen::Matrix2d J = Ju * Js_inv;
  Eigen::Matrix2d cov = sig_s * sig_s * J * J.transpose() +
                        Eigen::Matrix2d::Identity() * (psf2 + 0.25 * radius * radius);
  double energy = gain * R * I;
  // Cap the glint's extent, keeping its peak density.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
  Eigen::Vector2d ev = eig.eigenvalues();
  const double cap2 = cfg_.max_glint_sigma_px * cfg_.max_glint_sigma_px;
  const double det0 = ev[0] * ev[1];
  if (ev[1] > cap2) {
    ev = ev.cwiseMin(cap2);
    cov = eig.eigenvectors() * ev.asDiagonal() * eig.eigenvectors().transpose();
    energy *= std::sqrt(ev[0] * ev[1] / det0);
  }
  RenderedSpot spot;
  spot.kind = s.reflection_kind;
  spot.transmitter_id = s.id;
  spot.led = s.led;
  spot.lit = s.lit;
  spot.row_px = centre_px.x();
  spot.col_px = centre_px.y();
  spot.specular_row_px = spec_px.x();
  spot.specular_col_px = spec_px.y();
  spot.energy_dn = gain * R * I;
  spot.peak_dn = energy / (2.0 * M_PI * std::sqrt(ev[0] * ev[1]));
  spot.sigma_major_px = std::sqrt(ev[1]);
  spot.sigma_minor_px = std::sqrt(ev[0]);
  const Eigen::Vector2d major = eig.eigenvectors().col(1);
  spot.major_angle_rad = std::atan2(major.y(), major.x());
  spot.fresnel = R;
  spot.incidence_rad = incidence;
  spot.range_m = path_m;
  spot.point_m = Eigen::Vector3d(qc.x(), qc.y(), 0.0);
  out.spots.push_back(spot);
  if (s.lit) addGaussian(centre_px, cov, energy);
}

void CameraRenderer::render(const BodyPose& observer, const std::vector<TransmitterState>& transmitters,
                            std::int64_t frame_index, RenderedFrame& out) {
  out.frame_index = frame_index;
  out.time_s = static_cast<double>(frame_index) / cfg_.frame_rate_hz;
  out.spots.clear();
  out.image.create(height_, width_, CV_8UC1);
  // Sensor background: the noise pattern at this frame's offset.
  const std::size_t offset =
      static_cast<std::size_t>(splitmix64(cfg_.seed ^ splitmix64(static_cast<std::uint64_t>(frame_index))) % noise_slack_);
  const std::size_t row_bytes = static_cast<std::size_t>(width_);
  for (int r = 0; r < height_; ++r)
    std::memcpy(out.image.ptr<std::uint8_t>(r), noise_.data() + offset + row_bytes * static_cast<std::size_t>(r),
                row_bytes);

  patches_.clear();
  const Eigen::Matrix3d cam_from_world = cameraFromWorld(observer);

  if (cfg_.sun.enabled) {
    const double ce = std::cos(cfg_.sun.elevation_rad);
    const Eigen::Vector3d dir(ce * std::cos(cfg_.sun.azimuth_rad), ce * std::sin(cfg_.sun.azimuth_rad),
                              std::sin(cfg_.sun.elevation_rad));
    Eigen::Vector2d px;
    if (pixelOf(cam_from_world, dir, px)) {
      addSun(px);
      RenderedSpot spot;
      spot.kind = SpotKind::Sun;
      spot.row_px = spot.specular_row_px = px.x();
      spot.col_px = spot.specular_col_px = px.y();
      spot.peak_dn = 4000.0;
      spot.sigma_major_px = spot.sigma_minor_px = cfg_.sun.radius_px;
      out.spots.push_back(spot);
    }
  }
  for (std::size_t k = 0; k < cfg_.lamps.size(); ++k) {
    Source s;
    s.kind = SpotKind::Lamp;
    s.reflection_kind = SpotKind::LampReflection;
    s.id = static_cast<int>(k);
    s.reflect = cfg_.lamps[k].reflect;
    s.position_m = cfg_.lamps[k].position_m;
    s.intensity_scale = cfg_.lamps[k].intensity_scale;
    renderSource(s, observer, cam_from_world, out.time_s, out);
  }
  for (const auto& t : transmitters) {
    const MarkerLayout& layout = t.markers ? *t.markers : cfg_.markers;
    const Eigen::Matrix3d R_wb = worldFromBody(t.pose.yaw_rad, t.pose.roll_rad, t.pose.pitch_rad);
    const bool lit = blinkBit(t.id, t.code_phase, frame_index);
    for (std::size_t k = 0; k < layout.leds.size(); ++k) {
      const LedMarker& m = layout.leds[k];
      Source s;
      s.id = t.id;
      s.led = static_cast<int>(k);
      s.lit = lit;
      s.position_m = t.pose.position_m + R_wb * m.position_body_m;
      if (m.axis_body.squaredNorm() > 0.0) s.axis = R_wb * m.axis_body.normalized();
      s.intensity_scale = m.intensity_scale;
      renderSource(s, observer, cam_from_world, out.time_s, out);
    }
  }

  // Composite the light patches onto the sensor background (saturating), clearing them.
  for (const cv::Rect& p : patches_) {
    for (int r = p.y; r < p.y + p.height; ++r) {
      float* a = acc_.ptr<float>(r);
      std::uint8_t* o = out.image.ptr<std::uint8_t>(r);
      for (int c = p.x; c < p.x + p.width; ++c) {
        if (a[c] == 0.0f) continue;
        const float v = static_cast<float>(o[c]) + a[c] + 0.5f;
        o[c] = v >= 255.0f ? 255 : static_cast<std::uint8_t>(v);
        a[c] = 0.0f;
      }
    }
  }
  cv::bitwise_and(out.image, mask_, out.image);
}

RenderedFrame CameraRenderer::render(const BodyPose& observer, const std::vector<TransmitterState>& transmitters,
                                     std::int64_t frame_index) {
  RenderedFrame f;
  render(observer, transmitters, frame_index, f);
  return f;
}

}  // namespace glint::sim

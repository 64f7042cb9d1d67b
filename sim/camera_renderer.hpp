// Rendered UV camera: a mono8 fisheye frame of the teammates' UV markers, their
// reflections on the ground plane, a static bright background, sensor noise and the image border,
// through a real OCamCalib calibration. Plain C++ (OpenCV, Eigen), no LCM.
//
// Frames:
//   world  : the simulator's frame (z up, the reflecting surface is the plane z = 0).
//   body   : FLU (x forward, y left, z up); the attitude is Z-Y-X (yaw, pitch, roll), i.e.
//            R_world_body = Rz(yaw) Ry(pitch) Rx(roll) (positive pitch lowers the nose, as in
//            vision/camera_frames.hpp).
//   camera : the body frame pitched down by mount_pitch_rad (R_body_camera = Ry(mount_pitch));
//            the camera looks along camera x, image rows point down, columns right, so a camera
//            direction maps to the OCamCalib model frame with vision::bodyToModel().
//   image  : (row, col) px, 0-based, pixel centres at integers (OCamCalib's convention).
//
// Image model (documented choices):
//   - LED: the UVDAR simulator's intensity I = e(angle) (1.34 + 31.47 / (d + 0.0154)^2), with
//     e = max(0, cos angle) between the LED's axis and the direction to the camera (isotropic LEDs
//     have e = 1); its image is UVDAR's disc of radius sqrt(I / pi) px, whose value is the gain
//     (led_gain_dn_per_ms * exposure_ms) and which the optics blur with a Gaussian PSF. It is drawn as
//     a Gaussian of the same energy (gain * I, DN px^2) and second moment
//     (sigma^2 = psf_sigma^2 + r^2 / 4), at its sub-pixel centre; the frame saturates at 255.
//   - Reflection on z = 0: the LED's mirror image, scaled by the Fresnel reflectance
//     R = (r_s^2 + r_p^2) / 2 at the specular point (Snell's law, air to the surface's index),
//     with I evaluated at the mirrored path length. Surface roughness: facet slopes are Gaussian
//     (isotropic, sigma_slope per component) around a slowly varying wave slope field w(q, t). A
//     surface point q reflects the LED into the camera when its facet slope equals the half-vector
//     slope s(q); linearising s and the projection around the specular point q0 gives the glint as
//     a Gaussian in the image: centre = projection of q0 + Js^-1 w(q0, t), covariance
//     sigma_slope^2 Ju (Js^T Js)^-1 Ju^T (+ the LED's own spot), Js = ds/dq, Ju = d pixel/dq.
//     Grazing views stretch Js^-1 along the line of sight, so the glint is elongated mostly
//     along the image vertical. Glint sigmas are capped at max_glint_sigma_px (energy scaled to
//     keep the peak density: the far tail is treated as lost).
//   - Blink codes: transmitter id k uses codes->code(k % size); in frame f its LEDs (and their
//     reflections) are lit iff code[(f + phase) % p] == 1. Without a code set LEDs are always lit.
//   - Background: the sun (a saturated disc with a glare halo at a world direction) and lamps
//     (always-lit sources at world positions, drawn with the LED model, optionally reflected).
//   - Sensor: dark level + Gaussian read noise, from a pattern precomputed under the seed and
//     shifted by a per-frame pseudo-random offset; pixels outside the fisheye's image circle
//     (ray angle > fov_half_angle_rad from the optical axis) are 0. Occlusion is ignored.
//   - Deterministic: a frame depends only on (config incl. seed, poses, frame_index).
#pragma once

#include "geometry/fresnel.hpp"

#include <opencv2/core.hpp>

#include <Eigen/Core>

#include <cmath>
#include <cstdint>
#include <optional>
#include <vector>

#include "sim/events.hpp"
#include "vision/blink_code.hpp"
#include "vision/ocam_model.hpp"

namespace glint::sim {

// One LED (or a compact LED array drawn as one source).
struct LedMarker {
  Eigen::Vector3d position_body_m = Eigen::Vector3d::Zero();  // transmitter body frame (FLU)
  Eigen::Vector3d axis_body = Eigen::Vector3d::Zero();        // emission axis; zero: isotropic
  double intensity_scale = 1.0;                               // multiplies the UVDAR intensity
};

struct MarkerLayout {
  std::vector<LedMarker> leds;

  // Micro UAV: one compact LED array at the body origin, isotropic, as bright as `num_leds` LEDs
  // (they are a few mm apart and merge into one image spot).
  static MarkerLayout compactArray(int num_leds = 4);
  // LEDs at the tips of `num_arms` arms (X layout: first arm at 180/num_arms deg from body x),
  // adjacent LEDs spacing_m apart, height_m above the body origin, each pointing radially out.
  static MarkerLayout arms(int num_arms = 4, double spacing_m = 0.35, double height_m = 0.0,
                           bool isotropic = false);
};

// A travelling wave of surface slope: w(q, t) = amplitude * k * cos(2 pi (k.q - speed t) / wavelength
// + phase), k = (cos direction, sin direction) in world xy. Phase drawn from the seed.
struct SurfaceWave {
  double slope_amplitude_rad = 0.0;
  double wavelength_m = 1.0;
  double direction_rad = 0.0;  // world, from +x
  double speed_mps = 0.0;
};

struct SurfaceConfig {
  bool reflective = true;          // false: no reflections
  double refractive_index = 1.54;  // air (1.0) to surface
  double slope_sigma_rad = 0.004;  // std of each facet-slope component
  std::vector<SurfaceWave> waves;

  static SurfaceConfig floorPvc();    // n 1.54, slopes 0.004 rad, static
  static SurfaceConfig floorTiles();  // n 1.5, slopes 0.002 rad (glazed), static
  static SurfaceConfig waterCalm();   // n 1.33, slopes 0.01 rad, slow long waves
  static SurfaceConfig waterRough();  // n 1.33, slopes 0.03 rad, wind waves moving at ~1.5 m/s
  static SurfaceConfig none();        // not reflective
};

struct SunConfig {
  bool enabled = false;
  double azimuth_rad = 0.0;    // world, from +x towards +y
  double elevation_rad = 0.1;  // above the horizon
  double radius_px = 28.0;     // saturated disc (glare included)
  double halo_px = 6.0;        // Gaussian fall-off beyond the disc
};

struct LampConfig {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  // world
  double intensity_scale = 6.0;  // in LED units (LedMarker::intensity_scale), isotropic
  bool reflect = true;           // also draw its reflection on the surface
};

struct CameraRenderConfig {
  double frame_rate_hz = 60.0;
  double mount_pitch_rad = 0.0;                  // camera pitched down from body x (> 0: down)
  double fov_half_angle_rad = 95.0 * M_PI / 180; // image circle: ray angle from the optical axis
  // LED image model.
  double exposure_ms = 10.0;
  double led_gain_dn_per_ms = 250.0;  // UVDAR disc value per ms of exposure (DN), before the PSF
  double psf_sigma_px = 0.6;
  double led_radius_scale = 1.0;     // disc radius = scale * sqrt(I / pi) px
  double max_glint_sigma_px = 40.0;
  double min_render_dn = 0.25;       // patches end where a spot falls below this
  // Sensor.
  double dark_level_dn = 6.0;
  double read_noise_dn = 1.5;
  std::uint64_t seed = 1;
  // Scene.
  MarkerLayout markers = MarkerLayout::arms();  // default for every transmitter
  SurfaceConfig surface = SurfaceConfig::floorPvc();
  SunConfig sun;
  std::vector<LampConfig> lamps;
};

// Pose of a camera carrier or transmitter (world position, Z-Y-X attitude of the FLU body).
struct BodyPose {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  // world
  double yaw_rad = 0.0, roll_rad = 0.0, pitch_rad = 0.0;
};

struct TransmitterState {
  int id = 0;        // aircraft id, selects the blink code (id % codes.size())
  BodyPose pose;
  int code_phase = -1;  // bit offset into the code; -1: derived from the seed and id
  const MarkerLayout* markers = nullptr;  // nullptr: config.markers (must outlive render())
};

enum class SpotKind : std::int8_t { Led = 0, Reflection = 1, Lamp = 2, LampReflection = 3, Sun = 4 };
const char* toString(SpotKind kind);

// Ground truth of one source in view (its centre inside the image circle).
struct RenderedSpot {
  SpotKind kind = SpotKind::Led;
  int transmitter_id = -1;  // Led/Reflection: the aircraft id; Lamp*: the lamp's index
  int led = -1;             // index in the transmitter's MarkerLayout
  bool lit = true;          // drawn in this frame (blink bit on); dark LEDs are listed too
  double row_px = 0.0, col_px = 0.0;  // rendered centre (reflections: the glint's centre)
  double specular_row_px = 0.0, specular_col_px = 0.0;  // reflections: the flat-mirror point
  double peak_dn = 0.0;     // the spot's own peak above the dark level (before saturation)
  double energy_dn = 0.0;   // the spot's total (DN px^2), before saturation and capping
  double sigma_major_px = 0.0, sigma_minor_px = 0.0;  // image Gaussian
  double major_angle_rad = 0.0;  // of the major axis, from the image rows (down) towards columns
  double fresnel = 0.0;          // reflections: R at the specular point
  double incidence_rad = 0.0;    // reflections: angle of incidence at the specular point
  double range_m = 0.0;          // camera to source (reflections: mirrored path length)
  Eigen::Vector3d point_m = Eigen::Vector3d::Zero();  // world: the LED, or the surface point
};

struct RenderedFrame {
  cv::Mat image;  // CV_8UC1, height x width of the calibration
  std::int64_t frame_index = 0;
  double time_s = 0.0;  // frame_index / frame_rate_hz
  std::vector<RenderedSpot> spots;
};

class CameraRenderer {
 public:
  // codes is optional and must outlive the renderer. Throws std::invalid_argument on a bad config.
  CameraRenderer(const vision::OcamModel& model, CameraRenderConfig config,
                 const vision::CodeSet* codes = nullptr);

  // Renders frame `frame_index` (time frame_index / frame_rate_hz) seen by `observer`'s camera.
  // `out`'s buffers are reused between calls.
  void render(const BodyPose& observer, const std::vector<TransmitterState>& transmitters,
              std::int64_t frame_index, RenderedFrame& out);
  RenderedFrame render(const BodyPose& observer, const std::vector<TransmitterState>& transmitters,
                       std::int64_t frame_index);

  // World point -> pixel (row, col) in observer's camera; nullopt outside the image circle.
  std::optional<Eigen::Vector2d> project(const BodyPose& observer, const Eigen::Vector3d& point_m) const;
  // World direction -> camera frame (x along the optical axis, y left, z up in the image).
  Eigen::Matrix3d cameraFromWorld(const BodyPose& observer) const;
  bool blinkBit(int transmitter_id, int code_phase, std::int64_t frame_index) const;
  int codePhase(int transmitter_id) const;  // the seeded default phase

  const cv::Mat& imageCircleMask() const { return mask_; }  // 255 inside, 0 outside
  const CameraRenderConfig& config() const { return cfg_; }
  const vision::OcamModel& model() const { return model_; }

 private:
  struct Source;
  void addGaussian(const Eigen::Vector2d& centre_px, const Eigen::Matrix2d& cov_px2, double energy_dn);
  void addSun(const Eigen::Vector2d& centre_px);
  void renderSource(const Source& s, const BodyPose& observer, const Eigen::Matrix3d& cam_from_world,
                    double time_s, RenderedFrame& out);
  bool pixelOf(const Eigen::Matrix3d& cam_from_world, const Eigen::Vector3d& dir_world,
               Eigen::Vector2d& px) const;
  Eigen::Vector2d waveSlope(const Eigen::Vector2d& q_m, double time_s) const;

  vision::OcamModel model_;
  CameraRenderConfig cfg_;
  const vision::CodeSet* codes_;
  int height_ = 0, width_ = 0;
  cv::Mat mask_;
  std::vector<std::uint8_t> noise_;  // dark + read noise, height*width + slack
  std::size_t noise_slack_ = 0;
  std::vector<double> wave_phase_;
  cv::Mat acc_;                      // CV_32F light, zero outside the current patches
  std::vector<cv::Rect> patches_;
};

// Helpers from the world simulator's truth (no roll/pitch there: 0 unless given).
BodyPose poseFromTruth(const AgentTruth& truth, double roll_rad = 0.0, double pitch_rad = 0.0);
std::vector<TransmitterState> transmittersFromTruth(const TruthEvent& truth, int observer_id);

// Unpolarised Fresnel reflectance R = (r_s^2 + r_p^2) / 2 from medium n_i into n_t at incidence
// angle incidence_rad (from the normal), Snell's law for the transmitted angle; 1 under total
// internal reflection.
using glint::geometry::fresnelReflectance;  // geometry/fresnel.hpp
// The UVDAR simulator's LED intensity: max(0, cos_angle) (1.34 + 31.47 / (d + 0.0154)^2).
double uvdarIntensity(double distance_m, double cos_angle);
// R_world_body for Z-Y-X (yaw, pitch, roll).
Eigen::Matrix3d worldFromBody(double yaw_rad, double roll_rad, double pitch_rad);

}  // namespace glint::sim

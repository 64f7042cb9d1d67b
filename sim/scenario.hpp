// Scenario description: agents, formation, noise levels, rates; loaded from YAML or generated.
#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace glint::sim {

// Thrown for unreadable, malformed or inconsistent scenarios; the message names the file and field.
class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct NoiseParams {
  // UWB ranging (paper 001: ~10 cm error, NLOS outliers are positive).
  double range_sigma_m = 0.10;
  double range_bias_m = 0.03;            // common to all pairs
  double range_pair_bias_sigma_m = 0.01; // per-pair constant on top (antenna orientation)
  double range_outlier_prob = 0.03;
  double range_outlier_min_m = 0.5;      // outlier adds U(min, max)
  double range_outlier_max_m = 3.0;
  double range_drop_prob = 0.0;          // lost exchanges (slot passes silently)
  // Odometry (flow deck): white noise plus a Gauss-Markov bias; with 0.01 m/s and 30 s the
  // integrated error is ~0.5 m over a minute, as in the paper's Sec. IV-C.
  double odom_vel_sigma_mps = 0.05;
  double odom_bias_sigma_mps = 0.01;     // stationary std per axis
  double odom_bias_tau_s = 30.0;
  double height_sigma_m = 0.02;
  double attitude_sigma_rad = 0.003;     // roll and pitch
  double yaw_sigma_rad = 0.002;          // odometry yaw jitter (integrated gyro: small)
  double yaw_rate_sigma_radps = 0.01;
  // Heading drift of each own frame: a constant gyro bias, drawn so |drift| <= max over duration_s.
  double heading_drift_max_rad = 3.0 * 3.14159265358979323846 / 180.0;
  // Gusts: Gauss-Markov acceleration disturbance per aircraft (z scaled down).
  // 0.1 / 1.5 s: ~3 cm/s of velocity wobble, the "control fluctuations" the estimator needs,
  // while perfect estimates still hold the square to ~8 cm (see test_closed_loop).
  double gust_sigma_mps2 = 0.10;
  double gust_tau_s = 1.5;
  double gust_z_scale = 0.3;

  static NoiseParams none();  // every noise, bias, outlier, drift and gust off
};

struct DynamicsParams {
  double tau_s = 0.4;                // first-order lag of the velocity loop
  double max_speed_xy_mps = 1.0;
  double max_speed_z_mps = 0.5;
  double max_accel_mps2 = 2.0;       // norm limit of the velocity loop's acceleration
  double command_timeout_s = 0.5;    // older command -> hover (zero velocity)
  double takeoff_gain_1ps = 1.5;     // P gain of the built-in takeoff climb
};

struct Rates {
  double ranging_hz = 250.0;  // all pairs together
  double odometry_hz = 50.0;  // per aircraft
  double truth_hz = 50.0;
};

// How the ranging budget (rates.ranging_hz) is shared among the pairs: sim/ranging_schedule.hpp.
struct RangingParams {
  std::string policy = "auto";           // auto | round-robin | priority
  double round_robin_min_pair_hz = 10.0; // auto: round robin while every pair gets at least this
  int neighbours = 4;                    // formation neighbours: each aircraft's k nearest
  double background_pair_hz = 0.3;       // every other pair, at most background_share of the plan
  double background_share = 0.3;
  double reserved_fraction = 0.15;       // slots for new and lost pairs
  int new_pair_ranges = 3;               // new: fewer successful exchanges than this
  double lost_after_s = 1.0;             // lost: last success older than this and than
  double lost_periods = 2.5;             //   this many of its planned periods
};

// How to (re)generate agents for a count other than the file's (--agents N).
struct Layout {
  double spacing_m = 2.0;           // lattice pitch = square side for five agents
  double height_m = 1.0;            // flight height
  double start_offset_min_m = 1.0;  // horizontal start offset from the target; 0,0 = in formation
  double start_offset_max_m = 2.0;
  double formation_yaw_rad = 0.0;
  bool takeoff = false;             // start on the floor and climb to height_m
  double takeoff_duration_s = 4.0;
  double min_separation_m = 0.8;    // along straight paths start -> target
};

// A scripted flight: the aircraft flies through these points (piecewise linear in time, holding
// the last one), ignoring velocity commands. Used by the reflection scenarios, whose observer
// hovers and whose transmitter flies out and back along the camera's view.
struct Waypoint {
  double t_s = 0.0;                                      // s since the start of the run
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  // world
};

struct AgentInit {
  int id = 0;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  // world
  double yaw_rad = 0.0;                                  // world heading
  std::optional<double> frame_yaw_offset_rad;            // unset: drawn from the seed
  std::vector<Waypoint> path;  // world; empty: flown by its controller's commands
};

// The rendered UV camera and the scene it sees (paper 000). Simulation settings for the
// simulated camera of glint-sim-agent (sim/simulated_camera: renderer, then the agent's detector)
// and the reflection/baseline estimators of glint-estimator; glint-launch hands them to both.
struct CameraScenario {
  bool enabled = false;
  std::vector<int> observers;     // ids of the aircraft that carry a camera
  std::string calibration = "cameras/calib_results_bf_uv_fe.txt";  // OCamCalib, relative to config/
  double frame_rate_hz = 60.0;
  double mount_pitch_rad = 0.0;   // camera pitched down from body x (> 0: down)
  double exposure_ms = 10.0;
  int threshold = 40;             // detector binarization (pixel value)
  int sigma = 40;                 // detector's reflection-extent threshold
  // Surface: floor-pvc, floor-tiles, water-calm, water-rough, none (sim/camera_renderer.hpp).
  std::string surface = "floor-pvc";
  // Markers of every transmitter: compact (one LED array, micro UAV) or arms (LEDs on the arm
  // tips, marker_spacing_m apart, as UVDAR).
  std::string markers = "arms";
  double marker_spacing_m = 0.35;
  double led_intensity_scale = 1.0;  // multiplies the UVDAR LED intensity (high-power LEDs)
  // Reflection estimator parameters (Table I): indoor or outdoor.
  std::string reflection = "indoor";
};

// The aircraft's flight controllers (`autopilot:`): absent, glint-sim publishes ODOM_<i> and takes
// CMD_VEL_<i> itself; with kind mavlink, every aircraft has an emulated autopilot
// (autopilot/emulated_autopilot.hpp) on UDP address:(base_port + id), and glint-launch starts one
// glint-mavlink bridge per aircraft against it, as on a real aircraft.
struct AutopilotScenario {
  bool enabled = false;
  std::string kind = "mavlink";      // the only one so far
  std::string flavour = "px4";       // px4 | ardupilot
  int base_port = 14560;             // aircraft i's autopilot listens on base_port + i
  double offboard_loss_s = 1.0;      // PX4 COM_OF_LOSS_T
  std::string address = "127.0.0.1"; // IPv4 the autopilots listen on (the simulator's host)
};

// UWB antennas: every aircraft carries the same tags, tag k at tag_offsets_m[k] (body frame: x
// forward, y left, z up). Empty: one antenna at the body origin. Each ranging slot of a pair
// takes the next combination of the two ends' tags, round robin.
// device: how the ranges leave the simulator. "" (absent): glint-sim publishes UWB_RANGE itself;
// "linktrack": every aircraft has an emulated Nooploop LinkTrack (sim/emulated_linktrack.hpp) on
// a pseudo-terminal, read by its glint-uwb driver, which publishes UWB_RANGE (one module per
// aircraft: at most one tag).
struct UwbTags {
  std::vector<Eigen::Vector3d> tag_offsets_m;
  std::string device;
};
inline constexpr int kMaxTags = 16;
inline constexpr double kMaxTagOffsetM = 5.0;

// The largest swarm a scenario or a command line may ask for (each aircraft is three processes
// and the ranging is all-pairs), the longest run and the fastest real-time factor.
inline constexpr int kMaxAgents = 64;
inline constexpr double kMaxDurationS = 86400.0;
inline constexpr double kMaxSpeed = 100.0;

struct Scenario {
  std::string name = "unnamed";
  std::string description;
  uint64_t seed = 1;
  double duration_s = 60.0;  // also scales the heading drift; set before building the World
  int leader_id = 0;
  // Target offsets per agent id (index = id), formation frame F, leader-relative (leader: 0).
  std::vector<Eigen::Vector3d> formation_offsets_m;
  double formation_yaw_rad = 0.0;  // world yaw of F used to place agents (a hint for evaluation)
  std::vector<AgentInit> agents;   // index = id, ids 0..N-1
  double takeoff_height_m = 0.0;   // > 0: climb there during the first takeoff_duration_s
  double takeoff_duration_s = 0.0;
  Rates rates;
  RangingParams ranging;
  NoiseParams noise;
  DynamicsParams dynamics;
  Layout layout;
  CameraScenario camera;
  UwbTags uwb;
  AutopilotScenario autopilot;
  // swarm_key: the swarm key file every process of the run signs with (runtime/signing.hpp);
  // relative to the scenario file (loadScenario makes it absolute); empty: unsigned. glint-launch
  // refuses a missing, unreadable or too short key; its --swarm-key takes precedence.
  std::string swarm_key_path;

  int numAgents() const { return static_cast<int>(agents.size()); }
  bool hasCamera(int id) const {
    for (int o : camera.observers) if (o == id) return camera.enabled;
    return false;
  }
};

// The scripted position of a path at t_s (piecewise linear, clamped to its ends) and the path's
// velocity there (zero outside it). path must be non-empty and sorted by t_s.
Eigen::Vector3d pathPosition(const std::vector<Waypoint>& path, double t_s, Eigen::Vector3d* vel_mps = nullptr);

// Reads and validates a scenario file. Throws ScenarioError("<path>: <field>: <problem>").
Scenario loadScenario(const std::string& path);
// Same from YAML text; source_name is used in error messages.
Scenario parseScenario(const std::string& yaml_text, const std::string& source_name = "<string>");
// Throws ScenarioError on the first inconsistency (ids, counts, ranges of parameters).
void validateScenario(const Scenario& scenario, const std::string& source_name = "<scenario>");

// N agents on a lattice around leader 0 (five agents: the paper's square with the leader in the
// centre), start positions per the layout, deterministic under seed.
Scenario makeScenario(int num_agents, const Layout& layout = Layout{}, uint64_t seed = 1);
// base with num_agents agents: base itself if the count matches, otherwise agents and formation
// regenerated from base.layout and base.seed, everything else (noise, rates, ...) kept.
Scenario resizeScenario(const Scenario& base, int num_agents);

}  // namespace glint::sim

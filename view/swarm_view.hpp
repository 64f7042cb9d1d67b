// The model behind glint-view: what the swarm looks like right now, built from the bus's messages
// as plain structs (no LCM, no HTTP, no wall clock). Fed by the process (view/view_main.cpp, on
// the bus thread) or the replayer (view/replay.hpp); read by the HTTP server through snapshot().
//
// Frames (docs/frames.md): truth in the world frame W; an observer's estimates in its own odometry
// frame L_obs. With truth, an estimate is drawn in W through the observer's true pose:
// p_W = p_obs_W + R_z(frame_yaw_obs) p_L. Time is message time (utime, µs) throughout; heartbeats
// (status_t) carry wall-clock time and are only compared with each other.
//
// Bounded by construction: at most kMaxAircraft aircraft and observers, kMaxHealthRows heartbeat
// rows, kMaxRateChannels channel rates, fixed-length trails and series; anything beyond is
// counted in ignored() and dropped.
#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "sanity/time_gate.hpp"

namespace glint::view {

using Vec3 = std::array<double, 3>;

inline constexpr int kMaxAircraft = 64;        // aircraft (truth) and observers kept
inline constexpr int kMaxHealthRows = 512;     // heartbeat channels kept
inline constexpr int kMaxRateChannels = 512;   // channels whose rate is shown
inline constexpr double kMaxEllipseAxisM = 1000.0;  // a larger 2σ axis is shown as "unbounded"

// ---- Inputs: the messages as plain structs (view/view_inputs.hpp fills them, bounds checked). ----

struct AgentTruth {
  int id = 0;
  Vec3 position_m{};      // in W
  Vec3 vel_mps{};         // in W
  double yaw_rad = 0;     // body heading in W
  double frame_yaw_rad = 0;  // heading of L_id in W
};
struct TruthInput {
  int64_t utime = 0;
  std::vector<AgentTruth> agents;
};

struct EstimateInput {
  int target_id = 0;
  int source = 0;          // relative_pose_t::SOURCE_*
  int sources = 0;         // SOURCE_BIT_* or-ed
  bool valid = false, stale = false;
  Vec3 position_m{};       // in L_obs
  double yaw_rad = 0;      // heading of L_tgt in L_obs
  std::array<double, 16> covariance{};  // 4x4 row-major over (x, y, z, yaw) in L_obs
  int num_measurements = 0;
  double age_s = 0;
};
struct EstimatesInput {
  int64_t utime = 0;
  int observer_id = 0;
  std::vector<EstimateInput> poses;
};

struct FormationInput {
  int64_t utime = 0;
  int leader_id = 0;
  std::vector<std::pair<int, Vec3>> offsets_m;  // aircraft id, offset from the leader in F
};

struct StatusInput {
  std::string channel;     // STATUS_<PROCESS>_<id>
  int64_t wall_utime = 0;  // status_t.utime: wall clock of the heartbeat
  int sender_id = -1;
  std::string process;
  int state = 0;           // status_t::STATE_*
  double uptime_s = 0;
  int64_t received = 0, published = 0, decode_errors = 0, rejected = 0, dropped = 0;
  double receive_rate_hz = 0, publish_rate_hz = 0;
  std::string detail;
};

// ---- Pure geometry, tested on its own. ----

// The 2σ ellipse of a 2x2 covariance [[cxx, cxy], [cxy, cyy]]: semi-axes (major >= minor) and the
// major axis's angle from the first axis, rad in (-pi/2, pi/2]. Not ok for a non-finite or
// clearly indefinite matrix; a slightly negative eigenvalue (rounding) is taken as 0.
struct Ellipse {
  bool ok = false;
  double semi_major_m = 0, semi_minor_m = 0, angle_rad = 0;
};
Ellipse ellipse2Sigma(double cxx, double cxy, double cyy);

// L_obs -> W and back through the observer's true pose (position of the observer in W, heading
// of L_obs in W). A point's translation part only: a relative position p_L is the neighbour's
// position minus the observer's, in L_obs.
Vec3 observerToWorld(const AgentTruth& observer, const Vec3& p_L);
Vec3 worldToObserver(const AgentTruth& observer, const Vec3& p_W);
// The covariance's xy block turned from L_obs into W (R Σ R^T): cxx, cxy, cyy.
std::array<double, 3> rotateCovarianceXY(double frame_yaw_rad, double cxx, double cxy, double cyy);
double wrapPi(double angle_rad);  // into (-pi, pi]

// The yaw of the formation frame F in W that best fits the aircraft's true positions relative to
// the leader (least squares in xy; 0 with fewer than one follower placed).
double fitFormationYaw(const std::vector<std::pair<Vec3, Vec3>>& offset_F_and_relative_W);

// ---- The snapshot the page draws. ----

struct EstimateView {
  int target_id = 0;
  int source = 0, sources = 0;
  bool valid = false, stale = false;
  Vec3 p_L{};
  double yaw_L_rad = 0;
  double sigma_z_m = 0;          // 1σ in z
  Ellipse ellipse_L;             // 2σ, xy in L_obs
  std::optional<Vec3> p_W;       // with the observer's truth
  std::optional<Ellipse> ellipse_W;   // 2σ, xy in W
  std::optional<Ellipse> ellipse_xz_W;  // 2σ, x–z in W (side view)
  std::optional<double> error_m;      // |p_L - true p_L| with both aircraft's truth
  std::optional<double> yaw_error_rad;
  int num_measurements = 0;
  double age_s = 0;
  // One per target is drawn and judged: the fused pose when valid, else the first valid one (an
  // observer publishes a pose per source and the fusion of them).
  bool primary = false;
};
struct ObserverView {
  int id = 0;
  int64_t utime = 0;
  double age_s = 0;              // message time since its last estimates
  bool silent = false;           // none for longer than silent_after_s
  std::vector<EstimateView> estimates;
  std::optional<double> mean_error_m;  // over the primary estimates
};
struct AircraftView {
  int id = 0;
  AgentTruth truth;
  std::vector<Vec3> trail_m;     // in W, oldest first
  std::optional<Vec3> target_m;  // its formation target in W
  std::optional<double> formation_error_m;
  int stale_by = 0;              // observers that call its estimate stale
  std::vector<std::string> lost; // "autopilot lost", "radio lost", "estimates silent"
};
struct HealthRow {
  std::string channel, process, state, detail, lost;
  int sender_id = -1;
  int64_t wall_utime = 0;        // its heartbeat's time (the page ages the rows it keeps with it)
  double uptime_s = 0, receive_rate_hz = 0, publish_rate_hz = 0, age_s = 0;
  int64_t received = 0, published = 0, decode_errors = 0, rejected = 0, dropped = 0;
  bool silent = false;           // its heartbeat is behind the newest one by > 3 s (wall clock)
};
struct RateRow {
  std::string channel;
  double rate_hz = 0;            // on message time, over the last rate_window_s
  double nominal_hz = 0;         // 0: no nominal rate for this channel
};
struct SeriesPoint {
  int64_t revision = 0;          // the model's revision when it was taken
  double t_s = 0;                // message time, s
  std::optional<double> formation_error_m;
  std::map<int, double> rel_error_m;  // observer id -> mean position error of its valid estimates
};

struct Snapshot {
  int64_t revision = 0;          // changes with every accepted input
  int64_t epoch = 0;             // changes when the model restarts (reset, time rebase)
  // false: an update since since_revision: each aircraft's trail_m holds only the points added
  // since, series only the points added since, health only the rows a heartbeat changed since.
  bool full = true;
  int64_t since_revision = -1;
  std::size_t trail_points = 0, series_points = 0;  // the lengths kept (the page trims to them)
  int64_t newest_status_wall_utime = -1;             // what health rows' age_s is counted from
  double heartbeat_silent_s = 0;
  int64_t now_utime = -1;        // newest accepted message time (-1: none yet)
  bool has_truth = false;
  int leader_id = -1;
  std::optional<double> formation_error_m;  // RMS over the followers
  std::vector<AircraftView> aircraft;
  std::vector<ObserverView> observers;
  std::vector<HealthRow> health;
  std::vector<RateRow> rates;
  std::vector<SeriesPoint> series;
  int64_t ignored = 0;           // inputs dropped: over a bound, or refused by the time gate
  int64_t time_rebases = 0;      // message time jumped (a new run or a seek): the model restarted
};

struct ViewParams {
  double trail_s = 10.0, trail_step_s = 0.25;  // 41 points a trail: what a page redraws at 40 aircraft
  double series_s = 60.0, series_step_s = 0.5;
  double silent_after_s = 1.0;   // an observer without estimates for longer is "silent"
  double rate_window_s = 2.0;
  double truth_history_s = 2.0;
  double heartbeat_silent_s = 3.0;
  sanity::TimeGateParams time_gate{};
};

// The nominal rate of a channel (REL_POSE_3 -> 10 Hz), 0 when none is known.
double nominalRateHz(const std::string& channel);

class SwarmView {
 public:
  explicit SwarmView(ViewParams params = {});

  void onTruth(const TruthInput& m);
  void onEstimates(const EstimatesInput& m);
  // A ground station's digest (POSE_SUMMARY_<i>: some of the observer's neighbours, compacted):
  // merged into the observer's estimates by neighbour, unless its full REL_POSE_<i> was heard
  // within the last 2 s of message time (then the full estimates are drawn, not the digest).
  void onSummary(const EstimatesInput& m);
  void onFormation(const FormationInput& m);
  void onStatus(const StatusInput& m);
  // Any other message worth a rate (AGENT_STATE_<i>, ODOM_<i>, CMD_VEL_<i>): its channel and time.
  void onMessage(const std::string& channel, int64_t utime);
  // Forget everything (a seek backwards in a replay).
  void reset();

  Snapshot snapshot() const { return snapshot(-1); }
  // since_revision >= 0: an update (Snapshot::full false) holding what changed after that
  // revision of this epoch; -1: everything. estimates_of >= 0: only that observer's estimates
  // get their ellipses (what one page draws; the others' errors and stale flags are all it reads).
  Snapshot snapshot(int64_t since_revision, int estimates_of = -1) const;
  int64_t revision() const { return revision_; }
  int64_t epoch() const { return epoch_; }
  int64_t ignored() const { return ignored_; }

 private:
  // Message time through the gate; false when refused. A rebase restarts the model.
  bool acceptTime(int64_t utime);
  // An observer's estimates or summary: a known observer, or room for one more; its time accepted.
  bool admitObserver(const EstimatesInput& m);
  void noteRate(const std::string& channel, int64_t utime);
  void sampleSeries();
  // ellipses_of: the observer whose estimates get ellipses (-1: all, -2: none).
  std::vector<ObserverView> observerViews(int ellipses_of) const;
  // truth: the truth sample nearest the estimates' time (so a 10 Hz estimate is not compared with
  // truth up to 100 ms newer); observer: its entry for the observer.
  EstimateView viewOf(const EstimateInput& e, const AgentTruth* observer, const TruthInput* truth,
                      bool with_ellipses = true) const;
  const TruthInput* truthNear(int64_t utime) const;
  std::optional<Vec3> targetOf(int id) const;
  void updateFormationFit();

  ViewParams params_;
  sanity::SourceClock clock_;
  int64_t revision_ = 0, now_utime_ = -1, ignored_ = 0, rebases_ = 0, epoch_ = 0;
  int64_t truth_utime_ = -1;
  std::map<int, AgentTruth> truth_;
  std::deque<TruthInput> truth_history_;  // the last truth_history_s, for the estimates' times
  struct TrailPoint {
    Vec3 position_m;
    int64_t revision;  // the model's revision when it was added
  };
  std::map<int, std::deque<TrailPoint>> trails_;
  std::map<int, int64_t> trail_last_utime_;
  std::map<int, EstimatesInput> estimates_;
  std::map<int, int64_t> full_estimates_utime_;  // per observer: its latest REL_POSE's time
  std::optional<FormationInput> formation_;
  double formation_yaw_rad_ = 0;
  std::map<std::string, StatusInput> status_;
  std::map<std::string, int64_t> status_revision_;  // per heartbeat row: the revision it last changed
  int64_t newest_status_wall_ = -1;
  std::map<std::string, std::deque<int64_t>> rate_times_;
  std::deque<SeriesPoint> series_;
  int64_t series_last_utime_ = -1;
};

}  // namespace glint::view

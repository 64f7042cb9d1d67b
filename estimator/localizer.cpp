#include "estimator/localizer.hpp"

#include <algorithm>
#include <cmath>

namespace glint::estimator {

namespace {

LocalizedPose uwbPose(const NeighbourPose& n, const Eigen::Matrix4d& cov, int64_t now_utime) {
  LocalizedPose p;
  p.target_id = n.id;
  p.kind = PoseKind::kUwb;
  p.sources = kSourceBitUwb;
  p.utime = n.utime >= 0 ? n.utime : now_utime;  // a joint pose refers to t_N, up to 0.5 s back
  p.valid = n.pose.valid && n.pose.p_m.allFinite() && std::isfinite(n.pose.yaw_rad);
  p.stale = n.stale;
  if (p.valid) {
    p.p_m = n.pose.p_m;
    p.yaw_rad = n.pose.yaw_rad;
    p.cov = cov;
    p.cost = n.pose.cost;
    p.heading_margin = n.pose.heading_margin;
  }
  p.num_measurements = n.pose.num_ranges;
  p.age_s = n.age_s;
  return p;
}

LocalizedPose cameraPose(int target, PoseKind kind, unsigned bit, int64_t utime, const Eigen::Vector3d& p_L,
                         const Eigen::Matrix3d& cov_L, int n, double age_s) {
  LocalizedPose p;
  p.target_id = target;
  p.kind = kind;
  p.sources = bit;
  p.utime = utime;
  p.valid = p_L.allFinite();
  p.p_m = p_L;
  p.yaw_rad = 0.0;  // the camera gives no heading: yaw variance pi^2
  p.cov.topLeftCorner<3, 3>() = cov_L;
  p.cov(3, 3) = M_PI * M_PI;
  p.num_measurements = n;
  p.age_s = age_s;
  return p;
}

}  // namespace

std::vector<LocalizedPose> LocalizerOutput::poses() const {
  std::vector<LocalizedPose> out;
  for (const auto& [id, n] : neighbours)
    if (n.uwb) out.push_back(*n.uwb);
  for (const auto& [id, n] : neighbours) {
    if (n.reflection) out.push_back(*n.reflection);
    if (n.marker_baseline) out.push_back(*n.marker_baseline);
  }
  for (const auto& [id, n] : neighbours) out.push_back(n.fused);
  return out;
}

// The camera path: the frame's transmitters feed the reflection and the marker-baseline sources.
struct Localizer::Camera {
  Camera(const vision::OcamModel& m, const CameraEstimationParams& p)
      : model(m),
        params(p),
        reflection(ReflectionSourceParams{p.reflection, p.filter, p.max_estimate_age_s, p.seed, p.reflection_covariance}),
        baseline(MarkerBaselineSourceParams{p.baseline, p.max_estimate_age_s}) {}
  vision::OcamModel model;
  CameraEstimationParams params;
  ReflectionSource reflection;
  MarkerBaselineSource baseline;
  int64_t last_frame_utime = -1;
};

Localizer::Localizer(int self_id, LocalizerParams params)
    : uwb_(self_id, std::move(params.swarm)),
      range_(self_id, params.range),
      fusion_(params.fusion),
      uwb_check_(UwbConsistencyParams{}, self_id) {}
Localizer::~Localizer() = default;

void Localizer::enableCamera(const vision::OcamModel& model, CameraEstimationParams params) {
  camera_ = std::make_unique<Camera>(model, params);
}

std::vector<std::string> Localizer::addAgentState(const AgentStateSample& state) {
  auto reasons = uwb_.addAgentState(state);
  uwb_check_.addHeight(state.id, state.utime, state.height_m, state.vel_mps.z());  // the UWB height variance
  // The own heading places camera frames in L_i; the own ranges feed the range source.
  if (state.id == selfId() && heading_.update(state)) range_.addOwnState(state);
  return reasons;
}

void Localizer::forgetAgent(int id) {
  if (id == selfId()) return;
  uwb_.forgetAgent(id);
  fusion_.forget(id);
  uwb_check_.forget(id);
  last_fusion_.erase(id);
}

std::vector<std::string> Localizer::addBlobFrame(const BlobFrame& frame) {
  if (!camera_) return {"camera path not enabled"};
  if (!std::isfinite(frame.height_m) || !(frame.height_m > 0) || !std::isfinite(frame.roll_rad) ||
      !std::isfinite(frame.pitch_rad))
    return {"height/attitude not finite or height not positive"};
  Camera& cam = *camera_;
  if (frame.utime <= cam.last_frame_utime) return {"blob observation out of order"};
  cam.last_frame_utime = frame.utime;
  std::string why;
  const std::optional<Eigen::Matrix3d> R_LG = heading_.rotationAt(frame.utime, cam.params.max_yaw_age_s, &why);
  if (!R_LG) {
    if (why.empty()) return {};  // no heading yet: the frame cannot be placed in L_i
    return {why};
  }
  std::vector<std::string> reasons;
  for (const auto& [id, view] : groupByTransmitter(frame, selfId(), cam.model, cam.params.mount_pitch_rad)) {
    const std::string rejected = cam.reflection.update(id, frame.utime, view, *R_LG);
    if (!rejected.empty()) reasons.push_back("reflection: " + rejected);
    cam.baseline.update(id, frame.utime, view.direct, *R_LG);
  }
  return reasons;
}

void Localizer::addCameraEstimates(int64_t now_utime, std::map<int, NeighbourEstimates>* out) {
  Camera& cam = *camera_;
  cam.reflection.forEachTarget([&](int id) {
    NeighbourEstimates& e = (*out)[id];
    e.id = id;
    e.reflection_status = cam.reflection.status(id, now_utime);
    if (const auto r = cam.reflection.input(id, now_utime)) {
      e.reflection = cameraPose(id, PoseKind::kReflection, kSourceBitReflection, r->utime, r->p_m, r->cov_m2,
                                r->num_measurements, (now_utime - r->utime) * 1e-6);
    }
    e.marker_baseline_status = cam.baseline.status(id, now_utime);
    if (const auto b = cam.baseline.takePeriod(id, now_utime)) {
      e.marker_baseline = cameraPose(id, PoseKind::kMarkerBaseline, kSourceBitMarkerBaseline, b->utime, b->p_m,
                                     b->cov_m2, b->frames, b->age_s);
    }
  });
}

LocalizerOutput Localizer::update(int64_t now_utime) {
  LocalizerOutput out;
  out.utime = now_utime;
  const std::map<int, RangeInput> ranges = range_.update(now_utime);
  for (const auto& n : uwb_.update(now_utime)) {
    NeighbourEstimates& e = out.neighbours[n.id];
    e.id = n.id;
    e.uwb = uwbPose(n, uwb_.covariance(n), now_utime);
    if (e.uwb->valid) {
      const auto g = ranges.find(n.id);
      e.uwb->cov = uwb_check_.check(n.id, e.uwb->utime, e.uwb->p_m, e.uwb->cov,
                                    g != ranges.end() ? std::optional<RangeInput>(g->second) : std::nullopt);
    }
    e.uwb_status = UwbSource::status(n);
  }
  if (camera_) addCameraEstimates(now_utime, &out.neighbours);
  fuse(now_utime, ranges, &out.neighbours);
  return out;
}

namespace {

// The statuses of the sources the fusion was given but did not use: gated by it.
void markFusionGates(const FusedPose& f, bool had_uwb, bool had_reflection, bool had_range, NeighbourEstimates* e) {
  auto gate = [](SourceStatus* s) {
    s->gated = true;
    s->reason = SourceReason::kFusionGated;
  };
  if (f.gated && had_uwb && (f.sources & kFusedUwb) == 0) gate(&e->uwb_status);
  if (f.gated && had_reflection && (f.sources & kFusedReflection) == 0) gate(&e->reflection_status);
  // The range term goes with the reflection; dropped when the reflection's distance disagrees.
  if (had_range && (f.sources & kFusedReflection) != 0 && (f.sources & kFusedRange) == 0) gate(&e->range_status);
}

}  // namespace

void Localizer::fuse(int64_t now_utime, const std::map<int, RangeInput>& ranges,
                     std::map<int, NeighbourEstimates>* out) {
  std::map<int, const NeighbourPose*> uwb_of;
  for (const auto& n : uwb_.estimates()) uwb_of[n.id] = &n;
  last_fusion_.clear();
  for (auto& [id, e] : *out) {
    const auto u_it = uwb_of.find(id);
    const NeighbourPose* n = u_it != uwb_of.end() ? u_it->second : nullptr;
    std::optional<UwbInput> u = n ? uwb_.input(*n) : std::nullopt;
    if (u && e.uwb && e.uwb->valid) u->cov = e.uwb->cov;  // checked (uwb_consistency.hpp)
    const std::optional<ReflectionInput> r = camera_ ? camera_->reflection.input(id, now_utime) : std::nullopt;
    const auto g_it = ranges.find(id);
    const std::optional<RangeInput> g = g_it != ranges.end() ? std::optional<RangeInput>(g_it->second) : std::nullopt;
    const FusedPose f = fusion_.fuse(id, u, r, g);
    last_fusion_[id] = f;
    e.fusion = f;
    e.range_status = range_.status(id);
    markFusionGates(f, u.has_value(), r.has_value(), g.has_value(), &e);

    LocalizedPose& p = e.fused;
    p.target_id = id;
    p.kind = PoseKind::kFused;
    p.utime = f.valid && f.utime > 0 ? f.utime : now_utime;  // the time the fusion refers to
    p.valid = f.valid;
    // Stale only when no source is left (the UWB fell silent and nothing in view).
    p.stale = !f.valid && n != nullptr && n->stale;
    if (f.valid) {
      p.sources = f.sources;
      p.p_m = f.p_m;
      p.yaw_rad = f.yaw_rad;
      p.cov = f.cov;
      p.cost = f.cost;
      p.heading_margin = f.heading_margin;
      p.num_measurements = f.num_measurements;
    }
    // Age: of the freshest source used.
    double age_s = n != nullptr ? n->age_s : 0.0;
    if ((f.sources & kFusedReflection) != 0 && r) age_s = (now_utime - r->utime) * 1e-6;
    if ((f.sources & kFusedUwb) != 0 && n != nullptr) age_s = std::min(age_s, n->age_s);
    p.age_s = age_s;
  }
}

}  // namespace glint::estimator

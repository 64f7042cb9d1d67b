#include "estimator/estimator_node.hpp"

#include <cmath>
#include <string>

#include "sanity/bounds.hpp"
#include "sanity/message_checks.hpp"

namespace glint::estimator {

namespace {

// The time gate's source for the camera's frames (aircraft ids are the agent states' sources).
constexpr int kBlobsSource = -2;

}  // namespace

EstimatorNode::EstimatorNode(int self_id, SwarmEstimatorParams params, sanity::TimeGateParams time_gate)
    : self_id_(self_id),
      params_{std::move(params), RangeSourceParams{}, FusionParams{}},
      localizer_(std::make_unique<Localizer>(self_id, params_)),
      time_gate_(time_gate) {}
EstimatorNode::~EstimatorNode() = default;

void EstimatorNode::enableCamera(const vision::OcamModel& model, CameraEstimationParams params) {
  camera_.emplace(model, params);
  localizer_->enableCamera(model, std::move(params));
}

void EstimatorNode::restart() {
  localizer_ = std::make_unique<Localizer>(self_id_, params_);
  if (camera_) localizer_->enableCamera(camera_->first, camera_->second);
  last_output_ = LocalizerOutput{};
  ++restarts_;
}

sanity::TimeCheck EstimatorNode::checkTime(int source, int64_t utime) {
  return time_gate_.check(source, utime,
                          wall_clock_us_ && time_gate_.params().max_wall_skew_us > 0
                              ? std::optional<int64_t>(wall_clock_us_())
                              : std::nullopt);
}

std::vector<std::string> EstimatorNode::onBlobs(const glint::blob_observation_t& msg) {
  if (!localizer_->cameraEnabled()) return {"camera path not enabled"};
  if (msg.sender_id != selfId()) return {"blobs of another aircraft"};
  if (msg.num_blobs != static_cast<int>(msg.blobs.size())) return {"inconsistent blob count"};
  if (const char* why = sanity::check(msg); *why) return {why};
  const auto t = checkTime(kBlobsSource, msg.utime);
  if (!t.ok()) return {t.reason};
  std::vector<std::string> reasons;
  if (t.rebased()) {
    restart();
    reasons.push_back("camera clock jumped: the estimator starts over");
  }
  auto more = localizer_->addBlobFrame(toBlobFrame(msg));
  reasons.insert(reasons.end(), more.begin(), more.end());
  return reasons;
}

std::vector<std::string> EstimatorNode::onAgentState(const glint::agent_state_t& msg,
                                                     std::vector<glint::relative_poses_t>* out) {
  if (const char* why = sanity::check(msg); *why) return {why};
  const auto t = checkTime(msg.sender_id, msg.utime);
  if (!t.ok()) return {t.reason};
  std::vector<std::string> reasons;
  const bool own = msg.sender_id == selfId();
  if (t.rebased() && own) {
    restart();  // the observer's own clock is every estimate's reference
    reasons.push_back("own clock jumped: the estimator starts over");
  } else if (t.rebased()) {
    localizer_->forgetAgent(msg.sender_id);  // only that neighbour: the others go on untouched
    ++forgotten_;
    reasons.push_back("clock of aircraft " + std::to_string(msg.sender_id) + " jumped: its estimate starts over");
  }
  // A neighbour's time is judged against the observer's own too: a neighbour on another clock
  // (jumped and re-based, not yet back) would otherwise move the swarm's latest time, and with it
  // every other neighbour's staleness and history.
  if (own) {
    own_utime_ = t.rebased() ? msg.utime : std::max(own_utime_, msg.utime);
  } else if (own_utime_ >= 0) {
    const int64_t d = sanity::saturatingDiff(msg.utime, own_utime_), limit = time_gate_.params().max_forward_us;
    if (d > limit || d < -limit) {
      reasons.push_back("state of aircraft " + std::to_string(msg.sender_id) + " too far from the observer's own time");
      return reasons;
    }
  }
  if (t.rebased()) {
    rejoin_.rebase(msg.sender_id, msg.utime);
  } else {
    std::string why;
    const auto action = rejoin_.onBroadcast(msg.sender_id, msg.utime, own, &why);
    if (action == RejoinPolicy::Action::kRestartAll) restart();
    if (action == RejoinPolicy::Action::kForgetNeighbour) localizer_->forgetAgent(msg.sender_id);
    if (action != RejoinPolicy::Action::kNone) reasons.push_back(why);
  }
  AgentStateSample sample = toSample(msg);
  // A carried range out of bounds, or measured far from its broadcast, is dropped alone.
  std::size_t kept = 0;
  for (std::size_t k = 0; k < msg.ranges.size(); ++k) {
    if (const char* why = sanity::checkCarriedRange(msg.ranges[k], msg.utime); *why) {
      reasons.push_back(why);
      continue;
    }
    sample.ranges[kept++] = sample.ranges[k];
  }
  sample.ranges.resize(kept);
  auto more = localizer_->addAgentState(sample);
  reasons.insert(reasons.end(), more.begin(), more.end());
  if (msg.sender_id == selfId() && out != nullptr) {
    last_output_ = localizer_->update(msg.utime);
    glint::relative_poses_t poses = toMessage(selfId(), last_output_);
    rejoin_.gate(msg.utime, &poses, &reasons);
    markImplausibleInvalid(&poses, &reasons);
    out->push_back(std::move(poses));
  }
  return reasons;
}

}  // namespace glint::estimator

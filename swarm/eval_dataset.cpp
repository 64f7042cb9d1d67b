#include "swarm/eval_dataset.hpp"

#include <array>
#include <cmath>
#include <cstdio>

namespace glint::eval {
namespace {
nlohmann::json num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }
nlohmann::json num(const std::optional<double>& v) { return v ? num(*v) : nlohmann::json(nullptr); }
}  // namespace

bool planarRun(const std::optional<glint::dataset_info_t>& info) {
  return info && info->height_kind == glint::dataset_info_t::HEIGHT_UNOBSERVED;
}

nlohmann::json datasetJson(const std::optional<glint::dataset_info_t>& info) {
  if (!info) return nullptr;  // a simulated or live run
  const bool mocap = info->odometry_kind == glint::dataset_info_t::ODOMETRY_MOCAP_DERIVED;
  return {{"format", info->format},
          {"source", info->source},
          {"odometry", mocap ? "mocap-derived odometry" : "dataset odometry"},
          {"mocap_derived_odometry", mocap},
          {"odometry_detail", info->odometry},
          {"odometry_noise_mps", info->odometry_noise_mps},
          {"heights", planarRun(info) ? "unobserved" : "measured"},
          {"height_detail", info->height},
          {"vertical_error", planarRun(info) ? "not observable (no height measured): not reported; per-pair errors are "
                                               "horizontal"
                                             : "reported"},
          {"import_counts", info->note}};
}

nlohmann::json perPairJson(const std::vector<PairFigures>& pairs, const std::string& source, double half_s, bool planar) {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& p : pairs) {
    nlohmann::json mae = {num(p.mae_m.x()), num(p.mae_m.y()), planar ? nlohmann::json(nullptr) : num(p.mae_m.z())};
    list.push_back({{"observer", p.observer},
                    {"target", p.target},
                    {"estimates", p.estimates},
                    {"t_first_s", p.t_first_s},
                    {"t_last_s", p.t_last_s},
                    {"relative_error_median_m", num(p.median_m)},
                    {"relative_error_mean_m", num(p.mean_m)},
                    {"relative_error_median_second_half_m", num(p.median_second_half_m)},
                    {"relative_error_mean_second_half_m", num(p.mean_second_half_m)},
                    {"heading_error_median_deg", num(p.heading_median_deg)},
                    {"heading_error_mean_deg", num(p.heading_mean_deg)},
                    {"mae_m", mae}});
  }
  return {{"source", source},
          {"second_half_from_s", half_s},
          {"error", planar ? "horizontal |err_xy| (heights unobserved)" : "3-D |err| (Eq. 33)"},
          {"pairs", list}};
}

nlohmann::json robustJson(const std::map<std::string, glint::status_t>& last_status) {
  // Per estimator id: a replay's own count (STATUS_REPLAY_ESTIMATOR_<i>) wins over the recorded
  // live heartbeat's (STATUS_ESTIMATOR_<i>, copied into the replayed log).
  std::map<std::string, std::array<long long, 4>> by_id;
  std::map<std::string, std::string> from;
  for (const std::string prefix : {"STATUS_ESTIMATOR_", "STATUS_REPLAY_ESTIMATOR_"}) {
    for (const auto& [channel, s] : last_status) {
      if (channel.rfind(prefix, 0) != 0) continue;
      const auto at = s.detail.find("ranges down-weighted ");
      std::array<long long, 4> v{};
      if (at == std::string::npos || std::sscanf(s.detail.c_str() + at, "ranges down-weighted %lld/%lld (joint), gated %lld/%lld",
                                                 &v[0], &v[1], &v[2], &v[3]) != 4)
        continue;
      by_id[channel.substr(prefix.size())] = v;
      from[channel.substr(prefix.size())] = channel;
    }
  }
  nlohmann::json per = nlohmann::json::object();
  long long dw = 0, jr = 0, gated = 0, pr = 0;
  for (const auto& [id, v] : by_id) {
    per[id] = {{"joint_downweighted", v[0]}, {"joint_ranges", v[1]}, {"pairwise_gated", v[2]}, {"pairwise_ranges", v[3]},
               {"channel", from[id]}};
    dw += v[0];
    jr += v[1];
    gated += v[2];
    pr += v[3];
  }
  return {{"definition",
           "joint: distinct ranges whose residual exceeded the Cauchy scale (3 sigma) at a solution; pairwise: "
           "the observer's own ranges refused by the outlier gate; each estimator counts the ranges it saw"},
          {"joint_downweighted", dw},
          {"joint_ranges", jr},
          {"pairwise_gated", gated},
          {"pairwise_ranges", pr},
          {"per_estimator", per}};
}

}  // namespace glint::eval

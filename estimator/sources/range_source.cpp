#include "estimator/sources/range_source.hpp"

#include <algorithm>
#include <cmath>

namespace glint::estimator {

RangeSource::RangeSource(int self_id, RangeSourceParams params)
    : self_id_(self_id), params_(params), window_us_(static_cast<int64_t>(std::llround(params.window_s * 1e6))) {}

void RangeSource::addOwnState(const AgentStateSample& own) {
  for (const auto& rg : own.ranges) {
    if (!std::isfinite(rg.range_m) || rg.range_m <= 0) {
      ++rejected_;
      continue;
    }
    const int other = rg.id_a == self_id_ ? rg.id_b : (rg.id_b == self_id_ ? rg.id_a : -1);
    if (other >= 0 && other != self_id_) ranges_m_[other].emplace_back(rg.utime, rg.range_m);
  }
}

std::map<int, RangeInput> RangeSource::update(int64_t now_utime) {
  now_utime_ = now_utime;
  std::map<int, RangeInput> out;
  for (auto& [id, rs] : ranges_m_) {
    rs.erase(std::remove_if(rs.begin(), rs.end(), [&](const auto& x) { return now_utime - x.first > window_us_; }),
             rs.end());
    if (rs.empty()) continue;
    std::vector<double> v;
    v.reserve(rs.size());
    int64_t newest = rs.front().first;
    for (const auto& [u, r] : rs) {
      v.push_back(r);
      newest = std::max(newest, u);
    }
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    out[id] = RangeInput{newest, v[v.size() / 2]};
  }
  last_ = out;
  return out;
}

SourceStatus RangeSource::status(int id) const {
  SourceStatus s;
  const auto it = last_.find(id);
  if (it == last_.end()) {
    s.reason = ranges_m_.count(id) ? SourceReason::kStale : SourceReason::kNoData;
    return s;
  }
  s.valid = true;
  s.age_s = (now_utime_ - it->second.utime) * 1e-6;
  s.reason = SourceReason::kOk;
  return s;
}

}  // namespace glint::estimator

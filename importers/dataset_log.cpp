#include "importers/dataset_log.hpp"

#include <glint/agent_state_t.hpp>
#include <glint/dataset_info_t.hpp>
#include <glint/odometry_t.hpp>
#include <glint/truth_t.hpp>
#include <glint/uwb_range_t.hpp>

#include <algorithm>
#include <map>
#include <stdexcept>
#include <vector>

#include "agents/agent_state_builder.hpp"
#include "runtime/log_file.hpp"
#include "runtime/process.hpp"

namespace glint::importers {
namespace {

template <typename Msg>
void put(runtime::LogWriter& w, int64_t utime, const std::string& channel, const Msg& msg) {
  std::vector<uint8_t> buf(static_cast<size_t>(msg.getEncodedSize()));
  if (msg.encode(buf.data(), 0, static_cast<int>(buf.size())) < 0) throw std::runtime_error("cannot encode " + channel);
  w.write(utime, channel, buf.data(), static_cast<uint32_t>(buf.size()));
}

glint::dataset_info_t infoMessage(const Dataset& d, int64_t utime) {
  glint::dataset_info_t m{};
  m.utime = utime;
  m.sender_id = -1;
  m.format = d.format;
  m.source = d.source.substr(0, 4000);
  m.odometry_kind = d.mocap_derived_odometry ? glint::dataset_info_t::ODOMETRY_MOCAP_DERIVED
                                             : glint::dataset_info_t::ODOMETRY_DATASET;
  m.odometry = d.odometry.substr(0, 250);
  m.odometry_noise_mps = d.odometry_noise_mps;
  m.height_kind = d.heights_measured ? glint::dataset_info_t::HEIGHT_MEASURED : glint::dataset_info_t::HEIGHT_UNOBSERVED;
  m.height = d.height.substr(0, 250);
  m.note = describe(d).substr(0, 4000);
  return m;
}

glint::truth_t truthMessage(const TruthSample& s) {
  glint::truth_t m{};
  m.utime = s.utime;
  m.sender_id = -1;
  for (const auto& [id, p] : s.robots) {
    m.agent_id.push_back(id);
    m.position_m.push_back({p.position_m.x(), p.position_m.y(), p.position_m.z()});
    m.vel_mps.push_back({0.0, 0.0, 0.0});  // not used by the evaluation
    m.yaw_rad.push_back(p.yaw_rad);
    m.frame_yaw_rad.push_back(p.frame_yaw_rad);
  }
  m.num_agents = static_cast<int32_t>(m.agent_id.size());
  return m;
}

// One event of the merged timeline: kind orders events of equal time (truth, range, odometry).
struct Event {
  int64_t utime;
  int kind;  // 0 truth, 1 range, 2 odometry
  size_t index, robot;
};

}  // namespace

LogCounts writeDatasetLog(const Dataset& d, const std::string& out_path) {
  std::vector<Event> events;
  for (size_t k = 0; k < d.truth.size(); ++k) events.push_back({d.truth[k].utime, 0, k, 0});
  for (size_t k = 0; k < d.ranges.size(); ++k) events.push_back({d.ranges[k].utime, 1, k, 0});
  for (size_t r = 0; r < d.robots.size(); ++r)
    for (size_t k = 0; k < d.robots[r].odometry.size(); ++k) events.push_back({d.robots[r].odometry[k].utime, 2, k, r});
  std::stable_sort(events.begin(), events.end(),
                   [](const Event& a, const Event& b) { return a.utime != b.utime ? a.utime < b.utime : a.kind < b.kind; });
  if (events.empty()) throw std::runtime_error("nothing to write: no odometry, range or truth");

  runtime::LogWriter w(out_path);
  if (!w.good()) throw std::runtime_error(out_path + ": cannot write");
  std::vector<agents::AgentStateBuilder> builders;
  for (const auto& r : d.robots) {
    std::vector<std::array<double, 3>> tags;
    for (const auto& [index, l] : r.tags_m) tags.push_back({l.x(), l.y(), l.z()});  // tag id = index
    builders.emplace_back(r.id, 100000, tags);
  }
  LogCounts c;
  const auto refuse = [&](int id, const std::string& why, int64_t utime) {
    ++c.refused;
    if (c.refusals.size() < 20) c.refusals.push_back("robot " + std::to_string(id) + ": " + why + " (utime " + std::to_string(utime) + ")");
  };
  put(w, events.front().utime, "DATASET", infoMessage(d, events.front().utime));
  for (const Event& e : events) {
    if (e.kind == 0) {
      put(w, e.utime, "TRUTH", truthMessage(d.truth[e.index]));
      ++c.truth;
    } else if (e.kind == 1) {
      const RangeSample& r = d.ranges[e.index];
      glint::uwb_range_t m{};
      m.utime = r.utime;
      m.sender_id = -1;
      m.initiator_id = r.id_a;
      m.responder_id = r.id_b;
      m.range_m = r.range_m;
      m.initiator_tag = r.tag_a;
      m.responder_tag = r.tag_b;
      put(w, e.utime, "UWB_RANGE", m);
      ++c.ranges;
      for (size_t k = 0; k < d.robots.size(); ++k)
        if (auto why = builders[k].addRange(m); !why.empty()) refuse(d.robots[k].id, why, r.utime);
    } else {
      const Robot& rb = d.robots[e.robot];
      const OdometrySample& o = rb.odometry[e.index];
      glint::odometry_t m{};
      m.utime = o.utime;
      m.sender_id = rb.id;
      for (int a = 0; a < 3; ++a) m.vel_mps[a] = o.vel_mps[a];
      m.height_m = o.height_m;
      m.yaw_rad = o.yaw_rad;
      m.yaw_rate_radps = o.yaw_rate_radps;
      put(w, e.utime, runtime::channel("ODOM", rb.id), m);
      ++c.odometry;
      if (auto why = builders[e.robot].addOdometry(m); !why.empty()) refuse(rb.id, why, o.utime);
      if (auto state = builders[e.robot].takeDue()) {
        put(w, e.utime, runtime::channel("AGENT_STATE", rb.id), *state);
        ++c.agent_states;
      }
    }
  }
  w.flush();
  if (!w.good()) throw std::runtime_error(out_path + ": write failed");
  return c;
}

}  // namespace glint::importers

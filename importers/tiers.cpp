#include "importers/tiers.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>

#include "importers/csv_table.hpp"
#include "importers/interpolate.hpp"

namespace fs = std::filesystem;

namespace glint::importers {
namespace {

struct TiersRobot {
  int id;
  const char* name;
  const char* topic;  // odom.csv
  const char* body;   // mocap.csv
  const char* node;   // uwb_ranges.csv
};
constexpr TiersRobot kRobots[] = {{1, "turtlebot1", "/cali/turtle01/odom", "turtlebot1_cap", "n_7"},
                                  {3, "turtlebot3", "/cali/turtle03/odom", "turtlebot3_cap", "n_3"},
                                  {4, "turtlebot4", "/cali/turtle04/odom", "turtlebot4_cap", "n_4"},
                                  {5, "turtlebot5", "/cali/turtle05/odom", "turtlebot5_cap", "n_5"}};

constexpr double kMaxStampS = 4.1e9;  // message-time bound (sanity/bounds.hpp), s
constexpr int64_t kTruthPeriodUs = 20000;  // TRUTH at 50 Hz
constexpr int64_t kMocapGapUs = 200000;    // interpolate truth across at most this
constexpr int64_t kOdomGapUs = 500000;

struct MocapTrack {
  Series<Eigen::Vector3d> position_m;
  Series<double> yaw_rad;  // unwrapped
};

// odom.csv: per robot the wheel odometry. Its yaw column keeps its first value while the robots
// turn (checked against the motion capture: turtlebot1 turns by 2.5 rad, its odometry yaw stays
// 3.0412), so the heading in L_i is the integral of the odometry's yaw rate wz from 0 at the first
// row, and the body velocity is turned by it. A row without a sensor stamp (t_stamp 0, as turtlebot5's in the short bag) is timed by its
// bag time less the file's median bag delay; counted and noted.
void readOdometry(const std::string& path, Dataset* d, std::map<int, Series<double>>* odom_yaw) {
  const CsvTable t(path, {"t_bag", "t_stamp", "topic", "yaw", "vx_body", "vy_body", "wz"});
  std::vector<double> delays;
  for (size_t r = 0; r < t.rows(); ++r) {
    const double stamp = t.number(r, "t_stamp", 0.0, kMaxStampS);
    if (stamp > 0) delays.push_back(t.number(r, "t_bag", 0.0, kMaxStampS) - stamp);
  }
  std::sort(delays.begin(), delays.end());
  const double median_delay_s = delays.empty() ? 0.0 : delays[delays.size() / 2];
  std::map<std::string, int64_t> other_topics;
  int64_t unstamped = 0;
  for (size_t r = 0; r < t.rows(); ++r) {
    const std::string& topic = t.text(r, "topic");
    const TiersRobot* robot = nullptr;
    for (const auto& k : kRobots)
      if (topic == k.topic) robot = &k;
    if (!robot) {
      ++other_topics[topic];
      continue;
    }
    double stamp = t.number(r, "t_stamp", 0.0, kMaxStampS);
    if (stamp == 0) {
      if (delays.empty()) throw ImportError(t.where(r) + "no row has a sensor stamp (t_stamp): cannot time the odometry");
      stamp = t.number(r, "t_bag", 0.0, kMaxStampS) - median_delay_s;
      ++unstamped;
    }
    OdometrySample o;
    o.utime = secondsToUtime(stamp);
    t.number(r, "yaw", -4 * M_PI, 4 * M_PI);  // checked, not used (see above)
    const double vx = t.number(r, "vx_body", -50, 50), vy = t.number(r, "vy_body", -50, 50);
    o.yaw_rate_radps = t.number(r, "wz", -20, 20);
    o.height_m = 0.0;
    Robot& rb = *std::find_if(d->robots.begin(), d->robots.end(), [&](const Robot& x) { return x.id == robot->id; });
    if (!rb.odometry.empty() && o.utime <= rb.odometry.back().utime)
      throw ImportError(t.where(r) + topic + ": time not after the previous row's (t_stamp " + t.text(r, "t_stamp") + ")");
    if (!rb.odometry.empty()) {  // trapezoidal integral of the yaw rate
      const OdometrySample& prev = rb.odometry.back();
      o.yaw_rad = prev.yaw_rad + 0.5 * (prev.yaw_rate_radps + o.yaw_rate_radps) * ((o.utime - prev.utime) * 1e-6);
    }
    o.vel_mps = Eigen::Vector3d(std::cos(o.yaw_rad) * vx - std::sin(o.yaw_rad) * vy,
                                std::sin(o.yaw_rad) * vx + std::cos(o.yaw_rad) * vy, 0.0);
    rb.odometry.push_back(o);
    Series<double>& s = (*odom_yaw)[robot->id];
    s.utime.push_back(o.utime);
    s.value.push_back(o.yaw_rad);
  }
  d->count(path + " rows", static_cast<int64_t>(t.rows()));
  for (const auto& [topic, n] : other_topics) d->count("odometry rows of " + topic + " (no UWB node or mocap body known: not used)", n);
  if (unstamped > 0) {
    std::ostringstream os;
    os << unstamped << " odometry rows without a sensor stamp (t_stamp 0) timed by t_bag - " << median_delay_s
       << " s (the file's median bag delay)";
    d->notes.push_back(os.str());
  }
  for (auto& [id, s] : *odom_yaw) unwrapInPlace(&s.value);
}

std::map<std::string, MocapTrack> readMocap(const std::string& path, Dataset* d) {
  const CsvTable t(path, {"t_stamp", "body", "x", "y", "z", "yaw"});
  std::map<std::string, MocapTrack> tracks;
  int64_t unused = 0;
  for (size_t r = 0; r < t.rows(); ++r) {
    const std::string& body = t.text(r, "body");
    const bool known = std::any_of(std::begin(kRobots), std::end(kRobots), [&](const TiersRobot& k) { return body == k.body; });
    if (!known) {
      ++unused;
      continue;
    }
    const int64_t utime = secondsToUtime(t.number(r, "t_stamp", 1e-6, kMaxStampS));
    const Eigen::Vector3d p(t.number(r, "x", -1000, 1000), t.number(r, "y", -1000, 1000), t.number(r, "z", -1000, 1000));
    const double yaw = t.number(r, "yaw", -4 * M_PI, 4 * M_PI);
    MocapTrack& m = tracks[body];
    if (!m.yaw_rad.utime.empty() && utime <= m.yaw_rad.utime.back())
      throw ImportError(t.where(r) + body + ": time not after the previous row's");
    m.position_m.utime.push_back(utime);
    m.position_m.value.push_back(p);
    m.yaw_rad.utime.push_back(utime);
    m.yaw_rad.value.push_back(yaw);
  }
  for (auto& [body, m] : tracks) unwrapInPlace(&m.yaw_rad.value);
  d->count(path + " rows", static_cast<int64_t>(t.rows()));
  d->count("mocap rows of other bodies (chairs: not used)", unused);
  return tracks;
}

void readRanges(const std::string& path, Dataset* d) {
  const CsvTable t(path, {"t_stamp", "node_a", "node_b", "range_m"});
  std::map<std::string, int> node_to_id;
  for (const auto& k : kRobots) node_to_id[k.node] = k.id;
  int64_t anchor = 0;
  for (size_t r = 0; r < t.rows(); ++r) {
    const auto a = node_to_id.find(t.text(r, "node_a")), b = node_to_id.find(t.text(r, "node_b"));
    const double stamp = t.number(r, "t_stamp", 1e-6, kMaxStampS);
    const double range_m = t.number(r, "range_m", 0.0, 1000.0);
    if (a == node_to_id.end() || b == node_to_id.end()) {
      ++anchor;
      continue;
    }
    if (a->second == b->second) throw ImportError(t.where(r) + "a range from a node to itself");
    if (!(range_m > 0)) throw ImportError(t.where(r) + "column 'range_m': a range of 0 m");
    d->ranges.push_back(RangeSample{secondsToUtime(stamp), a->second, b->second, -1, -1, range_m});
  }
  // The file is in bag order, not sensor-time order: sorted (stable), nothing dropped.
  std::stable_sort(d->ranges.begin(), d->ranges.end(), [](const RangeSample& x, const RangeSample& y) { return x.utime < y.utime; });
  d->count(path + " rows", static_cast<int64_t>(t.rows()));
  d->count("ranges with a node on no known robot (fixed anchors: not used)", anchor);
  d->count("inter-robot ranges (used)", static_cast<int64_t>(d->ranges.size()));
}

// TRUTH at 50 Hz: mocap position and yaw, and the heading of L_i (mocap yaw − odometry yaw).
void buildTruth(const std::map<std::string, MocapTrack>& mocap, const std::map<int, Series<double>>& odom_yaw, Dataset* d) {
  int64_t first = INT64_MAX, last = INT64_MIN;
  for (const auto& [body, m] : mocap) {
    first = std::min(first, m.yaw_rad.utime.front());
    last = std::max(last, m.yaw_rad.utime.back());
  }
  if (first > last) throw ImportError("mocap.csv: no row of a known robot");
  for (int64_t t = (first / kTruthPeriodUs + 1) * kTruthPeriodUs; t <= last; t += kTruthPeriodUs) {
    TruthSample s;
    s.utime = t;
    for (const auto& k : kRobots) {
      const auto m = mocap.find(k.body);
      const auto o = odom_yaw.find(k.id);
      if (m == mocap.end() || o == odom_yaw.end()) continue;
      const auto p = m->second.position_m.at(t, kMocapGapUs);
      const auto yaw = m->second.yaw_rad.at(t, kMocapGapUs);
      const auto oy = o->second.at(t, kOdomGapUs);
      if (!p || !yaw || !oy) continue;
      s.robots[k.id] = TruthPose{*p, wrapPi(*yaw), wrapPi(*yaw - *oy)};
    }
    if (!s.robots.empty()) d->truth.push_back(std::move(s));
  }
}

}  // namespace

Dataset importTiers(const std::string& src_dir) {
  fs::path dir(src_dir);
  if (fs::exists(dir / "shortbag_csv" / "uwb_ranges.csv")) dir /= "shortbag_csv";
  if (!fs::is_directory(dir)) throw ImportError(src_dir + ": not a folder");
  Dataset d;
  d.format = "tiers";
  d.source = fs::absolute(dir).lexically_normal().string();
  for (const auto& k : kRobots) {
    Robot r;
    r.id = k.id;
    r.name = k.name;
    d.robots.push_back(r);
  }
  std::map<int, Series<double>> odom_yaw;
  readOdometry((dir / "odom.csv").string(), &d, &odom_yaw);
  const auto mocap = readMocap((dir / "mocap.csv").string(), &d);
  readRanges((dir / "uwb_ranges.csv").string(), &d);
  buildTruth(mocap, odom_yaw, &d);
  d.odometry = "the dataset's wheel odometry (body velocity and yaw rate; heading integrated from the yaw rate)";
  d.notes.push_back("odom.csv's yaw column does not follow the robots' turns: heading = integral of wz from 0");
  d.heights_measured = false;
  d.height = "unobserved: ground robots without a height sensor; heights sent as 0 (one floor), no vertical error reported";
  d.notes.push_back("robots (id name node): 1 turtlebot1 n_7, 3 turtlebot3 n_3, 4 turtlebot4 n_4, 5 turtlebot5 n_5");
  d.notes.push_back("antenna positions on the robots unknown: ranges taken as between the body origins");
  return d;
}

std::string describe(const Dataset& d) {
  std::ostringstream os;
  for (const auto& [what, n] : d.counts) os << "  " << n << "  " << what << "\n";
  for (const auto& n : d.notes) os << "  note: " << n << "\n";
  return os.str();
}

}  // namespace glint::importers

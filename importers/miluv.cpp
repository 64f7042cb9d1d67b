#include "importers/miluv.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <tuple>

#include "importers/csv_table.hpp"
#include "importers/interpolate.hpp"

namespace fs = std::filesystem;

namespace glint::importers {
namespace {

constexpr double kMaxStampS = 4.1e9;
constexpr int64_t kHalfWindowUs = 50000;   // central difference ±50 ms
constexpr int64_t kMocapGapUs = 200000;
constexpr int64_t kHeightGapUs = 500000;
constexpr int64_t kTruthPeriodUs = 20000;
constexpr double kMaxTagOffsetM = 5.0;

struct RobotData {
  Robot robot;
  Series<Eigen::Vector3d> position_m;  // W
  Series<double> yaw_rad;              // W, unwrapped
  Series<double> height_m;
  double frame_yaw_rad = 0.0;          // heading of L_i in W
};

// "[0.13189, -0.17245, -0.05249]" (or a YAML sequence) → the vector; throws naming the tag.
Eigen::Vector3d tagOffset(const YAML::Node& v, const std::string& where) {
  std::vector<double> xs;
  if (v.IsSequence()) {
    for (const auto& e : v) {
      double x = 0;
      if (!e.IsScalar() || !parseFinite(e.as<std::string>(), &x)) throw ImportError(where + ": not a number");
      xs.push_back(x);
    }
  } else if (v.IsScalar()) {
    std::string s = v.as<std::string>();
    for (char& c : s)
      if (c == '[' || c == ']' || c == ',') c = ' ';
    std::istringstream in(s);
    std::string tok;
    while (in >> tok) {
      double x = 0;
      if (!parseFinite(tok, &x)) throw ImportError(where + ": '" + tok + "' is not a finite number");
      xs.push_back(x);
    }
  }
  if (xs.size() != 3) throw ImportError(where + ": expected [x, y, z]");
  const Eigen::Vector3d l(xs[0], xs[1], xs[2]);
  if (l.cwiseAbs().maxCoeff() > kMaxTagOffsetM) throw ImportError(where + ": a lever arm beyond 5 m");
  return l;
}

// tags.yaml: robot name → (dataset tag id → lever arm).
std::map<std::string, std::map<int, Eigen::Vector3d>> readTags(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw ImportError(path + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  if (!root.IsMap()) throw ImportError(path + ": expected robot: {tag id: [x, y, z]}");
  std::map<std::string, std::map<int, Eigen::Vector3d>> tags;
  std::set<int> seen;
  for (const auto& robot : root) {
    const std::string name = robot.first.as<std::string>();
    if (!robot.second.IsMap()) throw ImportError(path + ": " + name + ": expected tag id: [x, y, z]");
    for (const auto& tag : robot.second) {
      const std::string where = path + ":" + std::to_string(tag.first.Mark().line + 1) + ": " + name + " tag " +
                                tag.first.as<std::string>();
      double id = 0;
      if (!parseFinite(tag.first.as<std::string>(), &id) || id != std::floor(id) || id < 0 || id > 1023)
        throw ImportError(where + ": a tag id must be an integer 0..1023");
      if (!seen.insert(static_cast<int>(id)).second) throw ImportError(where + ": tag id used twice");
      tags[name][static_cast<int>(id)] = tagOffset(tag.second, where);
    }
  }
  return tags;
}

void readMocap(const std::string& path, RobotData* rd, Dataset* d) {
  const CsvTable t(path, {"timestamp", "pose.position.x", "pose.position.y", "pose.position.z", "pose.orientation.x",
                          "pose.orientation.y", "pose.orientation.z", "pose.orientation.w"});
  for (size_t r = 0; r < t.rows(); ++r) {
    const int64_t utime = secondsToUtime(t.number(r, "timestamp", 0.0, kMaxStampS));
    const Eigen::Vector3d p(t.number(r, "pose.position.x", -1000, 1000), t.number(r, "pose.position.y", -1000, 1000),
                            t.number(r, "pose.position.z", -1000, 1000));
    const double qx = t.number(r, "pose.orientation.x", -1.01, 1.01), qy = t.number(r, "pose.orientation.y", -1.01, 1.01),
                 qz = t.number(r, "pose.orientation.z", -1.01, 1.01), qw = t.number(r, "pose.orientation.w", -1.01, 1.01);
    const double norm = std::sqrt(qx * qx + qy * qy + qz * qz + qw * qw);
    if (std::abs(norm - 1.0) > 0.01) throw ImportError(t.where(r) + "orientation quaternion not of unit length");
    if (!rd->position_m.utime.empty() && utime <= rd->position_m.utime.back())
      throw ImportError(t.where(r) + "time not after the previous row's");
    rd->position_m.utime.push_back(utime);
    rd->position_m.value.push_back(p);
    rd->yaw_rad.utime.push_back(utime);
    rd->yaw_rad.value.push_back(std::atan2(2 * (qw * qz + qx * qy), 1 - 2 * (qy * qy + qz * qz)));
  }
  if (t.rows() < 2) throw ImportError(path + ": fewer than two rows");
  unwrapInPlace(&rd->yaw_rad.value);
  d->count(path + " rows", static_cast<int64_t>(t.rows()));
}

void readHeight(const std::string& path, RobotData* rd, Dataset* d) {
  const CsvTable t(path, {"timestamp", "range"});
  for (size_t r = 0; r < t.rows(); ++r) {
    const int64_t utime = secondsToUtime(t.number(r, "timestamp", 0.0, kMaxStampS));
    const double h = t.number(r, "range", 0.0, 100.0);
    if (!rd->height_m.utime.empty() && utime <= rd->height_m.utime.back())
      throw ImportError(t.where(r) + "time not after the previous row's");
    rd->height_m.utime.push_back(utime);
    rd->height_m.value.push_back(h);
  }
  d->count(path + " rows", static_cast<int64_t>(t.rows()));
}

// Both robots' files hold an inter-robot range: keyed by (time, from, to), kept once.
using RangeKey = std::tuple<int64_t, int, int>;
void readRanges(const std::string& path, const std::map<int, std::pair<int, int>>& tag_owner,
                std::map<RangeKey, RangeSample>* ranges, int64_t* anchor_ranges, Dataset* d) {
  const CsvTable t(path, {"range", "from_id", "to_id", "timestamp"});
  for (size_t r = 0; r < t.rows(); ++r) {
    const int64_t utime = secondsToUtime(t.number(r, "timestamp", 0.0, kMaxStampS));
    const double range_m = t.number(r, "range", -1000.0, 1000.0);
    const double from = t.number(r, "from_id", 0, 1023), to = t.number(r, "to_id", 0, 1023);
    if (from != std::floor(from) || to != std::floor(to)) throw ImportError(t.where(r) + "a tag id must be an integer");
    const auto a = tag_owner.find(static_cast<int>(from)), b = tag_owner.find(static_cast<int>(to));
    if (a == tag_owner.end() || b == tag_owner.end()) {
      ++*anchor_ranges;
      continue;
    }
    if (a->second.first == b->second.first) throw ImportError(t.where(r) + "a range between two tags of one robot");
    if (!(range_m > 0)) throw ImportError(t.where(r) + "column 'range': " + t.text(r, "range") + " is not a positive range");
    const RangeSample s{utime, a->second.first, b->second.first, a->second.second, b->second.second, range_m};
    const auto [it, inserted] = ranges->emplace(RangeKey{utime, s.id_a, s.id_b}, s);
    if (!inserted && it->second.range_m != range_m)
      throw ImportError(t.where(r) + "the other robot's file holds this range with another value");
  }
  d->count(path + " rows", static_cast<int64_t>(t.rows()));
}

// The mocap-derived odometry of one robot at the given rate (see the header).
void makeOdometry(RobotData* rd, const MiluvOptions& opt, std::mt19937_64* rng, int64_t* no_height) {
  std::normal_distribution<double> noise(0.0, opt.odometry_noise_mps);
  const int64_t period_us = static_cast<int64_t>(std::llround(1e6 / opt.odometry_hz));
  const int64_t first = rd->position_m.utime.front() + kHalfWindowUs, last = rd->position_m.utime.back() - kHalfWindowUs;
  const double c = std::cos(rd->frame_yaw_rad), s = std::sin(rd->frame_yaw_rad);
  for (int64_t t = (first / period_us + 1) * period_us; t <= last; t += period_us) {
    const auto p0 = rd->position_m.at(t - kHalfWindowUs, kMocapGapUs), p1 = rd->position_m.at(t + kHalfWindowUs, kMocapGapUs);
    const auto y0 = rd->yaw_rad.at(t - kHalfWindowUs, kMocapGapUs), y1 = rd->yaw_rad.at(t + kHalfWindowUs, kMocapGapUs);
    const auto yaw = rd->yaw_rad.at(t, kMocapGapUs);
    const auto h = rd->height_m.at(t, kHeightGapUs);
    if (!p0 || !p1 || !y0 || !y1 || !yaw) continue;  // a mocap gap: no odometry (the agent would have none)
    if (!h) {
      ++*no_height;
      continue;
    }
    const Eigen::Vector3d v_w = (*p1 - *p0) / (2 * kHalfWindowUs * 1e-6);
    OdometrySample o;
    o.utime = t;
    o.vel_mps = Eigen::Vector3d(c * v_w.x() + s * v_w.y(), -s * v_w.x() + c * v_w.y(), v_w.z());
    for (int k = 0; k < 3; ++k) o.vel_mps[k] += noise(*rng);
    o.yaw_rad = wrapPi(*yaw - rd->frame_yaw_rad);
    o.yaw_rate_radps = (*y1 - *y0) / (2 * kHalfWindowUs * 1e-6);
    o.height_m = *h;
    rd->robot.odometry.push_back(o);
  }
}

void buildTruth(const std::vector<RobotData>& rds, Dataset* d) {
  int64_t first = INT64_MAX, last = INT64_MIN;
  for (const auto& rd : rds) {
    first = std::min(first, rd.position_m.utime.front());
    last = std::max(last, rd.position_m.utime.back());
  }
  for (int64_t t = (first / kTruthPeriodUs + 1) * kTruthPeriodUs; t <= last; t += kTruthPeriodUs) {
    TruthSample s;
    s.utime = t;
    for (const auto& rd : rds) {
      const auto p = rd.position_m.at(t, kMocapGapUs);
      const auto yaw = rd.yaw_rad.at(t, kMocapGapUs);
      if (p && yaw) s.robots[rd.robot.id] = TruthPose{*p, wrapPi(*yaw), rd.frame_yaw_rad};
    }
    if (!s.robots.empty()) d->truth.push_back(std::move(s));
  }
}

}  // namespace

Dataset importMiluv(const std::string& src_dir, const MiluvOptions& opt) {
  if (!(opt.odometry_noise_mps >= 0 && opt.odometry_noise_mps <= 1.0)) throw ImportError("odometry noise must be in [0, 1] m/s");
  if (!(opt.odometry_hz >= 1 && opt.odometry_hz <= 1000)) throw ImportError("odometry rate must be in [1, 1000] Hz");
  const fs::path dir(src_dir);
  if (!fs::is_directory(dir)) throw ImportError(src_dir + ": not a folder");
  Dataset d;
  d.format = "miluv";
  d.source = fs::absolute(dir).lexically_normal().string();
  const auto tags = readTags((dir / "tags.yaml").string());
  std::map<int, std::pair<int, int>> tag_owner;  // dataset tag id → (robot id, tag index on it)
  std::vector<RobotData> rds;
  std::mt19937_64 rng(opt.seed);
  std::uniform_real_distribution<double> offset(-M_PI, M_PI);
  for (const auto& [name, robot_tags] : tags) {
    double n = 0;
    if (name.size() != 6 || name.compare(0, 3, "ifo") != 0 || !parseFinite(name.substr(3), &n) || n < 0 || n > 999)
      throw ImportError((dir / "tags.yaml").string() + ": robot '" + name + "' is not named ifoNNN");
    RobotData rd;
    rd.robot.id = static_cast<int>(n);
    rd.robot.name = name;
    std::ostringstream map_note;
    map_note << name << " (id " << rd.robot.id << ") tags";
    int index = 0;
    for (const auto& [tag_id, lever] : robot_tags) {
      rd.robot.tags_m[index] = lever;
      tag_owner[tag_id] = {rd.robot.id, index};
      map_note << " " << tag_id << "->" << index;
      ++index;
    }
    d.notes.push_back(map_note.str());
    readMocap((dir / name / "mocap.csv").string(), &rd, &d);
    readHeight((dir / name / "height.csv").string(), &rd, &d);
    rd.frame_yaw_rad = wrapPi(rd.yaw_rad.value.front() + offset(rng));
    rds.push_back(std::move(rd));
  }
  if (rds.size() < 2) throw ImportError((dir / "tags.yaml").string() + ": fewer than two robots");
  std::map<RangeKey, RangeSample> ranges;
  int64_t anchor_ranges = 0, no_height = 0;
  for (const auto& rd : rds) readRanges((dir / rd.robot.name / "uwb_range.csv").string(), tag_owner, &ranges, &anchor_ranges, &d);
  d.count("ranges to nodes not in tags.yaml (anchors, positions not in the data: not used)", anchor_ranges);
  d.count("inter-robot ranges (each in both robots' files: used once)", static_cast<int64_t>(ranges.size()));
  for (const auto& [key, r] : ranges) d.ranges.push_back(r);
  std::mt19937_64 noise_rng(opt.seed + 1);
  for (auto& rd : rds) makeOdometry(&rd, opt, &noise_rng, &no_height);
  d.count("odometry samples without a range-finder height within 0.5 s (not made)", no_height);
  buildTruth(rds, &d);
  for (auto& rd : rds) d.robots.push_back(std::move(rd.robot));
  std::sort(d.robots.begin(), d.robots.end(), [](const Robot& a, const Robot& b) { return a.id < b.id; });
  d.mocap_derived_odometry = true;
  d.odometry_noise_mps = opt.odometry_noise_mps;
  std::ostringstream os;
  os << "mocap-derived odometry: body velocity from motion capture (central difference, +-50 ms) in a frame turned by "
        "each robot's initial yaw plus a random heading offset (seed "
     << opt.seed << "), white noise " << opt.odometry_noise_mps << " m/s per axis, " << opt.odometry_hz << " Hz";
  d.odometry = os.str();
  d.heights_measured = true;
  d.height = "measured: the downward range finder (height.csv)";
  return d;
}

}  // namespace glint::importers

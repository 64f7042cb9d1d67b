// The importers on the real excerpts in test/data (TIERS short bag, MILUV 20 s) and on damaged
// copies: every problem is an ImportError naming the file and the line.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "importers/csv_table.hpp"
#include "importers/dataset_log.hpp"
#include "importers/interpolate.hpp"
#include "importers/miluv.hpp"
#include "importers/tiers.hpp"
#include "runtime/log_file.hpp"
#include "test_data.hpp"

namespace fs = std::filesystem;
using glint::importers::Dataset;
using glint::importers::ImportError;

namespace {

fs::path tiersDir() { return glint::test::testDataDir() / "tiers-uwb" / "shortbag_csv"; }
fs::path miluvDir() { return glint::test::testDataDir() / "miluv-excerpt"; }

// A scratch copy of a data folder, to damage.
fs::path copyOf(const fs::path& src, const std::string& name) {
  const fs::path dst = fs::temp_directory_path() / ("glint_import_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dst);
  fs::copy(src, dst, fs::copy_options::recursive);
  return dst;
}

std::vector<std::string> readLines(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}
void writeLines(const fs::path& p, const std::vector<std::string>& lines) {
  std::ofstream out(p, std::ios::trunc);
  for (const auto& l : lines) out << l << "\n";
}

// The error message of f(), or "" when it does not throw ImportError.
template <typename F>
std::string importErrorOf(F f) {
  try {
    f();
  } catch (const ImportError& e) {
    return e.what();
  }
  return "";
}

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

const glint::importers::TruthPose* truthAt(const Dataset& d, int64_t utime, int id) {
  const auto it = std::lower_bound(d.truth.begin(), d.truth.end(), utime,
                                   [](const glint::importers::TruthSample& s, int64_t t) { return s.utime < t; });
  if (it == d.truth.end() || it->utime - utime > 20000) return nullptr;
  const auto r = it->robots.find(id);
  return r == it->robots.end() ? nullptr : &r->second;
}

}  // namespace

TEST(CsvTable, SplitsQuotedFieldsAndRefusesUnterminatedQuotes) {
  std::vector<std::string> f;
  ASSERT_TRUE(glint::importers::splitCsvLine("1.5,\"(11, 2)\",[1 2 3],", &f));
  ASSERT_EQ(f.size(), 4u);
  EXPECT_EQ(f[1], "(11, 2)");
  EXPECT_EQ(f[2], "[1 2 3]");
  EXPECT_EQ(f[3], "");
  EXPECT_FALSE(glint::importers::splitCsvLine("1,\"(11, 2", &f));
  double v = 0;
  EXPECT_TRUE(glint::importers::parseFinite(" 2.5 ", &v));
  EXPECT_EQ(v, 2.5);
  for (const char* bad : {"", "nan", "inf", "-inf", "1e999", "2.5x", "0x"}) EXPECT_FALSE(glint::importers::parseFinite(bad, &v)) << bad;
}

TEST(TiersImport, RealShortBagRangesAgreeWithMocapWithTheDocumentedBias) {
  const Dataset d = glint::importers::importTiers(tiersDir().string());
  ASSERT_EQ(d.robots.size(), 4u);
  EXPECT_EQ(d.ranges.size(), 880u);  // inter-robot only; 3140 anchor ranges counted, not used
  EXPECT_FALSE(d.heights_measured);
  EXPECT_FALSE(d.mocap_derived_odometry);
  EXPECT_TRUE(std::is_sorted(d.ranges.begin(), d.ranges.end(),
                             [](const auto& a, const auto& b) { return a.utime < b.utime; }));
  // The moving pair 1-3: range minus the mocap distance, a +0.2..0.5 m bias (data README).
  std::vector<double> diff;
  for (const auto& r : d.ranges) {
    if (!((r.id_a == 1 && r.id_b == 3) || (r.id_a == 3 && r.id_b == 1))) continue;
    const auto* a = truthAt(d, r.utime, r.id_a);
    const auto* b = truthAt(d, r.utime, r.id_b);
    if (a && b) diff.push_back(r.range_m - (a->position_m - b->position_m).head<2>().norm());
  }
  ASSERT_GT(diff.size(), 100u);
  EXPECT_GT(median(diff), 0.1);
  EXPECT_LT(median(diff), 0.6);
  // Wheel odometry turned into L_i: its speed matches the mocap's for the moving turtlebot1.
  const auto& tb1 = *std::find_if(d.robots.begin(), d.robots.end(), [](const auto& r) { return r.id == 1; });
  ASSERT_GT(tb1.odometry.size(), 300u);
  double max_speed = 0;
  for (const auto& o : tb1.odometry) max_speed = std::max(max_speed, o.vel_mps.norm());
  EXPECT_GT(max_speed, 0.05);
  EXPECT_LT(max_speed, 1.0);
  // turtlebot5's odometry has no sensor stamps: timed by the bag, and said so.
  EXPECT_TRUE(std::any_of(d.notes.begin(), d.notes.end(), [](const auto& n) { return n.find("t_stamp 0") != std::string::npos; }));
}

TEST(MiluvImport, RealExcerptRangesAgreeWithMocapThroughTheLeverArms) {
  const Dataset d = glint::importers::importMiluv(miluvDir().string());
  ASSERT_EQ(d.robots.size(), 3u);
  EXPECT_EQ(d.ranges.size(), 30u);  // each inter-robot range once (both robots' files hold it)
  EXPECT_TRUE(d.mocap_derived_odometry);
  EXPECT_TRUE(d.heights_measured);
  for (const auto& r : d.robots) EXPECT_EQ(r.tags_m.size(), 2u) << r.name;
  // Range vs the mocap distance between the two tags (lever arms turned by the mocap yaw):
  // the bias-corrected MILUV ranges fit to a few decimetres; between the body origins they fit worse.
  std::vector<double> with_arms, without;
  for (const auto& r : d.ranges) {
    const auto* a = truthAt(d, r.utime, r.id_a);
    const auto* b = truthAt(d, r.utime, r.id_b);
    if (!a || !b) continue;
    const auto& ra = *std::find_if(d.robots.begin(), d.robots.end(), [&](const auto& x) { return x.id == r.id_a; });
    const auto& rb = *std::find_if(d.robots.begin(), d.robots.end(), [&](const auto& x) { return x.id == r.id_b; });
    const Eigen::Vector3d ta = a->position_m + Eigen::AngleAxisd(a->yaw_rad, Eigen::Vector3d::UnitZ()) * ra.tags_m.at(r.tag_a);
    const Eigen::Vector3d tb = b->position_m + Eigen::AngleAxisd(b->yaw_rad, Eigen::Vector3d::UnitZ()) * rb.tags_m.at(r.tag_b);
    with_arms.push_back(std::abs(r.range_m - (ta - tb).norm()));
    without.push_back(std::abs(r.range_m - (a->position_m - b->position_m).norm()));
  }
  ASSERT_GE(with_arms.size(), 25u);
  EXPECT_LT(median(with_arms), 0.15);
  EXPECT_LT(median(with_arms), median(without));
  // Mocap-derived velocity: the stated white noise on the truth's own velocity, in the turned frame.
  const auto& r1 = d.robots.front();
  ASSERT_GT(r1.odometry.size(), 800u);
  double sum_sq = 0;
  int n = 0;
  for (size_t k = 1; k + 1 < r1.odometry.size(); ++k) {
    const auto* p0 = truthAt(d, r1.odometry[k].utime - 100000, r1.id);
    const auto* p1 = truthAt(d, r1.odometry[k].utime + 100000, r1.id);
    if (!p0 || !p1) continue;
    const Eigen::Vector3d v_w = (p1->position_m - p0->position_m) / 0.2;
    const Eigen::Vector3d v_l = Eigen::AngleAxisd(-p0->frame_yaw_rad, Eigen::Vector3d::UnitZ()) * v_w;
    sum_sq += (r1.odometry[k].vel_mps - v_l).head<2>().squaredNorm() / 2;
    ++n;
  }
  ASSERT_GT(n, 500);
  EXPECT_NEAR(std::sqrt(sum_sq / n), 0.05, 0.02);
  // The heights are the range finder's (0.29 .. 1.04 m on ifo001).
  for (const auto& o : r1.odometry) {
    EXPECT_GE(o.height_m, 0.28);
    EXPECT_LE(o.height_m, 1.05);
  }
}

TEST(TiersImport, TruncatedFileNamesFileAndLine) {
  const fs::path dir = copyOf(tiersDir(), "trunc");
  auto lines = readLines(dir / "odom.csv");
  const size_t keep = lines.size() / 2;
  lines.resize(keep);
  lines.back() = lines.back().substr(0, lines.back().size() / 2);  // cut mid-row
  writeLines(dir / "odom.csv", lines);
  const std::string err = importErrorOf([&] { glint::importers::importTiers(dir.string()); });
  EXPECT_NE(err.find("odom.csv:" + std::to_string(keep) + ":"), std::string::npos) << err;
  EXPECT_NE(err.find("fields"), std::string::npos) << err;
  fs::remove_all(dir);
}

TEST(TiersImport, WrongColumnsAreNamed) {
  const fs::path dir = copyOf(tiersDir(), "cols");
  auto lines = readLines(dir / "uwb_ranges.csv");
  lines[0] = "t_bag,t_stamp,node_a,node_b,distance";
  writeLines(dir / "uwb_ranges.csv", lines);
  const std::string err = importErrorOf([&] { glint::importers::importTiers(dir.string()); });
  EXPECT_NE(err.find("uwb_ranges.csv:1: no column 'range_m'"), std::string::npos) << err;
  fs::remove_all(dir);
}

TEST(TiersImport, NonFiniteAndAbsurdValuesNameFileLineAndColumn) {
  struct Case {
    const char* file;
    size_t line;  // 1-based
    std::string column, value, expect;
  };
  const std::vector<Case> cases = {
      {"uwb_ranges.csv", 7, "range_m", "nan", "column 'range_m': 'nan' is not a finite number"},
      {"uwb_ranges.csv", 9, "range_m", "5000", "column 'range_m': 5000 is out of"},
      {"odom.csv", 11, "vx_body", "1e300", "column 'vx_body': 1e300 is out of"},
      {"odom.csv", 12, "wz", "inf", "column 'wz': 'inf' is not a finite number"},
      {"mocap.csv", 23, "x", "abc", "column 'x': 'abc' is not a finite number"},
  };
  for (const auto& c : cases) {
    const fs::path dir = copyOf(tiersDir(), "bad");
    auto lines = readLines(dir / c.file);
    std::vector<std::string> header, row;
    glint::importers::splitCsvLine(lines[0], &header);
    glint::importers::splitCsvLine(lines[c.line - 1], &row);
    const size_t col = static_cast<size_t>(std::find(header.begin(), header.end(), c.column) - header.begin());
    ASSERT_LT(col, header.size());
    row[col] = c.value;
    std::string joined;
    for (size_t k = 0; k < row.size(); ++k) joined += (k ? "," : "") + row[k];
    lines[c.line - 1] = joined;
    writeLines(dir / c.file, lines);
    const std::string err = importErrorOf([&] { glint::importers::importTiers(dir.string()); });
    EXPECT_NE(err.find(std::string(c.file) + ":" + std::to_string(c.line) + ": " + c.expect), std::string::npos)
        << c.file << " line " << c.line << ": " << err;
    fs::remove_all(dir);
  }
}

TEST(MiluvImport, DamagedFilesNameFileAndLine) {
  {  // a truncated mocap row
    const fs::path dir = copyOf(miluvDir(), "mtrunc");
    auto lines = readLines(dir / "ifo002" / "mocap.csv");
    lines.resize(100);
    lines.back() = lines.back().substr(0, 30);
    writeLines(dir / "ifo002" / "mocap.csv", lines);
    const std::string err = importErrorOf([&] { glint::importers::importMiluv(dir.string()); });
    EXPECT_NE(err.find("ifo002/mocap.csv:100:"), std::string::npos) << err;
    fs::remove_all(dir);
  }
  {  // a missing column
    const fs::path dir = copyOf(miluvDir(), "mcol");
    auto lines = readLines(dir / "ifo001" / "height.csv");
    lines[0] = "timestamp,height";
    writeLines(dir / "ifo001" / "height.csv", lines);
    const std::string err = importErrorOf([&] { glint::importers::importMiluv(dir.string()); });
    EXPECT_NE(err.find("ifo001/height.csv:1: no column 'range'"), std::string::npos) << err;
    fs::remove_all(dir);
  }
  {  // a quaternion that is not one, and a negative inter-robot range
    const fs::path dir = copyOf(miluvDir(), "mval");
    auto lines = readLines(dir / "ifo003" / "mocap.csv");
    std::vector<std::string> row;
    glint::importers::splitCsvLine(lines[41], &row);
    row[7] = "3.0";  // pose.orientation.w
    std::string joined;
    for (size_t k = 0; k < row.size(); ++k) joined += (k ? "," : "") + row[k];
    lines[41] = joined;
    writeLines(dir / "ifo003" / "mocap.csv", lines);
    const std::string err = importErrorOf([&] { glint::importers::importMiluv(dir.string()); });
    EXPECT_NE(err.find("ifo003/mocap.csv:42: column 'pose.orientation.w': 3.0 is out of"), std::string::npos) << err;
    fs::remove_all(dir);
  }
  {  // a tag offset that is not a number
    const fs::path dir = copyOf(miluvDir(), "mtag");
    std::ofstream(dir / "tags.yaml") << "ifo001:\n  \"10\": \"[0.1, abc, 0]\"\n  \"11\": \"[0, 0, 0]\"\nifo002:\n  \"20\": \"[0, 0, 0]\"\n";
    const std::string err = importErrorOf([&] { glint::importers::importMiluv(dir.string()); });
    EXPECT_NE(err.find("tags.yaml:2: ifo001 tag 10: 'abc' is not a finite number"), std::string::npos) << err;
    fs::remove_all(dir);
  }
  EXPECT_NE(importErrorOf([] { glint::importers::importMiluv("/nonexistent/miluv"); }).find("not a folder"), std::string::npos);
}

TEST(ImportLog, WritesEveryMessageInTimeOrder) {
  const Dataset d = glint::importers::importMiluv(miluvDir().string());
  const fs::path out = fs::temp_directory_path() / ("glint_import_log_" + std::to_string(::getpid()) + ".lcmlog");
  const auto c = glint::importers::writeDatasetLog(d, out.string());
  EXPECT_EQ(c.ranges, 30);
  EXPECT_EQ(c.refused, 0) << (c.refusals.empty() ? "" : c.refusals.front());
  EXPECT_GT(c.agent_states, 3 * 180);  // 10 Hz over ~19 s, three robots
  EXPECT_EQ(c.truth, static_cast<int64_t>(d.truth.size()));
  glint::runtime::LogReader reader(out.string());
  glint::runtime::LogRecord rec;
  int64_t last = -1, n = 0;
  std::string first;
  while (reader.next(&rec)) {
    if (n == 0) first = rec.channel;
    EXPECT_GE(rec.timestamp_us, last);
    last = rec.timestamp_us;
    ++n;
  }
  EXPECT_EQ(first, "DATASET");
  EXPECT_EQ(n, 1 + c.odometry + c.ranges + c.agent_states + c.truth);
  fs::remove(out);
}

// The data sets copied into test/data are there, with their licence and README, and have the
// columns their READMEs describe (a bare clone must carry them).
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "test_data.hpp"

namespace fs = std::filesystem;
using glint::test::testDataDir;

namespace {
std::string firstLine(const fs::path& p) {
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);
  if (!line.empty() && line.back() == '\r') line.pop_back();
  return line;
}

std::size_t lines(const fs::path& p) {
  std::ifstream in(p);
  std::size_t n = 0;
  for (std::string line; std::getline(in, line);) ++n;
  return n;
}
}  // namespace

TEST(TestData, EverySetHasLicenceAndReadme) {
  for (const char* set : {"ocamcalib", "tiers-uwb", "miluv-excerpt"}) {
    EXPECT_TRUE(fs::exists(testDataDir() / set / "LICENSE")) << set;
    EXPECT_TRUE(fs::exists(testDataDir() / set / "README.md")) << set;
  }
}

TEST(TestData, OcamCalibMatchesTheShippedDefault) {
  const fs::path p = testDataDir() / "ocamcalib" / "calib_results_bf_uv_fe.txt";
  ASSERT_TRUE(fs::exists(p));
  std::ifstream a(p), b(glint::test::defaultCalib());
  const std::string sa((std::istreambuf_iterator<char>(a)), {}), sb((std::istreambuf_iterator<char>(b)), {});
  EXPECT_EQ(sa, sb);
}

TEST(TestData, TiersColumns) {
  const fs::path d = testDataDir() / "tiers-uwb" / "shortbag_csv";
  EXPECT_EQ(firstLine(d / "uwb_ranges.csv"), "t_bag,t_stamp,node_a,node_b,range_m");
  EXPECT_EQ(firstLine(d / "odom.csv"), "t_bag,t_stamp,topic,x,y,z,yaw,vx_body,vy_body,wz");
  EXPECT_EQ(firstLine(d / "mocap.csv"), "t_bag,t_stamp,body,x,y,z,qx,qy,qz,qw,yaw");
  EXPECT_GT(lines(d / "uwb_ranges.csv"), 1000u);
}

TEST(TestData, MiluvColumns) {
  const fs::path d = testDataDir() / "miluv-excerpt";
  EXPECT_TRUE(fs::exists(d / "tags.yaml"));
  for (const char* robot : {"ifo001", "ifo002", "ifo003"}) {
    EXPECT_EQ(firstLine(d / robot / "height.csv"), "timestamp,range") << robot;
    EXPECT_EQ(firstLine(d / robot / "mocap.csv").rfind("timestamp,pose.position.x", 0), 0u) << robot;
    const std::string uwb = firstLine(d / robot / "uwb_range.csv");
    EXPECT_EQ(uwb.rfind("range,from_id,to_id", 0), 0u) << robot;
    EXPECT_NE(uwb.find(",timestamp"), std::string::npos) << robot;
  }
}

// glint-ocam and glint-detect, run as processes.
#include <gtest/gtest.h>

#include <algorithm>
#include <unistd.h>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>

#include "test_data.hpp"

namespace fs = std::filesystem;

namespace {

const char* kDefault = GLINT_SOURCE_DIR "/config/cameras/calib_results_bf_uv_fe.txt";

struct ToolRun {
  int status;
  std::string out, err;
};

ToolRun run(const std::string& cmd, const std::string& input) {
  const fs::path tmp = fs::temp_directory_path() / ("glint_vision_tool_" + std::to_string(::getpid()));
  {
    std::ofstream(tmp.string() + ".in") << input;
  }
  const std::string full = cmd + " < " + tmp.string() + ".in > " + tmp.string() + ".out 2> " + tmp.string() + ".err";
  const int rc = std::system(full.c_str());
  auto slurp = [](const std::string& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  };
  ToolRun r{WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, slurp(tmp.string() + ".out"), slurp(tmp.string() + ".err")};
  for (const char* ext : {".in", ".out", ".err"}) fs::remove(tmp.string() + ext);
  return r;
}

}  // namespace

TEST(Tools, OcamCam2WorldWithHeaderAndBadRows) {
  const ToolRun r = run(std::string(GLINT_OCAM_BIN) + " " + kDefault + " cam2world",
                    "row,col\n229.581672,364.430465\n12,abc\n1,2,3\n0,0\n");
  EXPECT_EQ(r.status, 1);  // bad rows were reported
  EXPECT_EQ(r.out,
            "X,Y,Z\n0.000000000000,0.000000000000,-1.000000000000\n"
            "-0.523140724588,-0.830744121857,0.190231401921\n");
  EXPECT_NE(r.err.find("line 3"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("line 4"), std::string::npos) << r.err;
}

TEST(Tools, OcamWorld2CamNoHeader) {
  const ToolRun r = run(std::string(GLINT_OCAM_BIN) + " " + kDefault + " world2cam",
                    "0.3,0.4,-0.866\n0,0,0\n1,0,0\n");
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.out, "310.492606232,472.266791489\n618.261226070,364.369072908\n");
  EXPECT_NE(r.err.find("line 2"), std::string::npos) << r.err;
  const ToolRun ok = run(std::string(GLINT_OCAM_BIN) + " " + kDefault + " world2cam", "X,Y,Z\n0,0,-1\n");
  EXPECT_EQ(ok.status, 0);
  EXPECT_EQ(ok.out, "row,col\n229.581672000,364.430465000\n");
}

TEST(Tools, OcamRejectsMalformedCalibration) {
  const fs::path bad = fs::temp_directory_path() / "glint_bad_calib.txt";
  std::ofstream(bad) << "# x\n\n5 -259 0 1\n";
  const ToolRun r = run(std::string(GLINT_OCAM_BIN) + " " + bad.string() + " cam2world", "");
  fs::remove(bad);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find(":3: forward polynomial: expected 5 coefficients, found 3"), std::string::npos) << r.err;
}

TEST(Tools, DetectCsv) {
  const fs::path img = glint::test::sharedDataDir() / "uv-led-grid" / "image_01.jpg";
  GLINT_SKIP_WITHOUT_SHARED(img);
  const ToolRun r = run(std::string(GLINT_DETECT_BIN) + " --threshold 50 " + img.string() + " /nonexistent.png", "");
  EXPECT_EQ(r.status, 1);  // the missing image
  std::istringstream in(r.out);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "image,row,col,area,class");
  int rows = 0;
  while (std::getline(in, line)) {
    ++rows;
    EXPECT_EQ(line.rfind(img.string() + ",", 0), 0u) << line;
    EXPECT_EQ(std::count(line.begin(), line.end(), ','), 4) << line;
  }
  EXPECT_EQ(rows, 48);
  EXPECT_NE(r.err.find("/nonexistent.png"), std::string::npos);
}

// Hostile images: the blob cap (a frame of tens of thousands of specks would make tracking and
// pairing quadratic), and glint-detect's checks before decoding (a tiny PNG declaring 10^10
// pixels), its 16-bit and colour conversions and its option checks.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <opencv2/imgcodecs.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "vision/detector.hpp"
#include "vision/image_header.hpp"

namespace fs = std::filesystem;
namespace gv = glint::vision;

namespace {

// 800 x 800, a lit pixel every 4 px in both directions: 40000 isolated blobs.
cv::Mat specks() {
  cv::Mat img(800, 800, CV_8UC1, cv::Scalar(0));
  for (int r = 0; r < 800; r += 4)
    for (int c = 0; c < 800; c += 4) img.at<uint8_t>(r, c) = 200;
  return img;
}

struct ToolResult {
  int status;
  std::string out, err;
};

ToolResult detect(const std::string& args) {
  const std::string base = (fs::temp_directory_path() / ("glint_detect_limits_" + std::to_string(::getpid()))).string();
  const int rc = std::system((std::string(GLINT_DETECT_BIN) + " " + args + " > " + base + ".out 2> " + base + ".err").c_str());
  auto slurp = [](const std::string& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  };
  ToolResult r{WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, slurp(base + ".out"), slurp(base + ".err")};
  fs::remove(base + ".out");
  fs::remove(base + ".err");
  return r;
}

int dataRows(const std::string& csv) {
  int n = 0;
  for (char c : csv) n += c == '\n';
  return n - 1;  // the header
}

std::string tmpFile(const std::string& name) {
  return (fs::temp_directory_path() / ("glint_" + std::to_string(::getpid()) + "_" + name)).string();
}

}  // namespace

TEST(DetectorLimits, FortyThousandSpecksAreCappedWithACount) {
  gv::DetectorConfig cfg;
  int capped = -1;
  const auto blobs = gv::detectSingleFrame(specks(), cfg, nullptr, 0.0, 0.0, &capped);
  EXPECT_EQ(blobs.size(), 512u);
  EXPECT_EQ(capped, 40000 - 512);
  gv::Detector d(cfg);
  d.process(specks(), 0);
  EXPECT_EQ(d.cappedCount(), 40000 - 512);
  d.process(cv::Mat(800, 800, CV_8UC1, cv::Scalar(0)), 1);
  EXPECT_EQ(d.cappedCount(), 0);
}

TEST(DetectorLimits, TheLargestBlobsAreKept) {
  cv::Mat img = specks();
  // Five 3x3 markers among the specks (on rows/columns the specks leave dark).
  for (int k = 0; k < 5; ++k) img(cv::Rect(101 + 120 * k, 301, 3, 3)).setTo(200);
  gv::DetectorConfig cfg;
  cfg.max_blobs = 20;
  int capped = 0;
  const auto blobs = gv::detectSingleFrame(img, cfg, nullptr, 0.0, 0.0, &capped);
  ASSERT_EQ(blobs.size(), 20u);
  int big = 0;
  for (const auto& b : blobs) big += b.area_px >= 9;
  EXPECT_EQ(big, 5);
  EXPECT_GT(capped, 30000);
}

TEST(DetectorLimits, FramesUnderTheCapAreUnchanged) {
  cv::Mat img(200, 200, CV_8UC1, cv::Scalar(0));
  for (int k = 0; k < 30; ++k) img(cv::Rect(5 + 6 * k, 20 + 5 * k, 2, 2)).setTo(180);
  gv::DetectorConfig capped_cfg, open_cfg;
  open_cfg.max_blobs = 100000;
  int capped = -1;
  const auto a = gv::detectSingleFrame(img, capped_cfg, nullptr, 0.0, 0.0, &capped);
  const auto b = gv::detectSingleFrame(img, open_cfg);
  EXPECT_EQ(capped, 0);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].row, b[k].row);
    EXPECT_EQ(a[k].col, b[k].col);
    EXPECT_EQ(a[k].cls, b[k].cls);
    EXPECT_EQ(a[k].partner, b[k].partner);
  }
}

TEST(ImageHeader, ReadsDeclaredSizesWithoutDecoding) {
  const std::string png = tmpFile("h.png"), jpg = tmpFile("h.jpg"), bmp = tmpFile("h.bmp"), pgm = tmpFile("h.pgm");
  const cv::Mat img(37, 53, CV_8UC3, cv::Scalar(10, 20, 30));
  ASSERT_TRUE(cv::imwrite(png, img));
  ASSERT_TRUE(cv::imwrite(jpg, img));
  ASSERT_TRUE(cv::imwrite(bmp, img));
  cv::Mat grey16(37, 53, CV_16UC1, cv::Scalar(1000));
  ASSERT_TRUE(cv::imwrite(pgm, grey16));
  for (const auto& [path, format] : {std::pair{png, "png"}, {jpg, "jpeg"}, {bmp, "bmp"}, {pgm, "pnm"}}) {
    std::string why;
    const auto h = gv::readImageHeader(path, &why);
    ASSERT_TRUE(h) << path << ": " << why;
    EXPECT_EQ(h->format, format);
    EXPECT_EQ(h->width, 53) << path;
    EXPECT_EQ(h->height, 37) << path;
    fs::remove(path);
  }
  std::string why;
  EXPECT_FALSE(gv::readImageHeader("/nonexistent.png", &why));
  std::ofstream(tmpFile("h.txt")) << "hello";
  EXPECT_FALSE(gv::readImageHeader(tmpFile("h.txt"), &why));
  EXPECT_NE(why.find("not a PNG"), std::string::npos) << why;
  fs::remove(tmpFile("h.txt"));
}

TEST(DetectTool, RefusesAHugeDeclaredImageBeforeDecoding) {
  // 74 bytes: signature, an IHDR declaring 100000 x 100000 grey pixels, a tiny IDAT and IEND.
  const unsigned char bytes[] = {
      0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n',                                      // signature
      0, 0, 0, 13, 'I', 'H', 'D', 'R', 0, 1, 0x86, 0xa0, 0, 1, 0x86, 0xa0, 8, 0, 0, 0, 0,  // 100000 x 100000
      0x2b, 0x4e, 0x4d, 0x5c,                                                           // CRC
      0, 0, 0, 17, 'I', 'D', 'A', 'T', 0x78, 0x9c, 0x63, 0x60, 0, 0, 0, 2, 0, 1, 0, 0, 0, 0, 0, 0, 0,
      0xde, 0xad, 0xbe, 0xef,                                                           // CRC (wrong)
      0, 0, 0, 0, 'I', 'E', 'N', 'D', 0xae, 0x42, 0x60, 0x82};
  ASSERT_EQ(sizeof(bytes), 74u);
  const std::string path = tmpFile("huge.png");
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(bytes), sizeof(bytes));
  const ToolResult r = detect(path);
  fs::remove(path);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("declares 100000x100000 pixels: more than --max-pixels"), std::string::npos) << r.err;
  EXPECT_EQ(dataRows(r.out), 0);
}

TEST(DetectTool, CapsSpecksWithAReason) {
  const std::string path = tmpFile("specks.png");
  ASSERT_TRUE(cv::imwrite(path, specks()));
  const ToolResult r = detect(path);
  fs::remove(path);
  EXPECT_EQ(r.status, 0);
  EXPECT_EQ(dataRows(r.out), 512);
  EXPECT_NE(r.err.find("40000 blobs, more than --max-blobs 512: the largest kept, 39488 dropped"), std::string::npos)
      << r.err;
}

TEST(DetectTool, SixteenBitAndColourAreConverted) {
  cv::Mat deep(64, 64, CV_16UC1, cv::Scalar(20));
  deep(cv::Rect(30, 30, 3, 3)).setTo(1000);  // a 10-bit sensor's LED
  const std::string p16 = tmpFile("deep.png");
  ASSERT_TRUE(cv::imwrite(p16, deep));
  const ToolResult full = detect(p16);
  EXPECT_EQ(full.status, 0);
  EXPECT_EQ(dataRows(full.out), 0);
  EXPECT_NE(full.err.find("brightest pixel 1000 becomes 4, not above the threshold 40: nothing can be lit (give --bits)"), std::string::npos) << full.err;
  const ToolResult ten = detect("--bits 10 " + p16);
  EXPECT_EQ(ten.status, 0);
  EXPECT_EQ(dataRows(ten.out), 1) << ten.out << ten.err;
  EXPECT_NE(ten.err.find("16-bit image scaled to 8 bits (--bits 10)"), std::string::npos) << ten.err;
  fs::remove(p16);

  cv::Mat colour(64, 64, CV_8UC3, cv::Scalar(0, 0, 0));
  colour(cv::Rect(10, 10, 3, 3)).setTo(cv::Scalar(255, 255, 255));
  colour(cv::Rect(40, 10, 3, 3)).setTo(cv::Scalar(255, 255, 255));
  const std::string pc = tmpFile("colour.png");
  ASSERT_TRUE(cv::imwrite(pc, colour));
  const ToolResult c = detect(pc);
  fs::remove(pc);
  EXPECT_EQ(c.status, 0);
  EXPECT_EQ(dataRows(c.out), 2);
  EXPECT_NE(c.err.find("colour image converted to grey"), std::string::npos) << c.err;
}

TEST(DetectTool, OptionsAreChecked) {
  for (const char* bad : {"--threshold nan", "--threshold 300", "--max-blobs 0", "--max-pixels inf", "--bits 20",
                          "--roll 1e308", "--min-area -1"}) {
    const ToolResult r = detect(std::string(bad) + " /nonexistent.png");
    EXPECT_EQ(r.status, 2) << bad << ": " << r.err;
    EXPECT_FALSE(r.err.empty()) << bad;
  }
}

// glint-ocam CALIB cam2world|world2cam
//   cam2world: stdin CSV rows "row,col" -> stdout "X,Y,Z" (unit vector, OCamCalib model frame)
//   world2cam: stdin CSV rows "X,Y,Z"   -> stdout "row,col"
// An optional header line (first line, not numeric) is answered with the output header. A bad
// row is reported on stderr with its line number and skipped; the exit status is then 1 (2: a
// rejected command line or calibration).
#include <CLI/CLI.hpp>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "runtime/cli_checks.hpp"
#include "vision/ocam_model.hpp"

namespace {

// Splits on commas and parses every field as a finite double.
bool parseRow(const std::string& line, std::vector<double>& out, std::string& why) {
  out.clear();
  std::stringstream ss(line);
  std::string field;
  while (std::getline(ss, field, ',')) {
    const auto b = field.find_first_not_of(" \t\r");
    const auto e = field.find_last_not_of(" \t\r");
    const std::string f = b == std::string::npos ? "" : field.substr(b, e - b + 1);
    errno = 0;
    char* end = nullptr;
    const double v = std::strtod(f.c_str(), &end);
    if (f.empty() || end != f.c_str() + f.size() || errno == ERANGE || !std::isfinite(v)) {
      why = "field '" + f + "' is not a finite number";
      return false;
    }
    out.push_back(v);
  }
  if (!line.empty() && line.back() == ',') {
    why = "empty last field";
    return false;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"OCamCalib camera model: cam2world / world2cam on stdin CSV rows"};
  std::string calib, mode;
  app.add_option("CALIB", calib, "OCamCalib calibration file")->required()->check(CLI::ExistingFile);
  app.add_option("MODE", mode, "cam2world or world2cam")
      ->required()
      ->check(CLI::IsMember({"cam2world", "world2cam"}));
  if (const int code = glint::runtime::cli::parse(app, argc, argv); code >= 0) return code;

  glint::vision::OcamModel model;
  try {
    model = glint::vision::OcamModel::fromFile(calib);
  } catch (const std::exception& e) {
    std::cerr << "glint-ocam: " << e.what() << "\n";
    return 2;
  }
  const bool to_world = mode == "cam2world";
  const std::size_t want = to_world ? 2 : 3;

  std::string line, why;
  std::vector<double> v;
  int line_no = 0, bad = 0;
  bool first = true;
  while (std::getline(std::cin, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    const bool numeric = parseRow(line, v, why);
    if (first) {
      first = false;
      if (!numeric && line.find_first_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ") !=
                          std::string::npos &&
          line.find_first_of("0123456789") == std::string::npos) {
        std::printf("%s\n", to_world ? "X,Y,Z" : "row,col");
        continue;
      }
    }
    if (numeric && v.size() != want) {
      why = "expected " + std::to_string(want) + " fields, found " + std::to_string(v.size());
    }
    if (!numeric || v.size() != want) {
      std::cerr << "glint-ocam: line " << line_no << ": " << why << "\n";
      ++bad;
      continue;
    }
    if (to_world) {
      const Eigen::Vector3d p = model.cam2world(v[0], v[1]);
      std::printf("%.12f,%.12f,%.12f\n", p.x(), p.y(), p.z());
    } else {
      const Eigen::Vector3d d(v[0], v[1], v[2]);
      if (d.norm() == 0.0) {
        std::cerr << "glint-ocam: line " << line_no << ": zero direction\n";
        ++bad;
        continue;
      }
      const Eigen::Vector2d px = model.world2cam(d);
      std::printf("%.9f,%.9f\n", px.x(), px.y());
    }
  }
  std::fflush(stdout);
  return bad ? 1 : 0;
}

// glint-reflect CALIB [--samples N] [--seed S]: the reflection estimator (paper 000) on measured
// pixels. Contract:
//   stdin : CSV with the header t,z_o,roll,pitch,d_row,d_col,r_row,r_col,v_row,v_col,h_row,h_col,
//           one frame a row (observer height above the surface in m, roll and pitch in rad, the
//           direct centroid, the reflection centroid, the reflection's farthest pixels vertically
//           and horizontally). Empty reflection fields: a frame without a reflection. (Extension:
//           r given with v and h empty: a reflection without extents, Table I's spread.)
//   stdout: CSV t,x,y,z, the particle filter's estimate after each frame, in the observer's
//           gravity-aligned frame (origin at the camera, x forward, y left, z up); x,y,z empty
//           until the filter has its first reflection.
//   A bad row: stderr names it (line number and reason), no output row, the run continues.
// Exit codes: 0 every row was used; 2 a rejected command line, calibration or header; 3 some row
// was rejected.
// Parameters: Table I's outdoor preset (x_m 40 m, z_m 10 m, alpha_d = v_d = 3 deg), the only one
// whose extent covers both the indoor 2-10 m and the outdoor > 30 m tracks.
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "estimator/csv_io.hpp"
#include "estimator/reflection.hpp"
#include "runtime/cli_checks.hpp"
#include "sanity/bounds.hpp"
#include "sanity/time_gate.hpp"
#include "vision/camera_frames.hpp"
#include "vision/ocam_model.hpp"

namespace ge = glint::estimator;
namespace gv = glint::vision;

namespace {

const std::vector<std::string> kColumns = {"t",     "z_o",   "roll",  "pitch", "d_row", "d_col",
                                           "r_row", "r_col", "v_row", "v_col", "h_row", "h_col"};

std::string fmt(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6f", v);
  return buf;
}

int run(const gv::OcamModel& model, int samples, std::uint64_t seed) {
  ge::ReflectionParams params = ge::ReflectionParams::outdoor();
  params.samples = samples;
  auto est = std::make_unique<ge::ReflectionEstimator>(params, ge::ParticleFilterParams{}, seed);
  // One frame with a wild time must not freeze the rest (the filter refuses times going back):
  // the gate refuses it without taking its time; a real jump is taken after a few frames.
  glint::sanity::TimeGate<int> gate;
  double last_t_s = -std::numeric_limits<double>::infinity();

  std::map<std::string, int> col;  // column name -> field index
  for (int i = 0; i < static_cast<int>(kColumns.size()); ++i) col[kColumns[i]] = i;  // no header
  std::cout << "t,x,y,z\n";
  std::string line;
  int line_no = 0;
  bool first = true;
  long rejected_rows = 0;
  while (std::getline(std::cin, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    auto f = ge::splitCsvLine(line);
    if (first) {
      first = false;
      if (!ge::parseNumber(f[0])) {  // a header: map the columns by name, any order
        col.clear();
        for (int i = 0; i < static_cast<int>(f.size()); ++i) col[f[i]] = i;
        for (const auto& c : kColumns) {
          if (!col.count(c)) {
            std::cerr << "glint-reflect: header lacks column '" << c << "'\n";
            return 2;
          }
        }
        continue;
      }
    }
    auto bad = [&](const std::string& why) {
      ++rejected_rows;
      std::cerr << "glint-reflect: line " << line_no << ": " << why << "\n";
    };
    auto field = [&](const std::string& name) -> std::string {
      const int i = col[name];
      return i < static_cast<int>(f.size()) ? f[i] : std::string();
    };
    double v[12];
    bool present[12];
    std::string err;
    for (int i = 0; i < 12 && err.empty(); ++i) {
      const std::string s = field(kColumns[i]);
      present[i] = !s.empty();
      if (!present[i]) {
        if (i < 6) err = "missing " + kColumns[i];
        continue;
      }
      const auto x = ge::parseNumber(s);
      if (!x) err = "'" + s + "' is not a number (" + kColumns[i] + ")";
      else if (!std::isfinite(*x)) err = kColumns[i] + " is not finite";
      else v[i] = *x;
    }
    if (!err.empty()) {
      bad(err);
      continue;
    }
    const bool has_r = present[6] && present[7];
    const bool has_vh = present[8] && present[9] && present[10] && present[11];
    const bool any_vh = present[8] || present[9] || present[10] || present[11];
    if ((present[6] != present[7]) || (any_vh && !has_vh) || (any_vh && !has_r)) {
      bad("incomplete reflection fields");
      continue;
    }
    if (!glint::sanity::bounds::kHeightM.holds(v[1])) {
      bad("z_o not in [-10, 1000] m");
      continue;
    }
    const auto tc = gate.checkSeconds(0, v[0]);
    if (!tc.ok()) {
      bad(std::string("t rejected: ") + tc.reason);
      continue;
    }
    if (tc.rebased() && !(v[0] >= last_t_s)) {
      bad("time jumped back and stayed: the filter starts over");
      est = std::make_unique<ge::ReflectionEstimator>(params, ge::ParticleFilterParams{}, seed);
    }
    const double roll = v[2], pitch = v[3];
    ge::ReflectionMeasurement m;
    m.z_o_m = v[1];
    m.direct = gv::pixelToGravity(model, v[4], v[5], roll, pitch);
    m.has_reflection = has_r;
    if (has_r) {
      m.reflection = gv::pixelToGravity(model, v[6], v[7], roll, pitch);
      m.has_extents = has_vh;
      if (has_vh) {
        m.reflection_v = gv::pixelToGravity(model, v[8], v[9], roll, pitch);
        m.reflection_h = gv::pixelToGravity(model, v[10], v[11], roll, pitch);
      }
    }
    const auto res = est->update(v[0], m);
    if (res.status == ge::FrameStatus::kRejected) {
      bad(res.reason);
      continue;
    }
    last_t_s = v[0];
    std::cout << fmt(v[0]) << ',';
    if (res.estimate.valid && res.estimate.position_m.allFinite() &&
        res.estimate.position_m.norm() <= glint::sanity::bounds::kEstimateMaxM) {
      const auto& p = res.estimate.position_m;
      std::cout << fmt(p.x()) << ',' << fmt(p.y()) << ',' << fmt(p.z()) << '\n';
    } else {
      std::cout << ",,\n";
    }
  }
  if (rejected_rows > 0) std::cerr << "glint-reflect: " << rejected_rows << " row(s) rejected\n";
  return rejected_rows > 0 ? 3 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Reflection-based relative localisation (paper 000) on measured pixels: "
               "CSV frames on stdin, t,x,y,z on stdout"};
  std::string calib;
  int samples = 1000;
  std::uint64_t seed = 1;
  app.add_option("CALIB", calib, "OCamCalib calibration file")->required()->check(CLI::ExistingFile);
  app.add_option("--samples", samples, "samples on the reflection cone per frame (n, Table I)")
      ->check(glint::runtime::cli::InRange(1, 1000000));
  app.add_option("--seed", seed, "random seed (the run is deterministic for a seed)");
  if (const int code = glint::runtime::cli::parse(app, argc, argv); code >= 0) return code;
  std::ios::sync_with_stdio(false);
  try {
    const auto model = gv::OcamModel::fromFile(calib);
    return run(model, samples, seed);
  } catch (const std::exception& e) {
    std::cerr << "glint-reflect: " << e.what() << "\n";
    return 2;
  }
}

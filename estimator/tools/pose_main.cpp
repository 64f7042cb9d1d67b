// glint-pose: CSV in (t,vix,viy,viz,vjx,vjy,vjz,range[,zi,zj]), CSV out (t,px,py,pz,yaw_deg,cost).
// Contract: estimator/csv_io.hpp.
#include <CLI/CLI.hpp>
#include <iostream>

#include "estimator/csv_io.hpp"

int main(int argc, char** argv) {
  CLI::App app{"Range-only relative pose of j in i's frame from ranges and both agents' velocities"};
  glint::estimator::PairwiseParams params;
  int every = 1;
  std::string kind = "aml";
  app.add_option("--tau", params.tau_s, "forgetting time constant (s)")->check(CLI::PositiveNumber);
  app.add_option("--every", every, "write every K-th row after the first (and always the last)")
      ->check(CLI::PositiveNumber);
  app.add_option("--estimator", kind, "aml (paper 001, default) | ekf (baseline)")
      ->check(CLI::IsMember({"aml", "ekf"}));
  app.add_option("--range-sigma", params.range_sigma_m, "range noise (m)");
  app.add_option("--velocity-sigma", params.velocity_sigma_mps, "velocity noise (m/s)");
  CLI11_PARSE(app, argc, argv);
  std::ios::sync_with_stdio(false);
  return glint::estimator::runPoseCsv(std::cin, std::cout, std::cerr, kind, params, every);
}

// glint-pose: CSV in (t,vix,viy,viz,vjx,vjy,vjz,range[,zi,zj]), CSV out (t,px,py,pz,yaw_deg,cost).
// The contract, row by row, is in estimator/csv_io.hpp.
// Exit codes: 0 every row was used; 2 a rejected command line or a header without the required
// columns; 3 some row was rejected (each named on stderr; the output goes on without it).
#include <CLI/CLI.hpp>
#include <iostream>

#include "estimator/csv_io.hpp"
#include "runtime/cli_checks.hpp"

int main(int argc, char** argv) {
  CLI::App app{"Range-only relative pose of j in i's frame from ranges and both agents' velocities"};
  glint::estimator::PairwiseParams params;
  int every = 1;
  std::string kind = "aml";
  using glint::runtime::cli::Positive;
  app.add_option("--tau", params.tau_s, "forgetting time constant (s)")->check(Positive(3600.0));
  app.add_option("--every", every, "write every K-th row after the first (and always the last)")
      ->check(glint::runtime::cli::InRange(1, 1e9));
  app.add_option("--estimator", kind, "aml (paper 001, default) | ekf (baseline)")
      ->check(CLI::IsMember({"aml", "ekf"}));
  app.add_option("--range-sigma", params.range_sigma_m, "range noise (m)")->check(Positive(100.0));
  app.add_option("--velocity-sigma", params.velocity_sigma_mps, "velocity noise (m/s)")->check(Positive(100.0));
  if (const int code = glint::runtime::cli::parse(app, argc, argv); code >= 0) return code;
  std::ios::sync_with_stdio(false);
  return glint::estimator::runPoseCsv(std::cin, std::cout, std::cerr, kind, params, every);
}

// glint-trilaterate: CSV in (case,x,y,z,range), CSV out (case,x,y,z,status).
// The contract, row by row, is in estimator/csv_io.hpp.
// Exit codes: 0 every case gave a position (ok or ambiguous); 2 a rejected command line; 3 some
// case gave none (a rejected row, invalid, degenerate or inconsistent input: its status says
// which, stderr why).
#include <CLI/CLI.hpp>
#include <iostream>

#include "estimator/csv_io.hpp"
#include "runtime/cli_checks.hpp"

int main(int argc, char** argv) {
  CLI::App app{"Range-only trilateration: reads case,x,y,z,range rows on stdin, writes case,x,y,z,status"};
  std::string method = "aml";
  double sigma_m = 0.10;
  double opt_gate = glint::estimator::TrilaterationOptions{}.residual_gate_sigmas;
  app.add_option("--method", method, "aml (approximate ML, default) | dos (difference of squares) | ml")
      ->check(CLI::IsMember({"aml", "dos", "ml"}));
  app.add_option("--sigma", sigma_m, "range noise (m) assumed by the mirror-ambiguity test")
      ->check(glint::runtime::cli::Positive(100.0));
  app.add_option("--gate", opt_gate, "residual test: largest range residual allowed, in --sigma")
      ->check(glint::runtime::cli::InRange(1.0, 1000.0));
  if (const int code = glint::runtime::cli::parse(app, argc, argv); code >= 0) return code;
  glint::estimator::TrilaterationOptions opt;
  opt.method = *glint::estimator::parseTrilaterationMethod(method);
  opt.range_sigma_m = sigma_m;
  opt.residual_gate_sigmas = opt_gate;
  opt.consistency_k = opt_gate;  // one gate for both residual tests
  std::ios::sync_with_stdio(false);
  int without_position = 0;
  glint::estimator::runTrilaterateCsv(std::cin, std::cout, std::cerr, opt, &without_position);
  if (without_position > 0) std::cerr << "glint-trilaterate: " << without_position << " case(s) without a position\n";
  return without_position > 0 ? 3 : 0;
}

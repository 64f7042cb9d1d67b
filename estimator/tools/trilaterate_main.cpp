// glint-trilaterate: CSV in (case,x,y,z,range), CSV out (case,x,y,z,status). Contract: estimator/csv_io.hpp.
#include <CLI/CLI.hpp>
#include <iostream>

#include "estimator/csv_io.hpp"

int main(int argc, char** argv) {
  CLI::App app{"Range-only trilateration: reads case,x,y,z,range rows on stdin, writes case,x,y,z,status"};
  std::string method = "aml";
  double sigma_m = 0.10;
  app.add_option("--method", method, "aml (approximate ML, default) | dos (difference of squares) | ml")
      ->check(CLI::IsMember({"aml", "dos", "ml"}));
  app.add_option("--sigma", sigma_m, "range noise (m) assumed by the mirror-ambiguity test");
  CLI11_PARSE(app, argc, argv);
  glint::estimator::TrilaterationOptions opt;
  opt.method = *glint::estimator::parseTrilaterationMethod(method);
  opt.range_sigma_m = sigma_m;
  std::ios::sync_with_stdio(false);
  glint::estimator::runTrilaterateCsv(std::cin, std::cout, std::cerr, opt);
  return 0;
}

// glint-log-join: one log from the recordings of one run (recorder/log_join.hpp): the ground
// station's and each aircraft's onboard one, in the order they were received.
//   glint-log-join --out JOINED.lcmlog GROUND.lcmlog AIRCRAFT.lcmlog...
// Exit 0: joined; 3: joined, but corrupt records were skipped; 2: a bad command line or file.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <iostream>

#include "recorder/log_join.hpp"
#include "runtime/cli_checks.hpp"

int main(int argc, char** argv) {
  CLI::App app{"glint-log-join: one log from the recordings of one run, in the order they were received"};
  std::string out;
  std::vector<std::string> inputs;
  app.add_option("--out", out, "the joined log")->required();
  app.add_option("logs", inputs, "the recordings (a ground station's, each aircraft's onboard one)")->required()->expected(1, 1000);
  if (const int code = glint::runtime::cli::parse(app, argc, argv); code >= 0) return code;
  for (const auto& in : inputs)
    if (in == out) {
      std::cerr << "glint-log-join: error: --out " << out << " is also an input\n";
      return 2;
    }
  try {
    const auto c = glint::recorder::joinLogs(inputs, out);
    int64_t corrupt = 0;
    for (std::size_t k = 0; k < inputs.size(); ++k) {
      std::printf("  %s: %lld records, %lld corrupt skipped, %lld bytes of a cut-off tail\n", inputs[k].c_str(),
                  static_cast<long long>(c.read[k]), static_cast<long long>(c.corrupt[k]),
                  static_cast<long long>(c.truncated_tail_bytes[k]));
      corrupt += c.corrupt[k];
    }
    std::printf("glint-log-join: %lld records into %s (%lld duplicates left out)\n", static_cast<long long>(c.written),
                out.c_str(), static_cast<long long>(c.duplicates));
    return corrupt > 0 ? 3 : 0;
  } catch (const std::exception& e) {
    std::cerr << "glint-log-join: error: " << e.what() << "\n";
    return 2;
  }
}

// Command-line checks every glint process and tool shares (header-only; CLI11 only, no LCM, so
// the vision and estimator tools use it too through glint_cli).
//
// CLI11's own CLI::Range and CLI::PositiveNumber compare with < and <=, which NaN passes, and they
// accept inf; a setting that reaches an algorithm as NaN or 1e308 gives a process that runs and
// publishes nonsense, so every number glint reads is checked here: finite, and inside the range
// that makes physical sense for it. The error names the option and the range, e.g.
//   --k-xy: -5 is not in [0, 20]
#pragma once

#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdlib>
#include <sstream>
#include <string>

namespace glint::runtime::cli {

namespace detail {
inline bool parseFinite(const std::string& text, double* value) {
  const char* begin = text.c_str();
  char* end = nullptr;
  *value = std::strtod(begin, &end);
  if (end == begin) return false;  // nothing converted (blank text too)
  while (*end == ' ') ++end;
  return *end == '\0' && std::isfinite(*value);
}
inline std::string number(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}
}  // namespace detail

// A finite number (no nan, no inf).
inline CLI::Validator Finite() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        double v = 0.0;
        if (!detail::parseFinite(text, &v)) return text + " is not a finite number";
        return {};
      },
      "FINITE", "Finite");
}

// A finite number in [lo, hi].
inline CLI::Validator InRange(double lo, double hi) {
  const std::string range = "[" + detail::number(lo) + ", " + detail::number(hi) + "]";
  return CLI::Validator(
      [lo, hi, range](std::string& text) -> std::string {
        double v = 0.0;
        if (!detail::parseFinite(text, &v)) return text + " is not a finite number (expected one in " + range + ")";
        if (v < lo || v > hi) return text + " is not in " + range;
        return {};
      },
      "FINITE in " + range, "InRange");
}

// A finite number in (0, hi].
inline CLI::Validator Positive(double hi) {
  const std::string range = "(0, " + detail::number(hi) + "]";
  return CLI::Validator(
      [hi, range](std::string& text) -> std::string {
        double v = 0.0;
        if (!detail::parseFinite(text, &v)) return text + " is not a finite number (expected one in " + range + ")";
        if (!(v > 0.0) || v > hi) return text + " is not in " + range;
        return {};
      },
      "FINITE in " + range, "Positive");
}

}  // namespace glint::runtime::cli

namespace glint::runtime::cli {

// Parses the command line; -1 when the program should go on, else the exit code it should return
// at once: 0 after --help, 2 after any rejected option (CLI11 prints the reason). Every glint
// program says "bad command line" with the same code, 2.
inline int parse(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  return -1;
}

}  // namespace glint::runtime::cli

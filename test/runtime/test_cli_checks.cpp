// runtime/cli_checks.hpp: Finite, InRange and Positive refuse NaN, inf, text and out-of-range
// numbers (which CLI11's own Range lets through) with a message naming the value and the range;
// parse() returns -1 to go on, 0 after --help, 2 after a rejected option.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "runtime/cli_checks.hpp"

namespace cli = glint::runtime::cli;

namespace {
// Runs a validator on one text: the message ("" when accepted).
std::string check(const CLI::Validator& v, std::string text) { return v(text); }

int parseArgs(CLI::App& app, std::vector<std::string> args) {
  std::vector<char*> argv;
  static std::string prog = "prog";
  argv.push_back(prog.data());
  for (auto& a : args) argv.push_back(a.data());
  return cli::parse(app, static_cast<int>(argv.size()), argv.data());
}
}  // namespace

TEST(CliChecks, ParseFiniteAcceptsNumbersAndRefusesTheRest) {
  double v = -1;
  EXPECT_TRUE(cli::detail::parseFinite("2.5", &v));
  EXPECT_DOUBLE_EQ(v, 2.5);
  EXPECT_TRUE(cli::detail::parseFinite("-1e3", &v));
  EXPECT_DOUBLE_EQ(v, -1000.0);
  EXPECT_TRUE(cli::detail::parseFinite("7  ", &v));  // trailing spaces only
  EXPECT_DOUBLE_EQ(v, 7.0);
  for (const char* t : {"nan", "NaN", "inf", "-inf", "1e400", "", "abc", "1.5x", "1 2"})
    EXPECT_FALSE(cli::detail::parseFinite(t, &v)) << "'" << t << "'";
}

// Text of spaces only is not a number (it once parsed as 0: the trailing-space loop moved past
// the start, so parseTimeWindow(" :5") gave [0, 5)).
TEST(CliChecks, BlankTextIsNotANumber) {
  double v = -1;
  EXPECT_FALSE(cli::detail::parseFinite(" ", &v));
  EXPECT_FALSE(cli::detail::parseFinite("   ", &v));
  EXPECT_EQ(cli::Finite()(std::string(" ")), "  is not a finite number");
}

TEST(CliChecks, FiniteRefusesNanAndInf) {
  const auto f = cli::Finite();
  EXPECT_EQ(check(f, "0"), "");
  EXPECT_EQ(check(f, "-1e300"), "");
  EXPECT_EQ(check(f, "nan"), "nan is not a finite number");
  EXPECT_EQ(check(f, "inf"), "inf is not a finite number");
  EXPECT_FALSE(check(f, "ten").empty());
}

TEST(CliChecks, InRangeIsClosedAndNamesTheRange) {
  const auto r = cli::InRange(0.0, 20.0);
  EXPECT_EQ(check(r, "0"), "");
  EXPECT_EQ(check(r, "20"), "");
  EXPECT_EQ(check(r, "10.5"), "");
  EXPECT_EQ(check(r, "-5"), "-5 is not in [0, 20]");
  EXPECT_EQ(check(r, "20.000001"), "20.000001 is not in [0, 20]");
  EXPECT_EQ(check(r, "nan"), "nan is not a finite number (expected one in [0, 20])");
  EXPECT_EQ(check(r, "inf"), "inf is not a finite number (expected one in [0, 20])");
  const auto neg = cli::InRange(-0.5, 0.25);
  EXPECT_EQ(check(neg, "-0.5"), "");
  EXPECT_EQ(check(neg, "-0.6"), "-0.6 is not in [-0.5, 0.25]");
}

TEST(CliChecks, PositiveExcludesZero) {
  const auto p = cli::Positive(100.0);
  EXPECT_EQ(check(p, "1e-9"), "");
  EXPECT_EQ(check(p, "100"), "");
  EXPECT_EQ(check(p, "0"), "0 is not in (0, 100]");
  EXPECT_EQ(check(p, "-0"), "-0 is not in (0, 100]");
  EXPECT_EQ(check(p, "100.5"), "100.5 is not in (0, 100]");
  EXPECT_EQ(check(p, "-inf"), "-inf is not a finite number (expected one in (0, 100])");
}

TEST(CliChecks, ParseGoesOnAfterGoodOptions) {
  CLI::App app{"t"};
  double k = 1.0;
  app.add_option("--k", k)->check(cli::InRange(0.0, 20.0));
  EXPECT_EQ(parseArgs(app, {"--k", "3.5"}), -1);
  EXPECT_DOUBLE_EQ(k, 3.5);
}

TEST(CliChecks, ParseReturnsTwoOnARejectedOption) {
  for (std::vector<std::string> args : {std::vector<std::string>{"--k", "nan"}, {"--k", "-5"}, {"--k", "21"},
                                        {"--k", "x"}, {"--unknown"}, {"--k"}}) {
    CLI::App app{"t"};
    double k = 1.0;
    app.add_option("--k", k)->check(cli::InRange(0.0, 20.0));
    testing::internal::CaptureStderr();
    testing::internal::CaptureStdout();
    EXPECT_EQ(parseArgs(app, args), 2) << args[0];
    testing::internal::GetCapturedStdout();
    testing::internal::GetCapturedStderr();
    EXPECT_DOUBLE_EQ(k, 1.0);  // untouched
  }
}

TEST(CliChecks, ParseReturnsZeroAfterHelp) {
  CLI::App app{"t"};
  double k = 1.0;
  app.add_option("--k", k);
  testing::internal::CaptureStdout();
  EXPECT_EQ(parseArgs(app, {"--help"}), 0);
  const std::string out = testing::internal::GetCapturedStdout();
  EXPECT_NE(out.find("--k"), std::string::npos);
}

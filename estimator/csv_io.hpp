// glint (BSD-3-Clause): the CSV contracts of glint-trilaterate and glint-pose, as library calls
// so that tests can run them in-process. Both never stop on a bad row; they name it on `err`.
#pragma once

#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "estimator/pose_estimator.hpp"
#include "estimator/trilateration.hpp"

namespace glint::estimator {

// Split one CSV line on commas, trimming blanks and a trailing CR. No quoting.
std::vector<std::string> splitCsvLine(const std::string& line);
// Whole-field number parse ("nan"/"inf" accepted, so that they reach the estimators' checks).
std::optional<double> parseNumber(const std::string& field);

// Input: optional header "case,x,y,z,range", one anchor per row, consecutive rows with the same case
// form one problem. Output: "case,x,y,z,status"; status "inconsistent" (with the best-fit
// position) when the largest range residual fails the residual test (options.residual_gate_sigmas).
// Returns the number of cases written; *without_position (when given) counts the cases that gave
// no trustworthy position (a rejected row, invalid, degenerate or inconsistent input: every status
// but ok and ambiguous).
int runTrilaterateCsv(std::istream& in, std::ostream& out, std::ostream& err,
                      const TrilaterationOptions& options, int* without_position = nullptr);

// Input: a header naming t,vix,viy,viz,vjx,vjy,vjz,range (any order) and optionally zi,zj. Output:
// "t,px,py,pz,yaw_deg,cost" for every `every`-th row after the first and always for the last.
// Returns 0, 2 when the header lacks a required column or `kind` is unknown, 3 when any row was
// rejected (unparsable, or refused by the estimator; each named on `err`).
int runPoseCsv(std::istream& in, std::ostream& out, std::ostream& err, const std::string& kind,
               const PairwiseParams& params, int every);

// A glint-pose input file as RangeSteps (rows that do not parse are skipped). For tests.
std::vector<RangeStep> readPoseCsv(std::istream& in);

}  // namespace glint::estimator

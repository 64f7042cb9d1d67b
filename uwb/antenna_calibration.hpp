// Antenna-delay calibration of one UWB pair (plain C++, no LCM): N ranges measured between two
// modules at a known, tape-measured, line-of-sight distance D give the pair's range bias
// b = E[r] - D, estimated robustly. The median and the MAD of all valid ranges set a first window
// [median - k·s, median + k·s] with s = 1.4826·MAD (the robust sigma); the window is then refined
// (centred on the kept ranges' mean, k times their truncation-corrected sd) until the kept set is
// stable, because the one-sided outliers pull the median up and widen the MAD. Ranges above the
// window are NLOS-like (multipath only lengthens a range), ranges below it gross errors; the bias
// is the mean of the ranges inside (the trimmed mean) minus D. Its 95 % confidence interval: the
// normal approximation, bias ± 1.96·sd/sqrt(n_used) (sd: the kept ranges' sample standard
// deviation), or a percentile bootstrap of the whole estimator with a fixed seed.
// Refused: fewer than min_ranges valid or kept ranges, a robust sigma or a rejected share so large
// the pair cannot be in line of sight, a bias so large D or the pair is likely wrong.
// docs/uwb.md: the procedure, and where the result goes (the LinkTrack's antenna delay in
// Nooploop's NAssistant; glint has no range offset of its own).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace glint::uwb {

enum class CiMethod { kNormal, kBootstrap };
const char* ciMethodName(CiMethod method);

struct CalibrationParams {
  double distance_m = 0.0;            // D, the tape-measured distance between the antennas
  std::size_t min_ranges = 30;        // fewer valid (or kept) ranges: refused
  double reject_k = 3.0;              // window half-width in sigmas (first window: 3 s = 4.45 MAD)
  double max_sigma_m = 0.15;          // a larger robust sigma: not a clean line of sight
  double max_rejected_share = 0.30;   // a larger share outside the window: not line of sight
  double max_abs_bias_m = 0.5;        // a larger |bias|: D or the pair is likely wrong
  CiMethod ci = CiMethod::kNormal;
  int bootstrap_resamples = 1000;     // kBootstrap: resamples (>= 100)
  uint64_t bootstrap_seed = 1;        // kBootstrap: fixed, so a run repeats exactly
  double confidence = 0.95;
};

struct CalibrationResult {
  bool ok = false;
  std::string why;                    // !ok: what failed (the estimates are filled as far as they got)
  std::size_t n_input = 0;            // ranges given
  std::size_t n_invalid = 0;          // not finite, <= 0 or > 1000 m: dropped before anything else
  std::size_t n_used = 0;             // inside the window
  std::size_t n_rejected_high = 0;    // above it (NLOS-like)
  std::size_t n_rejected_low = 0;     // below it
  double median_m = 0.0;              // of the valid ranges
  double mad_m = 0.0;                 // median absolute deviation from the median
  double robust_sigma_m = 0.0;        // 1.4826·MAD
  double window_low_m = 0.0, window_high_m = 0.0;  // the final window
  double trimmed_mean_m = 0.0;        // mean of the kept ranges
  double sd_used_m = 0.0;             // their sample standard deviation
  double bias_m = 0.0;                // trimmed mean - D
  double median_bias_m = 0.0;         // median - D (pulled up by NLOS outliers: for comparison)
  double ci_low_m = 0.0, ci_high_m = 0.0;  // of bias_m
  CiMethod ci = CiMethod::kNormal;
  std::size_t nRejected() const { return n_rejected_high + n_rejected_low; }
};

// The median of v (reorders v); NaN for an empty v.
double medianOf(std::vector<double>& v);

// The estimate. Throws std::invalid_argument for params that make no sense (D not in (0, 1000],
// k <= 0, confidence not in (0, 1), min_ranges < 2, fewer than 100 resamples).
CalibrationResult calibrateAntennaDelay(const std::vector<double>& ranges_m, const CalibrationParams& params);

// What to do with a good result, a few lines of text: the LinkTrack's antenna delay in NAssistant
// is per module; with two modules of one model each end takes half the pair's bias (metres, and
// the same as time of flight in ps); the sign and unit of the field are to be checked by measuring
// again after entering it (docs/uwb.md). glint itself has no range offset setting.
std::string calibrationAdvice(const CalibrationResult& result);

// The distances in a LinkTrack capture file (raw module bytes) that the module with id `node`
// measured (node < 0: the only remote node there is; more than one: throws naming them) — every
// NodeFrame2/3 node block, in file order, unchecked (calibrateAntennaDelay drops the invalid
// ones). Throws std::runtime_error when the file cannot be read or holds no range to `node`.
struct CaptureRanges {
  std::vector<double> ranges_m;
  int node = -1;                      // the remote node taken
  uint64_t frames = 0, checksum_failures = 0, bytes_skipped = 0;
};
CaptureRanges captureRanges(const std::string& path, int node);

}  // namespace glint::uwb

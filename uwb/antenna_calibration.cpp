#include "uwb/antenna_calibration.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <random>
#include <sstream>
#include <stdexcept>

#include "uwb/linktrack.hpp"

namespace glint::uwb {

namespace {

constexpr double kMadToSigma = 1.4826;

struct Trimmed {
  double median = 0.0, mad = 0.0, sigma = 0.0, low = 0.0, high = 0.0;
  double mean = 0.0, sd = 0.0;
  std::size_t used = 0, above = 0, below = 0;
};

// The standard deviation of a unit normal truncated to [-k, k] (0.9866 for k = 3): the kept
// ranges' sd divided by it estimates the Gaussian part's sigma.
double truncatedSd(double k) {
  const double phi = std::exp(-0.5 * k * k) / std::sqrt(2.0 * 3.14159265358979323846);
  return std::sqrt(std::max(1e-6, 1.0 - 2.0 * k * phi / std::erf(k / std::sqrt(2.0))));
}

// Counts, mean and sample sd of the ranges inside [t->low, t->high].
void window(const std::vector<double>& ranges, Trimmed* t) {
  t->used = t->above = t->below = 0;
  double sum = 0.0;
  for (double r : ranges) {
    if (r > t->high) {
      ++t->above;
    } else if (r < t->low) {
      ++t->below;
    } else {
      ++t->used;
      sum += r;
    }
  }
  if (t->used == 0) return;
  t->mean = sum / static_cast<double>(t->used);
  double ss = 0.0;
  for (double r : ranges) {
    if (r >= t->low && r <= t->high) ss += (r - t->mean) * (r - t->mean);
  }
  t->sd = t->used > 1 ? std::sqrt(ss / static_cast<double>(t->used - 1)) : 0.0;
}

// The estimator on valid ranges (any order; `scratch` is reused). First window: median ± k·s with
// s = 1.4826·MAD of all of them. The one-sided NLOS outliers pull the median up and widen the MAD,
// so the window is then refined: centred on the kept ranges' mean, half-width k times their sd
// (corrected for the truncation), until the kept set no longer changes (at most 20 rounds).
Trimmed trim(const std::vector<double>& ranges, double k, std::vector<double>& scratch) {
  Trimmed t;
  scratch.assign(ranges.begin(), ranges.end());
  t.median = medianOf(scratch);
  for (std::size_t i = 0; i < ranges.size(); ++i) scratch[i] = std::fabs(ranges[i] - t.median);
  t.mad = medianOf(scratch);
  t.sigma = kMadToSigma * t.mad;
  t.low = t.median - k * t.sigma;
  t.high = t.median + k * t.sigma;
  window(ranges, &t);
  const double correction = truncatedSd(k);
  for (int round = 0; round < 20 && t.used > 1; ++round) {
    Trimmed next = t;
    const double s = t.sd / correction;
    next.low = t.mean - k * s;
    next.high = t.mean + k * s;
    window(ranges, &next);
    const bool same = next.used == t.used && next.above == t.above && next.below == t.below;
    if (next.used < 2) break;
    t = next;
    if (same) break;
  }
  return t;
}

// The two-sided standard normal quantile for `confidence` (1.95996 for 0.95), by bisection.
double normalQuantile(double confidence) {
  const double tail = 1.0 - confidence;  // P(|Z| > z) = erfc(z / sqrt 2)
  double lo = 0.0, hi = 40.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (std::erfc(mid / std::sqrt(2.0)) > tail ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// Percentile bootstrap of the bias: resample the valid ranges with replacement, run the whole
// estimator (median, MAD, window, trimmed mean) on each resample. mt19937_64 with a fixed seed and
// an index taken from its top 53 bits, so the interval is the same on every platform.
void bootstrap(const std::vector<double>& valid, const CalibrationParams& p, CalibrationResult* r) {
  std::mt19937_64 rng(p.bootstrap_seed);
  std::vector<double> sample(valid.size()), scratch, biases;
  biases.reserve(static_cast<std::size_t>(p.bootstrap_resamples));
  const double n = static_cast<double>(valid.size());
  for (int b = 0; b < p.bootstrap_resamples; ++b) {
    for (double& s : sample) {
      const auto i = static_cast<std::size_t>(static_cast<double>(rng() >> 11) * 0x1.0p-53 * n);
      s = valid[std::min(i, valid.size() - 1)];
    }
    const Trimmed t = trim(sample, p.reject_k, scratch);
    if (t.used > 0) biases.push_back(t.mean - p.distance_m);
  }
  std::sort(biases.begin(), biases.end());
  const double alpha = 0.5 * (1.0 - p.confidence);
  auto at = [&](double q) {
    const double x = q * static_cast<double>(biases.size() - 1);
    const auto i = static_cast<std::size_t>(std::floor(x));
    const std::size_t j = std::min(i + 1, biases.size() - 1);
    return biases[i] + (x - static_cast<double>(i)) * (biases[j] - biases[i]);
  };
  r->ci_low_m = at(alpha);
  r->ci_high_m = at(1.0 - alpha);
}

void checkParams(const CalibrationParams& p) {
  if (!(p.distance_m > 0.0 && p.distance_m <= 1000.0)) throw std::invalid_argument("calibration: distance not in (0, 1000] m");
  if (!(p.reject_k > 0.0 && std::isfinite(p.reject_k))) throw std::invalid_argument("calibration: reject_k must be > 0");
  if (!(p.confidence > 0.0 && p.confidence < 1.0)) throw std::invalid_argument("calibration: confidence not in (0, 1)");
  if (p.min_ranges < 2) throw std::invalid_argument("calibration: min_ranges must be >= 2");
  if (p.ci == CiMethod::kBootstrap && p.bootstrap_resamples < 100) {
    throw std::invalid_argument("calibration: fewer than 100 bootstrap resamples");
  }
}

std::string fmt(const char* format, double a, double b = 0.0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, format, a, b);
  return buf;
}

}  // namespace

const char* ciMethodName(CiMethod method) {
  return method == CiMethod::kBootstrap ? "bootstrap" : "normal";
}

double medianOf(std::vector<double>& v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  const std::size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
  const double upper = v[mid];
  if (v.size() % 2 == 1) return upper;
  const double lower = *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid));
  return 0.5 * (lower + upper);
}

CalibrationResult calibrateAntennaDelay(const std::vector<double>& ranges_m, const CalibrationParams& p) {
  checkParams(p);
  CalibrationResult r;
  r.ci = p.ci;
  r.n_input = ranges_m.size();
  std::vector<double> valid;
  valid.reserve(ranges_m.size());
  for (double d : ranges_m) {
    if (linktrack::distanceWithinBounds(d)) valid.push_back(d);
  }
  r.n_invalid = r.n_input - valid.size();
  const std::string min_text = std::to_string(p.min_ranges);
  if (valid.size() < p.min_ranges) {
    r.why = "too few ranges: " + std::to_string(valid.size()) + " valid, need at least " + min_text;
    return r;
  }
  std::vector<double> scratch;
  const Trimmed t = trim(valid, p.reject_k, scratch);
  r.median_m = t.median;
  r.mad_m = t.mad;
  r.robust_sigma_m = t.sigma;
  r.window_low_m = t.low;
  r.window_high_m = t.high;
  r.n_used = t.used;
  r.n_rejected_high = t.above;
  r.n_rejected_low = t.below;
  r.trimmed_mean_m = t.mean;
  r.sd_used_m = t.sd;
  r.bias_m = t.mean - p.distance_m;
  r.median_bias_m = t.median - p.distance_m;
  if (t.used >= 2 && p.ci == CiMethod::kNormal) {
    const double half = normalQuantile(p.confidence) * t.sd / std::sqrt(static_cast<double>(t.used));
    r.ci_low_m = r.bias_m - half;
    r.ci_high_m = r.bias_m + half;
  } else if (t.used >= 2) {
    bootstrap(valid, p, &r);
  }
  const double rejected_share = static_cast<double>(r.nRejected()) / static_cast<double>(valid.size());
  if (t.used < p.min_ranges) {
    r.why = "too few ranges inside the window: " + std::to_string(t.used) + ", need at least " + min_text;
  } else if (t.sigma > p.max_sigma_m) {
    r.why = fmt("robust sigma %.3f m exceeds %.3f m: the pair is not in a clean line of sight", t.sigma, p.max_sigma_m);
  } else if (rejected_share > p.max_rejected_share) {
    r.why = fmt("%.1f %% of the ranges are outliers (more than %.1f %%): the pair is not in line of sight",
                100.0 * rejected_share, 100.0 * p.max_rejected_share);
  } else if (std::fabs(r.bias_m) > p.max_abs_bias_m) {
    r.why = fmt("bias %.3f m exceeds %.3f m: check the distance and that these are the right two modules",
                r.bias_m, p.max_abs_bias_m);
  } else {
    r.ok = true;
  }
  return r;
}

std::string calibrationAdvice(const CalibrationResult& r) {
  std::ostringstream s;
  const double half = 0.5 * r.bias_m;
  const double c = 299'792'458.0;
  s << fmt("the pair measures %+.3f m too long (negative: too short).\n", r.bias_m);
  s << "glint has no range offset setting: correct the modules themselves, in Nooploop's NAssistant\n"
       "(the antenna delay is a per-module setting). For two modules of the same model, each end takes\n"
       "half the pair's bias: "
    << fmt("%+.3f m per module (%+.0f ps of time of flight). ", half, 1e12 * half / c)
    << "Enter it as the field's unit\nand sign require (see docs/uwb.md), then measure again: the bias "
       "should then lie within its CI of 0\n(if it doubled, the sign was the wrong way round).\n";
  return s.str();
}

CaptureRanges captureRanges(const std::string& path, int node) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw std::runtime_error("cannot open " + path);
  std::map<int, std::vector<double>> per_node;
  linktrack::LinkTrackParser parser([&](const linktrack::LinkTrackFrame& frame) {
    for (const linktrack::LinkTrackNode& n : frame.nodes) per_node[n.id].push_back(n.distance_m);
  });
  std::vector<uint8_t> buf(1 << 16);
  std::size_t got = 0;
  while ((got = std::fread(buf.data(), 1, buf.size(), f)) > 0) parser.feed(buf.data(), got);
  const bool read_error = std::ferror(f) != 0;
  std::fclose(f);
  if (read_error) throw std::runtime_error("cannot read " + path);
  parser.flush();
  CaptureRanges out;
  out.frames = parser.counts().frames;
  out.checksum_failures = parser.counts().checksum_failures;
  out.bytes_skipped = parser.counts().bytes_skipped;
  if (node < 0) {
    if (per_node.empty()) throw std::runtime_error(path + ": no range in the capture");
    if (per_node.size() > 1) {
      std::string ids;
      for (const auto& [id, v] : per_node) ids += (ids.empty() ? "" : ", ") + std::to_string(id);
      throw std::runtime_error(path + ": ranges to several nodes (" + ids + "): choose one with --node");
    }
    node = per_node.begin()->first;
  }
  const auto it = per_node.find(node);
  if (it == per_node.end()) throw std::runtime_error(path + ": no range to node " + std::to_string(node));
  out.node = node;
  out.ranges_m = it->second;
  return out;
}

}  // namespace glint::uwb

// Blink codes for identifying transmitters across frames (one bit per camera frame).
//
// Each transmitter's markers repeat a binary code of length p. The receiver sees the code at an
// unknown phase, so codes are compared at every cyclic shift; a code set is usable when every
// pair of codes differs in at least d bits at every relative shift (its minimum cyclic Hamming
// distance). A dropped camera frame is an erased bit: with d >= 2 the remaining p - 1 bits
// still differ in at least one bit, so the match stays unique.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace glint::vision {

using BlinkCode = std::vector<std::uint8_t>;  // bits, 0 or 1, in transmission order

// Observation bits: 0 dark, 1 lit, kErasedBit for a frame that was never seen (dropped).
constexpr std::int8_t kErasedBit = -1;

BlinkCode rotateCode(const BlinkCode& code, int shift);  // result[i] = code[(i + shift) % p]
int hammingDistance(const BlinkCode& a, const BlinkCode& b);  // equal lengths
int cyclicHammingDistance(const BlinkCode& a, const BlinkCode& b);  // min over shifts of b
int longestCyclicRun(const BlinkCode& code, std::uint8_t bit);
std::string codeToString(const BlinkCode& code);  // "01101..."

struct CodeMatch {
  int id = -1;          // index in the set, -1 if no unique match
  int shift = 0;        // window[i] = code[(i + shift) % p]
  int mismatches = 0;   // among the known bits
  int erasures = 0;
};

class CodeSet {
 public:
  CodeSet() = default;
  // Validates: equal lengths 2..32, only 0/1, each code has both bits, pairwise minimum cyclic
  // distance >= min_distance. Throws std::invalid_argument otherwise.
  CodeSet(std::vector<BlinkCode> codes, int min_distance);

  // Greedy search over the necklaces of `length` bits (smallest rotation first, in increasing
  // order): accepts a code when its cyclic distance to every accepted one is >= min_distance,
  // its longest cyclic run of zeros is <= max_zero_run (so a dark marker is not lost by the
  // tracker) and of ones is <= max_one_run (so it is never mistaken for a static light).
  static CodeSet generate(int length, int min_distance, int max_codes, int max_zero_run,
                          int max_one_run);

  std::size_t size() const { return codes_.size(); }
  int length() const { return length_; }
  int requiredMinDistance() const { return min_distance_; }
  int minDistance() const;  // measured over all pairs (large if fewer than 2 codes)
  const BlinkCode& code(int id) const { return codes_.at(static_cast<std::size_t>(id)); }
  const std::vector<BlinkCode>& codes() const { return codes_; }
  int maxZeroRun() const;  // over the set
  int maxOneRun() const;

  // window: the last p observations, oldest first. A unique code/shift with at most
  // max_mismatches wrong known bits and at most max_erasures erased bits wins; a match is
  // unique when no other code reaches the same mismatch count. Windows shorter than p: no match.
  CodeMatch match(const std::vector<std::int8_t>& window, int max_mismatches = 0,
                  int max_erasures = 1) const;

 private:
  std::vector<BlinkCode> codes_;
  std::vector<std::uint32_t> masks_;  // bit i = code[i]
  int length_ = 0;
  int min_distance_ = 1;
};

}  // namespace glint::vision

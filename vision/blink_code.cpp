#include "vision/blink_code.hpp"

#include <algorithm>
#include <bitset>
#include <limits>
#include <stdexcept>

namespace glint::vision {

namespace {

std::uint32_t toMask(const BlinkCode& c) {
  std::uint32_t m = 0;
  for (std::size_t i = 0; i < c.size(); ++i)
    if (c[i]) m |= 1u << i;
  return m;
}

std::uint32_t rotl(std::uint32_t m, int s, int p) {
  const std::uint32_t full = p == 32 ? 0xffffffffu : ((1u << p) - 1u);
  s %= p;
  if (s == 0) return m;
  return ((m >> s) | (m << (p - s))) & full;  // bit i of result = bit (i + s) % p of m
}

int popcount(std::uint32_t x) { return static_cast<int>(std::bitset<32>(x).count()); }

int cyclicDistanceMask(std::uint32_t a, std::uint32_t b, int p) {
  int best = p;
  for (int s = 0; s < p; ++s) best = std::min(best, popcount(a ^ rotl(b, s, p)));
  return best;
}

}  // namespace

BlinkCode rotateCode(const BlinkCode& code, int shift) {
  const int p = static_cast<int>(code.size());
  BlinkCode out(code.size());
  if (p == 0) return out;
  shift = ((shift % p) + p) % p;
  for (int i = 0; i < p; ++i) out[static_cast<std::size_t>(i)] = code[static_cast<std::size_t>((i + shift) % p)];
  return out;
}

int hammingDistance(const BlinkCode& a, const BlinkCode& b) {
  if (a.size() != b.size()) throw std::invalid_argument("hammingDistance: lengths differ");
  int d = 0;
  for (std::size_t i = 0; i < a.size(); ++i) d += (a[i] != 0) != (b[i] != 0);
  return d;
}

int cyclicHammingDistance(const BlinkCode& a, const BlinkCode& b) {
  if (a.size() != b.size()) throw std::invalid_argument("cyclicHammingDistance: lengths differ");
  int best = static_cast<int>(a.size());
  for (std::size_t s = 0; s < b.size(); ++s)
    best = std::min(best, hammingDistance(a, rotateCode(b, static_cast<int>(s))));
  return best;
}

int longestCyclicRun(const BlinkCode& code, std::uint8_t bit) {
  const int p = static_cast<int>(code.size());
  int best = 0, run = 0;
  // Two passes around the ring catch a run that wraps; cap at p (all equal).
  for (int i = 0; i < 2 * p; ++i) {
    run = ((code[static_cast<std::size_t>(i % p)] != 0) == (bit != 0)) ? run + 1 : 0;
    best = std::max(best, run);
  }
  return std::min(best, p);
}

std::string codeToString(const BlinkCode& code) {
  std::string s;
  for (auto b : code) s.push_back(b ? '1' : '0');
  return s;
}

CodeSet::CodeSet(std::vector<BlinkCode> codes, int min_distance)
    : codes_(std::move(codes)), min_distance_(min_distance) {
  if (codes_.empty()) throw std::invalid_argument("CodeSet: no codes");
  length_ = static_cast<int>(codes_.front().size());
  if (length_ < 2 || length_ > 32) throw std::invalid_argument("CodeSet: length must be 2..32");
  for (const auto& c : codes_) {
    if (static_cast<int>(c.size()) != length_) throw std::invalid_argument("CodeSet: lengths differ");
    for (auto b : c)
      if (b > 1) throw std::invalid_argument("CodeSet: bits must be 0 or 1");
    if (longestCyclicRun(c, 1) == length_ || longestCyclicRun(c, 0) == length_)
      throw std::invalid_argument("CodeSet: code " + codeToString(c) + " never blinks");
    masks_.push_back(toMask(c));
  }
  if (minDistance() < min_distance)
    throw std::invalid_argument("CodeSet: minimum cyclic Hamming distance " +
                                std::to_string(minDistance()) + " < required " +
                                std::to_string(min_distance));
}

CodeSet CodeSet::generate(int length, int min_distance, int max_codes, int max_zero_run,
                          int max_one_run) {
  if (length < 2 || length > 24) throw std::invalid_argument("CodeSet::generate: length 2..24");
  std::vector<std::uint32_t> accepted;
  std::vector<BlinkCode> codes;
  const std::uint32_t n = 1u << length;
  for (std::uint32_t m = 1; m + 1 < n && static_cast<int>(codes.size()) < max_codes; ++m) {
    // Only the smallest rotation of each necklace.
    bool canonical = true;
    for (int s = 1; s < length && canonical; ++s) canonical = rotl(m, s, length) >= m;
    if (!canonical) continue;
    BlinkCode c(static_cast<std::size_t>(length));
    for (int i = 0; i < length; ++i) c[static_cast<std::size_t>(i)] = (m >> i) & 1u;
    if (longestCyclicRun(c, 0) > max_zero_run || longestCyclicRun(c, 1) > max_one_run) continue;
    bool ok = true;
    for (auto a : accepted)
      if (cyclicDistanceMask(a, m, length) < min_distance) { ok = false; break; }
    if (!ok) continue;
    accepted.push_back(m);
    codes.push_back(std::move(c));
  }
  if (codes.empty()) throw std::invalid_argument("CodeSet::generate: no code fits the constraints");
  return CodeSet(std::move(codes), min_distance);
}

int CodeSet::minDistance() const {
  int best = std::numeric_limits<int>::max();
  for (std::size_t i = 0; i < masks_.size(); ++i)
    for (std::size_t j = i + 1; j < masks_.size(); ++j)
      best = std::min(best, cyclicDistanceMask(masks_[i], masks_[j], length_));
  return best;
}

int CodeSet::maxZeroRun() const {
  int r = 0;
  for (const auto& c : codes_) r = std::max(r, longestCyclicRun(c, 0));
  return r;
}

int CodeSet::maxOneRun() const {
  int r = 0;
  for (const auto& c : codes_) r = std::max(r, longestCyclicRun(c, 1));
  return r;
}

CodeMatch CodeSet::match(const std::vector<std::int8_t>& window, int max_mismatches,
                         int max_erasures) const {
  CodeMatch out;
  if (codes_.empty() || static_cast<int>(window.size()) < length_) return out;
  // The last p observations.
  const std::size_t off = window.size() - static_cast<std::size_t>(length_);
  std::uint32_t bits = 0, known = 0;
  for (int i = 0; i < length_; ++i) {
    const std::int8_t b = window[off + static_cast<std::size_t>(i)];
    if (b == kErasedBit) continue;
    known |= 1u << i;
    if (b) bits |= 1u << i;
  }
  out.erasures = length_ - popcount(known);
  if (out.erasures > max_erasures) return out;
  int best = length_ + 1, second = length_ + 1, best_id = -1, best_shift = 0;
  for (std::size_t id = 0; id < masks_.size(); ++id) {
    int code_best = length_ + 1, code_shift = 0;
    for (int s = 0; s < length_; ++s) {
      const int mis = popcount((bits ^ rotl(masks_[id], s, length_)) & known);
      if (mis < code_best) { code_best = mis; code_shift = s; }
    }
    if (code_best < best) {
      second = best;
      best = code_best;
      best_id = static_cast<int>(id);
      best_shift = code_shift;
    } else if (code_best < second) {
      second = code_best;
    }
  }
  out.mismatches = best;
  if (best <= max_mismatches && second > best) {
    out.id = best_id;
    out.shift = best_shift;
  }
  return out;
}

}  // namespace glint::vision

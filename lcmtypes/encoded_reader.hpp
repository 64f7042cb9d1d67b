// A cursor over an LCM encoding that reads nothing into memory: the generated checkers
// (<glint/encoded_checks.hpp>, from lcmtypes/gen_checks.py) walk a message with it before the
// generated decode may allocate. Every step checks the bytes left in 64-bit arithmetic (LCM
// 1.3.1 multiplies counts by element sizes in an int, which wraps) and, on failure, says which
// field and why.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace glint::lcmtypes {

class EncodedReader {
 public:
  EncodedReader(const uint8_t* data, std::size_t size, std::string* why)
      : start_(data), p_(data), left_(size), why_(why) {}

  // Where each count member was read (offset from the start, width in bytes): lets the fuzzing
  // harness inflate exactly the counts of a valid encoding.
  struct CountField {
    std::size_t offset;
    int bytes;
  };
  void traceCounts(std::vector<CountField>* out) { count_offsets_ = out; }

  std::size_t left() const { return left_; }

  // n elements of elem_bytes each.
  bool skipElements(uint64_t n, std::size_t elem_bytes, const char* field) {
    if (!fitsElements(n, elem_bytes, field)) return false;
    const auto bytes = static_cast<std::size_t>(n * elem_bytes);
    p_ += bytes;
    left_ -= bytes;
    return true;
  }
  // Whether n elements of at least min_bytes each can be in what is left (nothing consumed).
  bool fitsElements(uint64_t n, std::size_t min_bytes, const char* field) {
    if (min_bytes == 0 || n <= left_ / min_bytes) return true;
    return fail(field, std::to_string(n) + " elements of at least " + std::to_string(min_bytes) +
                           " bytes, but only " + std::to_string(left_) + " bytes left");
  }
  // A big-endian signed integer of `bytes` (1, 2, 4, 8) bytes.
  bool readInteger(int bytes, int64_t* value, const char* field) {
    if (left_ < static_cast<std::size_t>(bytes)) return fail(field, "truncated");
    uint64_t v = 0;
    for (int k = 0; k < bytes; ++k) v = (v << 8) | p_[k];
    if (bytes < 8) {  // sign-extend
      const uint64_t sign = uint64_t{1} << (8 * bytes - 1);
      v = (v ^ sign) - sign;
    }
    *value = static_cast<int64_t>(v);
    p_ += bytes;
    left_ -= static_cast<std::size_t>(bytes);
    return true;
  }
  // A count member: an integer of `bytes` bytes in [0, max].
  bool readCount(int bytes, int64_t* count, int64_t max, const char* field) {
    if (count_offsets_) count_offsets_->push_back({static_cast<std::size_t>(p_ - start_), bytes});
    return readInteger(bytes, count, field) && checkCount(*count, max, field);
  }
  bool checkCount(int64_t count, int64_t max, const char* field) {
    if (count < 0) return fail(field, "negative count " + std::to_string(count));
    if (count > max) return fail(field, "count " + std::to_string(count) + " exceeds the maximum " + std::to_string(max));
    return true;
  }
  // An LCM string: int32 length including the terminating NUL, the bytes, the NUL.
  bool skipString(int64_t max_bytes, const char* field) {
    int64_t length = 0;
    if (!readInteger(4, &length, field)) return false;
    if (length < 1) return fail(field, "string length " + std::to_string(length) + " (at least 1, the NUL)");
    if (length > max_bytes)
      return fail(field, "string of " + std::to_string(length) + " bytes exceeds the maximum " + std::to_string(max_bytes));
    if (static_cast<uint64_t>(length) > left_)
      return fail(field, "string of " + std::to_string(length) + " bytes, but only " + std::to_string(left_) + " left");
    if (p_[length - 1] != 0) return fail(field, "string without its terminating NUL");
    p_ += length;
    left_ -= static_cast<std::size_t>(length);
    return true;
  }
  bool fail(const char* field, const std::string& text) {
    if (why_) *why_ = std::string(field) + ": " + text;
    return false;
  }

 private:
  const uint8_t* start_;
  const uint8_t* p_;
  std::size_t left_;
  std::string* why_;
  std::vector<CountField>* count_offsets_ = nullptr;
};

}  // namespace glint::lcmtypes

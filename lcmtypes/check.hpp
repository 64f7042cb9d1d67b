// The one pre-decode check of the message set. LCM 1.3.1's generated decode trusts array counts:
// it resizes vectors to a count before it knows the bytes are there, and its length check
// multiplies in an int that wraps, so one small message with an inflated count crashes a
// subscriber or makes it allocate gigabytes (docs/lcm.md). checkEncoded<Msg> walks the encoding
// without allocating — the fingerprint, every fixed field, every string (length, maximum, NUL)
// and every variable count (against its maximum in lcmtypes/limits.yaml and the bytes actually
// present) — so that a message that passes decodes with at most a small multiple of its size
// allocated. The per-type walkers are generated from the .lcm files at build time.
//
// Every decode of a received message goes through decodeChecked: the bus (live and log), the
// log scan, the tools. Bytes after the encoding are allowed, as the decoder ignores them.
#pragma once

#include <cstddef>
#include <cstdint>
#include <climits>
#include <exception>
#include <string>
#include <vector>

#include <glint/encoded_checks.hpp>

#include "lcmtypes/encoded_reader.hpp"

namespace glint::lcmtypes {

// True when data[0, size) starts with a well-formed Msg within the declared maxima; otherwise
// false with the reason (field and what is wrong) in *why.
template <class Msg>
bool checkEncoded(const uint8_t* data, std::size_t size, std::string* why = nullptr, std::size_t* encoded_bytes = nullptr) {
  if (data == nullptr && size != 0) {
    if (why) *why = "no data";
    return false;
  }
  if (size > static_cast<std::size_t>(INT32_MAX)) {  // the decoder takes an int length
    if (why) *why = "larger than 2 GB";
    return false;
  }
  EncodedReader r(data, size, why);
  int64_t hash = 0;
  if (!r.readInteger(8, &hash, "fingerprint")) return false;
  if (hash != Msg::getHash()) return r.fail("fingerprint", std::string("not a ") + Checker<Msg>::kName);
  if (!Checker<Msg>::walk(r)) return false;
  if (encoded_bytes) *encoded_bytes = size - r.left();
  return true;
}

// The count members of a valid encoding (for the fuzzing harness); empty when it fails the check.
template <class Msg>
std::vector<EncodedReader::CountField> countFields(const uint8_t* data, std::size_t size) {
  std::vector<EncodedReader::CountField> fields;
  EncodedReader r(data, size, nullptr);
  r.traceCounts(&fields);
  int64_t hash = 0;
  if (!r.readInteger(8, &hash, "fingerprint") || hash != Msg::getHash() || !Checker<Msg>::walk(r)) fields.clear();
  return fields;
}

// checkEncoded, then the generated decode. False (with the reason) when either refuses.
template <class Msg>
bool decodeChecked(const uint8_t* data, std::size_t size, Msg* msg, std::string* why = nullptr) {
  if (!checkEncoded<Msg>(data, size, why)) return false;
  try {
    if (msg->decode(data, 0, static_cast<int>(size)) >= 0) return true;
    if (why) *why = std::string(Checker<Msg>::kName) + ": the decoder refused it";
  } catch (const std::exception& e) {  // not expected after the check; kept as a last line
    if (why) *why = std::string(Checker<Msg>::kName) + ": the decoder threw: " + e.what();
  }
  return false;
}

}  // namespace glint::lcmtypes

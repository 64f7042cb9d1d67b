// MAVLink framing, written from the protocol's specification: v2 frames (magic 0xFD, the 10-byte
// header, 24-bit message id, trailing zeros of the payload truncated on send and zero-extended on
// receive, CRC-16/MCRF4XX with the message's CRC_EXTRA, optional 13-byte signature), v1 frames
// (0xFE) for reading, and a stream parser that resynchronises after garbage and survives split
// reads and any byte sequence. Message signing (SHA-256 over key, frame and link id + 48-bit
// timestamp in 10 µs since 2015-01-01) is an option on both sides.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <tuple>
#include <vector>

#include "autopilot/mavlink_messages.hpp"

namespace glint::mavlink {

inline constexpr uint8_t kMagicV1 = 0xFE;
inline constexpr uint8_t kMagicV2 = 0xFD;
inline constexpr uint8_t kIncompatSigned = 0x01;     // the only incompatibility flag MAVLink 2 defines
inline constexpr std::size_t kHeaderLengthV2 = 10;   // magic .. msgid
inline constexpr std::size_t kHeaderLengthV1 = 6;
inline constexpr std::size_t kSignatureLength = 13;  // link id, 6-byte timestamp, 6-byte signature
inline constexpr std::size_t kMaxFrameLength = kHeaderLengthV2 + 255 + 2 + kSignatureLength;

// A received frame, its payload zero-extended to 255 bytes.
struct Frame {
  uint8_t version = 2;  // 1 or 2
  uint8_t incompat_flags = 0, compat_flags = 0;
  uint8_t seq = 0, sysid = 0, compid = 0;
  uint32_t msgid = 0;
  uint8_t payload_length = 0;       // as sent (after truncation)
  std::array<uint8_t, 256> payload{};  // zero beyond payload_length
  bool is_signed = false;
  uint8_t link_id = 0;
  uint64_t sign_timestamp = 0;      // 10 µs units since 2015-01-01T00:00:00Z
  // The frame's bytes as received (magic .. signature), valid during the parser's callback only.
  const uint8_t* raw = nullptr;
  std::size_t raw_length = 0;

  template <class Msg> Msg as() const { return decodePayload<Msg>(payload.data(), payload_length); }
};

// A 32-byte secret shared by the ends of a signed link.
using SigningKey = std::array<uint8_t, 32>;

// The first 48 bits of SHA-256(key + frame bytes up to the link id + link id + timestamp): the
// signature of a frame whose first `signed_length` bytes (magic .. CRC, then link id and
// timestamp, i.e. all but the last 6) are given.
std::array<uint8_t, 6> signature48(const SigningKey& key, const uint8_t* frame, std::size_t signed_length);

// Signing on send: the frame carries the signed flag, the link id and a timestamp that never
// repeats (the larger of the clock now and the last one + 1).
struct SigningOptions {
  SigningKey key{};
  uint8_t link_id = 0;
};

// Builds frames from one system/component, with its own sequence counter.
class Encoder {
 public:
  Encoder(uint8_t sysid, uint8_t compid) : sysid_(sysid), compid_(compid) {}
  void enableSigning(const SigningOptions& options) { signing_ = options; }
  // The signing clock now, in 10 µs units since 2015-01-01 (the wall clock by default; tests set it).
  void setSigningClock(std::function<uint64_t()> clock) { signing_clock_ = std::move(clock); }

  // A v2 frame of msg (payload's trailing zeros truncated, at least one byte kept).
  template <class Msg> std::vector<uint8_t> encode(const Msg& msg) {
    uint8_t payload[256];
    const std::size_t length = encodePayload(msg, payload);
    return frameV2(Msg::kId, Msg::kCrcExtra, payload, length);
  }
  // A v1 frame (base fields only; message ids < 256): for tests and old peers.
  template <class Msg> std::vector<uint8_t> encodeV1(const Msg& msg) {
    static_assert(Msg::kId < 256, "MAVLink 1 carries 8-bit message ids only");
    uint8_t payload[256];
    encodePayload(msg, payload);
    return frameV1(static_cast<uint8_t>(Msg::kId), Msg::kCrcExtra, payload, Msg::kBaseLength);
  }
  std::vector<uint8_t> frameV2(uint32_t msgid, uint8_t crc_extra, const uint8_t* payload, std::size_t length);
  std::vector<uint8_t> frameV1(uint8_t msgid, uint8_t crc_extra, const uint8_t* payload, std::size_t length);

  uint8_t sysid() const { return sysid_; }
  uint8_t compid() const { return compid_; }

 private:
  uint8_t sysid_, compid_;
  uint8_t seq_ = 0;
  std::optional<SigningOptions> signing_;
  std::function<uint64_t()> signing_clock_;
  uint64_t last_sign_timestamp_ = 0;
};

// 10 µs units since 2015-01-01 of a Unix time in µs.
uint64_t signingTimestampFromUnixMicros(int64_t unix_us);

// What the parser saw, totals.
struct ParserCounts {
  uint64_t bytes = 0;
  uint64_t frames = 0;            // good frames handed on (CRC and, if required, signature ok)
  uint64_t frames_v1 = 0;         // of which MAVLink 1
  uint64_t crc_errors = 0;        // a known message whose CRC failed
  uint64_t unknown_ids = 0;       // frames of message ids glint does not know (CRC unchecked, skipped)
  uint64_t bad_incompat = 0;      // headers with unknown incompatibility flags (not a frame)
  uint64_t bytes_skipped = 0;     // garbage between frames
  uint64_t resyncs = 0;           // times the parser lost and found the frame boundary
  uint64_t signature_failures = 0;  // signed frames with a wrong signature (with a key)
  uint64_t replayed = 0;          // signed frames whose timestamp did not advance on their stream
  uint64_t unsigned_refused = 0;  // unsigned frames when signatures are required
  uint64_t seq_lost = 0;          // frames missing from each sender's sequence numbers
};

// Verification on receive: with a key, signed frames are checked and replays refused (per
// system, component and link id the timestamp must advance, and a new stream's first timestamp
// be within a minute of the local clock if one is given); with `require_signed`, unsigned frames
// are refused too (the protocol's rule for a signed link).
struct VerifyOptions {
  SigningKey key{};
  bool require_signed = true;
  // The local signing clock (10 µs since 2015), for the one-minute check of a new stream; unset: none.
  std::function<uint64_t()> clock;
};

// A resynchronising stream parser: feed it any bytes, in any pieces; it calls on_frame for every
// good frame of a known message and counts everything else. Never allocates per byte, never
// throws, never waits for more bytes than one frame's stated length.
class Parser {
 public:
  using FrameHandler = std::function<void(const Frame&)>;
  explicit Parser(FrameHandler on_frame) : on_frame_(std::move(on_frame)) {}
  void enableVerification(VerifyOptions options) { verify_ = std::move(options); }

  void feed(const uint8_t* data, std::size_t length);
  // The input has ended (a file, a closed link): a frame start still waiting for bytes that will
  // not come is taken for garbage, and any complete frame behind it is read.
  void flush();
  const ParserCounts& counts() const { return counts_; }

 private:
  // Tries to take one frame from the start of buf_; returns the bytes consumed (0: need more).
  std::size_t tryFrame();
  void consumeBuffered(bool at_end);
  std::size_t frameLength() const;  // stated length of the frame at buf_[0], 0 if not yet known
  bool acceptSignature(const Frame& frame, const uint8_t* bytes, std::size_t length);
  void noteSequence(const Frame& frame);

  FrameHandler on_frame_;
  std::optional<VerifyOptions> verify_;
  ParserCounts counts_;
  std::array<uint8_t, 2 * kMaxFrameLength> buf_{};
  std::size_t buffered_ = 0;
  uint64_t stream_offset_ = 0;  // of buf_[0] in the whole input
  uint64_t shadow_end_ = 0;     // the end of the last unknown frame's span
  bool in_garbage_ = false;
  std::map<std::tuple<uint8_t, uint8_t, uint8_t>, uint64_t> last_timestamp_;  // (sysid, compid, link) -> ts
  std::map<std::pair<uint8_t, uint8_t>, uint8_t> last_seq_;                   // (sysid, compid) -> seq
};

}  // namespace glint::mavlink

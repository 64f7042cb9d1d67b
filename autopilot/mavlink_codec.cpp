#include "autopilot/mavlink_codec.hpp"

#include <openssl/evp.h>

#include <algorithm>
#include <chrono>
#include <cstring>

namespace glint::mavlink {

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "the payload (de)serialisation assumes a little-endian host");

namespace {

constexpr int64_t kSigningEpochUnixUs = 1'420'070'400'000'000;  // 2015-01-01T00:00:00Z
constexpr uint64_t kOneMinute10us = 60ull * 100'000;

const MessageInfo kMessages[] = {
#define GLINT_MAVLINK_INFO(M) {M::kId, M::kName, M::kCrcExtra, M::kBaseLength, M::kLength}
    GLINT_MAVLINK_INFO(Heartbeat),        GLINT_MAVLINK_INFO(SysStatus),
    GLINT_MAVLINK_INFO(Attitude),         GLINT_MAVLINK_INFO(LocalPositionNed),
    GLINT_MAVLINK_INFO(CommandLong),      GLINT_MAVLINK_INFO(CommandAck),
    GLINT_MAVLINK_INFO(SetPositionTargetLocalNed), GLINT_MAVLINK_INFO(DistanceSensor),
    GLINT_MAVLINK_INFO(ExtendedSysState), GLINT_MAVLINK_INFO(StatusText),
    GLINT_MAVLINK_INFO(Odometry),
#undef GLINT_MAVLINK_INFO
};

uint16_t crcOf(const uint8_t* bytes, std::size_t length, uint8_t crc_extra) {
  uint16_t crc = kCrcInit;
  for (std::size_t k = 0; k < length; ++k) crc = crcAccumulate(bytes[k], crc);
  return crcAccumulate(crc_extra, crc);
}

uint64_t wallSigningClock() {
  const auto now = std::chrono::system_clock::now().time_since_epoch();
  return signingTimestampFromUnixMicros(std::chrono::duration_cast<std::chrono::microseconds>(now).count());
}

}  // namespace

const MessageInfo* findMessage(uint32_t id) {
  for (const auto& m : kMessages)
    if (m.id == id) return &m;
  return nullptr;
}

uint64_t signingTimestampFromUnixMicros(int64_t unix_us) {
  return unix_us <= kSigningEpochUnixUs ? 0 : static_cast<uint64_t>(unix_us - kSigningEpochUnixUs) / 10;
}

std::array<uint8_t, 6> signature48(const SigningKey& key, const uint8_t* frame, std::size_t signed_length) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int digest_length = 0;
  EVP_MD_CTX* ctx = EVP_MD_CTX_new();
  EVP_DigestInit_ex(ctx, EVP_sha256(), nullptr);
  EVP_DigestUpdate(ctx, key.data(), key.size());
  EVP_DigestUpdate(ctx, frame, signed_length);
  EVP_DigestFinal_ex(ctx, digest, &digest_length);
  EVP_MD_CTX_free(ctx);
  std::array<uint8_t, 6> out{};
  std::memcpy(out.data(), digest, out.size());
  return out;
}

std::vector<uint8_t> Encoder::frameV2(uint32_t msgid, uint8_t crc_extra, const uint8_t* payload, std::size_t length) {
  while (length > 1 && payload[length - 1] == 0) --length;  // the first byte is never truncated
  std::vector<uint8_t> f;
  f.reserve(kHeaderLengthV2 + length + 2 + (signing_ ? kSignatureLength : 0));
  f.push_back(kMagicV2);
  f.push_back(static_cast<uint8_t>(length));
  f.push_back(signing_ ? kIncompatSigned : 0);
  f.push_back(0);  // compat flags
  f.push_back(seq_++);
  f.push_back(sysid_);
  f.push_back(compid_);
  f.push_back(static_cast<uint8_t>(msgid & 0xFF));
  f.push_back(static_cast<uint8_t>((msgid >> 8) & 0xFF));
  f.push_back(static_cast<uint8_t>((msgid >> 16) & 0xFF));
  f.insert(f.end(), payload, payload + length);
  const uint16_t crc = crcOf(f.data() + 1, f.size() - 1, crc_extra);
  f.push_back(static_cast<uint8_t>(crc & 0xFF));
  f.push_back(static_cast<uint8_t>(crc >> 8));
  if (signing_) {
    const uint64_t now = signing_clock_ ? signing_clock_() : wallSigningClock();
    const uint64_t ts = std::max(now, last_sign_timestamp_ + 1);
    last_sign_timestamp_ = ts;
    f.push_back(signing_->link_id);
    for (int b = 0; b < 6; ++b) f.push_back(static_cast<uint8_t>((ts >> (8 * b)) & 0xFF));
    const auto sig = signature48(signing_->key, f.data(), f.size());
    f.insert(f.end(), sig.begin(), sig.end());
  }
  return f;
}

std::vector<uint8_t> Encoder::frameV1(uint8_t msgid, uint8_t crc_extra, const uint8_t* payload, std::size_t length) {
  std::vector<uint8_t> f;
  f.reserve(kHeaderLengthV1 + length + 2);
  f.push_back(kMagicV1);
  f.push_back(static_cast<uint8_t>(length));
  f.push_back(seq_++);
  f.push_back(sysid_);
  f.push_back(compid_);
  f.push_back(msgid);
  f.insert(f.end(), payload, payload + length);
  const uint16_t crc = crcOf(f.data() + 1, f.size() - 1, crc_extra);
  f.push_back(static_cast<uint8_t>(crc & 0xFF));
  f.push_back(static_cast<uint8_t>(crc >> 8));
  return f;
}

void Parser::feed(const uint8_t* data, std::size_t length) {
  counts_.bytes += length;
  while (length > 0) {
    const std::size_t take = std::min(length, buf_.size() - buffered_);
    std::memcpy(buf_.data() + buffered_, data, take);
    buffered_ += take;
    data += take;
    length -= take;
    consumeBuffered(false);
  }
}

void Parser::flush() { consumeBuffered(true); }

// Takes every complete frame from buf_; what is left is less than one frame, or the start of one
// (at the end of the input: nothing).
void Parser::consumeBuffered(bool at_end) {
  std::size_t begin = 0;
  while (begin < buffered_) {
    if (buf_[begin] != kMagicV2 && buf_[begin] != kMagicV1) {
      const uint8_t* start = buf_.data() + begin;
      const uint8_t* end = buf_.data() + buffered_;
      const uint8_t* next = std::find_if(start, end, [](uint8_t b) { return b == kMagicV2 || b == kMagicV1; });
      const uint64_t from = stream_offset_ + begin, to = stream_offset_ + static_cast<uint64_t>(next - buf_.data());
      // Bytes inside an unknown frame's span are its payload, not garbage.
      if (to > shadow_end_) {
        counts_.bytes_skipped += to - std::max(from, shadow_end_);
        if (!in_garbage_) ++counts_.resyncs;
        in_garbage_ = true;
      }
      begin = static_cast<std::size_t>(next - buf_.data());
      continue;
    }
    if (begin > 0) {  // tryFrame reads from buf_[0]
      std::memmove(buf_.data(), buf_.data() + begin, buffered_ - begin);
      buffered_ -= begin;
      stream_offset_ += begin;
      begin = 0;
    }
    std::size_t used = tryFrame();
    if (used == 0) {
      if (!at_end) break;
      used = 1;  // a start that the input will never complete
      if (stream_offset_ >= shadow_end_) ++counts_.bytes_skipped;
    }
    begin = used;
  }
  if (begin > 0) {
    std::memmove(buf_.data(), buf_.data() + begin, buffered_ - begin);
    buffered_ -= begin;
    stream_offset_ += begin;
  }
}

std::size_t Parser::frameLength() const {
  if (buffered_ < 2) return 0;
  const std::size_t payload = buf_[1];
  if (buf_[0] == kMagicV1) return kHeaderLengthV1 + payload + 2;
  if (buffered_ < 3) return 0;
  const bool is_signed = (buf_[2] & kIncompatSigned) != 0;
  return kHeaderLengthV2 + payload + 2 + (is_signed ? kSignatureLength : 0);
}

// One frame at buf_[0] (a magic byte there): the bytes it takes (a whole frame, or 1 to step over
// a false start), or 0 when more bytes are needed.
std::size_t Parser::tryFrame() {
  const std::size_t length = frameLength();
  const uint8_t* b = buf_.data();
  if (length == 0 || buffered_ < (b[0] == kMagicV1 ? kHeaderLengthV1 : kHeaderLengthV2)) return 0;
  Frame frame;
  frame.version = b[0] == kMagicV1 ? 1 : 2;
  frame.payload_length = b[1];
  std::size_t header_length = kHeaderLengthV1;
  if (frame.version == 1) {
    frame.seq = b[2]; frame.sysid = b[3]; frame.compid = b[4]; frame.msgid = b[5];
  } else {
    header_length = kHeaderLengthV2;
    frame.incompat_flags = b[2]; frame.compat_flags = b[3];
    frame.seq = b[4]; frame.sysid = b[5]; frame.compid = b[6];
    frame.msgid = static_cast<uint32_t>(b[7]) | (static_cast<uint32_t>(b[8]) << 8) | (static_cast<uint32_t>(b[9]) << 16);
    frame.is_signed = (frame.incompat_flags & kIncompatSigned) != 0;
  }
  const bool shadowed = stream_offset_ < shadow_end_;  // inside an unknown frame's span
  // Only the signed flag is defined: any other incompatibility bit is a false start (garbage).
  if ((frame.incompat_flags & ~kIncompatSigned) != 0) {
    if (!shadowed) ++counts_.bad_incompat;
    return 1;
  }
  const MessageInfo* info = findMessage(frame.msgid);
  if (info == nullptr) {
    // Not checkable without its CRC_EXTRA, and it may be a false start in garbage: so it is not
    // stepped over (that could swallow a real frame behind it) but scanned, its span marked so
    // that the false starts inside a real unknown frame's payload are not counted as errors.
    if (!shadowed) ++counts_.unknown_ids;
    shadow_end_ = std::max(shadow_end_, stream_offset_ + length);
    in_garbage_ = false;
    return 1;
  }
  if (buffered_ < length) return 0;  // a known message: wait for all of it
  const std::size_t crc_at = header_length + frame.payload_length;
  const uint16_t crc = crcOf(b + 1, crc_at - 1, info->crc_extra);
  if (static_cast<uint16_t>(b[crc_at] | (b[crc_at + 1] << 8)) != crc) {
    if (!shadowed) ++counts_.crc_errors;
    return 1;  // a false start or a damaged frame: look for the next magic byte
  }
  in_garbage_ = false;
  if (frame.is_signed) {
    const uint8_t* sig = b + crc_at + 2;
    frame.link_id = sig[0];
    for (int k = 0; k < 6; ++k) frame.sign_timestamp |= static_cast<uint64_t>(sig[1 + k]) << (8 * k);
  }
  if (!acceptSignature(frame, b, length)) {
    // Header, payload and CRC were good; the signature may be damaged, or the frame cut short
    // and its "signature" the next frame's first bytes: those are read again.
    return frame.is_signed ? crc_at + 2 : length;
  }
  std::memcpy(frame.payload.data(), b + header_length, frame.payload_length);
  noteSequence(frame);
  frame.raw = b;
  frame.raw_length = length;
  ++counts_.frames;
  if (frame.version == 1) ++counts_.frames_v1;
  on_frame_(frame);
  return length;
}

bool Parser::acceptSignature(const Frame& frame, const uint8_t* bytes, std::size_t length) {
  if (!verify_) return true;  // no key: signed frames are read as any other
  if (!frame.is_signed) {
    if (!verify_->require_signed) return true;
    ++counts_.unsigned_refused;
    return false;
  }
  const auto expected = signature48(verify_->key, bytes, length - 6);
  if (std::memcmp(expected.data(), bytes + length - 6, 6) != 0) {
    ++counts_.signature_failures;
    return false;
  }
  const auto stream = std::make_tuple(frame.sysid, frame.compid, frame.link_id);
  const auto it = last_timestamp_.find(stream);
  if (it != last_timestamp_.end()) {
    if (frame.sign_timestamp <= it->second) {
      ++counts_.replayed;
      return false;
    }
  } else if (verify_->clock) {
    const uint64_t now = verify_->clock();
    const uint64_t gap = now > frame.sign_timestamp ? now - frame.sign_timestamp : frame.sign_timestamp - now;
    if (gap > kOneMinute10us) {
      ++counts_.replayed;
      return false;
    }
  }
  if (last_timestamp_.size() > 4096 && it == last_timestamp_.end()) last_timestamp_.clear();  // bounded
  last_timestamp_[stream] = frame.sign_timestamp;
  return true;
}

void Parser::noteSequence(const Frame& frame) {
  const auto key = std::make_pair(frame.sysid, frame.compid);
  const auto it = last_seq_.find(key);
  if (it != last_seq_.end()) counts_.seq_lost += static_cast<uint8_t>(frame.seq - it->second - 1);
  last_seq_[key] = frame.seq;
}

}  // namespace glint::mavlink

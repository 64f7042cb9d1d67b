// The stream parser fuzzed: a million random and mutated frames (seeded, so a failure repeats).
// Nothing may crash or hang; every intact frame comes through exactly as sent; every damaged one
// leaves a count (CRC error, unknown id, bad flags, skipped bytes).
#include <gtest/gtest.h>

#include <chrono>
#include <random>
#include <string>
#include <unordered_map>

#include "autopilot/mavlink_codec.hpp"

namespace mav = glint::mavlink;

namespace {

// A random frame of a random known message (v2, some signed, some v1).
std::vector<uint8_t> randomFrame(std::mt19937_64& rng, mav::Encoder& enc, mav::Encoder& signer) {
  std::vector<uint8_t> out;
  const int pick = static_cast<int>(rng() % 11);
  const int flavour = static_cast<int>(rng() % 10);
  int k = 0;
  mav::forEachMessageType([&](auto proto) {
    using Msg = decltype(proto);
    if (k++ != pick) return;
    uint8_t raw[256];
    for (auto& b : raw) b = static_cast<uint8_t>(rng());
    const std::size_t zero_from = rng() % (Msg::kLength + 1);  // trailing zeros: truncation
    std::fill(raw + zero_from, raw + 256, 0);
    const Msg m = mav::decodePayload<Msg>(raw, Msg::kLength);
    if (flavour == 0 && Msg::kId < 256) {
      if constexpr (Msg::kId < 256) out = enc.encodeV1(m);
    } else if (flavour == 1) {
      out = signer.encode(m);
    } else {
      out = enc.encode(m);
    }
  });
  return out;
}

}  // namespace

TEST(MavlinkFuzz, MillionMutatedFramesEveryIntactOneThroughEveryBadOneCounted) {
  std::mt19937_64 rng(20261224);
  // Many senders, so that sender and sequence number tell frames with equal payloads apart.
  std::vector<mav::Encoder> senders;
  for (int id = 1; id <= 250; ++id) senders.emplace_back(static_cast<uint8_t>(id), 1);
  mav::Encoder signer(251, 1);
  mav::SigningKey key{};
  for (std::size_t i = 0; i < key.size(); ++i) key[i] = static_cast<uint8_t>(3 * i + 11);
  signer.enableSigning({key, 1});
  signer.setSigningClock([] { return uint64_t{1}; });

  // Frames are told apart by sender, id and payload (random: unique in practice).
  auto identity = [](uint8_t sysid, uint8_t seq, uint32_t msgid, const uint8_t* payload, std::size_t n) {
    std::string id(reinterpret_cast<const char*>(payload), n);
    while (!id.empty() && id.back() == '\0') id.pop_back();
    return std::to_string(sysid) + ":" + std::to_string(seq) + ":" + std::to_string(msgid) + ":" + id;
  };
  std::unordered_map<std::string, int> intact_sent;
  uint64_t intact = 0, mutated = 0, delivered_intact = 0, delivered_other = 0, fed = 0;
  mav::Parser parser([&](const mav::Frame& f) {
    auto it = intact_sent.find(identity(f.sysid, f.seq, f.msgid, f.payload.data(), f.payload_length));
    if (it != intact_sent.end() && it->second > 0) {
      --it->second;
      ++delivered_intact;
    } else {
      ++delivered_other;
    }
  });
  // Signatures checked (unsigned frames still taken): a damaged signature is a bad frame too.
  parser.enableVerification({key, /*require_signed=*/false, nullptr});
  const auto start = std::chrono::steady_clock::now();
  constexpr int kFrames = 1'000'000;
  std::vector<uint8_t> chunk;
  for (int n = 0; n < kFrames; ++n) {
    auto f = randomFrame(rng, senders[static_cast<std::size_t>(n) % senders.size()], signer);
    const int what = static_cast<int>(rng() % 8);
    if (what == 0) {
      // One byte changed, anywhere but the first (a changed magic byte is plain garbage).
      const std::size_t at = 1 + rng() % (f.size() - 1);
      f[at] = static_cast<uint8_t>(f[at] ^ (1 + rng() % 255));
      ++mutated;
    } else if (what == 1) {  // (when what > 1 the frame stays intact)
      f.resize(1 + rng() % (f.size() - 1));  // cut short
      ++mutated;
    }
    auto note_intact = [&] {
      const bool v1 = f[0] == mav::kMagicV1;
      const std::size_t header = v1 ? mav::kHeaderLengthV1 : mav::kHeaderLengthV2;
      const uint32_t msgid = v1 ? f[5] : (f[7] | (f[8] << 8) | (f[9] << 16));
      ++intact_sent[identity(f[v1 ? 3 : 5], f[v1 ? 2 : 4], msgid, f.data() + header, f[1])];
      ++intact;
    };
    if (what == 2) {
      // Random garbage before the frame (may itself hold magic bytes).
      std::vector<uint8_t> g(rng() % 40);
      for (auto& b : g) b = static_cast<uint8_t>(rng() % 4 == 0 ? 0xFD : rng());
      chunk.insert(chunk.end(), g.begin(), g.end());
      note_intact();
    } else if (what > 2) {
      note_intact();
    }
    chunk.insert(chunk.end(), f.begin(), f.end());
    // Fed in random pieces: split reads anywhere.
    if (chunk.size() > 4096 || n == kFrames - 1) {
      std::size_t at = 0;
      while (at < chunk.size()) {
        const std::size_t piece = std::min<std::size_t>(chunk.size() - at, 1 + rng() % 600);
        parser.feed(chunk.data() + at, piece);
        at += piece;
        fed += piece;
      }
      chunk.clear();
    }
  }
  parser.flush();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const auto& c = parser.counts();
  // Damaged frames read as good: only where the CRC still matched by chance. A changed byte is
  // always caught (CRC-16 catches every burst up to 16 bits); a cut is not always: a frame that
  // lost its last byte, followed by a frame whose magic byte equals that byte (1 in 256), passes,
  // and takes the next frame's magic byte with it. The protocol cannot tell; no parser can.
  EXPECT_LE(delivered_other, mutated / 5000);
  // Every intact frame is read, but for the one right behind such a frame: a damaged frame
  // before it delays it, never swallows it.
  EXPECT_LE(intact - delivered_intact, delivered_other);
  EXPECT_GE(delivered_intact, intact - intact / 20000);
  // Every damaged frame left a trace.
  const uint64_t traces = c.crc_errors + c.unknown_ids + c.bad_incompat + c.resyncs + c.signature_failures;
  EXPECT_GE(traces + delivered_other, mutated);
  EXPECT_EQ(c.bytes, fed);
  std::printf("fuzz: %d frames (%llu intact, %llu damaged) in %.2f s: intact read %llu, damaged read %llu, crc %llu, "
              "unknown %llu, bad flags %llu, resyncs %llu, skipped bytes %llu, signature failures %llu\n",
              kFrames, static_cast<unsigned long long>(intact), static_cast<unsigned long long>(mutated), seconds,
              static_cast<unsigned long long>(delivered_intact), static_cast<unsigned long long>(delivered_other),
              static_cast<unsigned long long>(c.crc_errors),
              static_cast<unsigned long long>(c.unknown_ids), static_cast<unsigned long long>(c.bad_incompat),
              static_cast<unsigned long long>(c.resyncs), static_cast<unsigned long long>(c.bytes_skipped),
              static_cast<unsigned long long>(c.signature_failures));
  EXPECT_LT(seconds, 60.0);  // no hang (a generous bound, not a speed test)
}

TEST(MavlinkFuzz, MillionRandomByteFramesNeverCrash) {
  std::mt19937_64 rng(7);
  uint64_t delivered = 0;
  mav::Parser parser([&](const mav::Frame& f) {
    ++delivered;
    EXPECT_LE(f.payload_length, 255);
  });
  std::vector<uint8_t> buf;
  uint64_t fed = 0;
  for (int n = 0; n < 1'000'000; ++n) {
    // A magic byte, a plausible header, then random bytes: the hardest garbage.
    buf.assign(8 + rng() % 64, 0);
    for (auto& b : buf) b = static_cast<uint8_t>(rng());
    buf[0] = (rng() & 1) ? 0xFD : 0xFE;
    if (rng() % 2) buf[2] = 0;  // valid incompat flags half the time
    parser.feed(buf.data(), buf.size());
    fed += buf.size();
  }
  parser.flush();
  const auto& c = parser.counts();
  EXPECT_EQ(c.bytes, fed);
  // Random bytes pass a CRC-16 about once in 65536 tries of a known id.
  EXPECT_LT(delivered, 200u);
  std::printf("random: delivered %llu, crc %llu, unknown %llu, bad flags %llu, skipped %llu of %llu bytes\n",
              static_cast<unsigned long long>(delivered), static_cast<unsigned long long>(c.crc_errors),
              static_cast<unsigned long long>(c.unknown_ids), static_cast<unsigned long long>(c.bad_incompat),
              static_cast<unsigned long long>(c.bytes_skipped), static_cast<unsigned long long>(fed));
  EXPECT_GT(c.unknown_ids, 10000u);
  EXPECT_GT(c.crc_errors + c.bad_incompat, 10000u);
}

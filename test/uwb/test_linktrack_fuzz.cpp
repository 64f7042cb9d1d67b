// The LinkTrack stream parser fuzzed (seeded, so a failure repeats): a million random frames,
// mutated or not, with garbage and other frame types between them, fed in random pieces; and a
// million random byte runs that look like frame starts. Nothing may crash or hang; every intact
// frame comes through exactly as sent, but for the few a damaged one takes with it; every damaged
// one leaves a count. The 8-bit checksum is what limits this: a damaged frame that still spans
// consistent lengths passes it 1 time in 256, and then takes the start of the frame behind it.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <random>
#include <string_view>
#include <unordered_map>

#include "uwb/linktrack.hpp"

namespace lt = glint::linktrack;

namespace {

lt::LinkTrackFrame randomFrame(std::mt19937_64& rng) {
  lt::LinkTrackFrame f;
  f.type = rng() % 2 ? lt::FrameType::kNodeFrame2 : lt::FrameType::kNodeFrame3;
  f.role = static_cast<uint8_t>(rng() % 7);
  f.id = static_cast<uint8_t>(rng());
  f.system_time_ms = static_cast<uint32_t>(rng());  // with the local time: the frame's identity
  f.local_time_ms = static_cast<uint32_t>(rng());
  f.supply_voltage_v = static_cast<double>(rng() % 6000) / 1000.0;
  const bool nf2 = f.type == lt::FrameType::kNodeFrame2;
  for (int k = 0; k < 3 && nf2; ++k) {
    f.position_m[k] = static_cast<int32_t>(rng() % 200001) / 1000.0 - 100.0;
    f.velocity_m_s[k] = static_cast<int32_t>(rng() % 200001) / 10000.0 - 10.0;
  }
  f.nodes.resize(rng() % 1000 == 0 ? rng() % 256 : rng() % 9);
  for (auto& n : f.nodes) {
    n.role = static_cast<uint8_t>(rng() % 7);
    n.id = static_cast<uint8_t>(rng());
    n.distance_m = static_cast<int32_t>(rng() % 60001) / 1000.0 - 10.0;  // some negative
    n.fp_rssi_dbm = 0.0 - 0.5 * static_cast<double>(rng() % 256);
    n.rx_rssi_dbm = 0.0 - 0.5 * static_cast<double>(rng() % 256);
    n.system_time_ms = nf2 ? static_cast<uint32_t>(rng()) : 0;
  }
  return f;
}

uint64_t identity(const lt::LinkTrackFrame& f) {
  return (static_cast<uint64_t>(f.system_time_ms) << 32) ^ f.local_time_ms ^ (static_cast<uint64_t>(f.type) << 60);
}
uint64_t contentHash(const std::vector<uint8_t>& bytes) {
  return std::hash<std::string_view>{}(std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

// A frame of another function mark (a length field and a good checksum).
std::vector<uint8_t> otherFrame(std::mt19937_64& rng) {
  static const uint8_t marks[] = {0x02, 0x03, 0x06, 0x07, 0x08, 0x09, 0x0A, 0x7F};
  std::vector<uint8_t> f(5 + rng() % 80);
  for (auto& b : f) b = static_cast<uint8_t>(rng());
  f[0] = 0x55;
  f[1] = marks[rng() % 8];
  f[2] = static_cast<uint8_t>(f.size());
  f[3] = static_cast<uint8_t>(f.size() >> 8);
  uint8_t sum = 0;
  for (std::size_t i = 0; i + 1 < f.size(); ++i) sum = static_cast<uint8_t>(sum + f[i]);
  f.back() = sum;
  return f;
}

void feedInPieces(lt::LinkTrackParser& parser, const std::vector<uint8_t>& chunk, std::mt19937_64& rng) {
  std::size_t at = 0;
  while (at < chunk.size()) {
    const std::size_t piece = std::min<std::size_t>(chunk.size() - at, 1 + rng() % 600);
    parser.feed(chunk.data() + at, piece);
    at += piece;
  }
}

}  // namespace

TEST(LinkTrackFuzz, MillionFramesEveryIntactOneThroughEveryDamagedOneCounted) {
  std::mt19937_64 rng(20260611);
  std::unordered_map<uint64_t, uint64_t> intact_sent;  // identity -> hash of its bytes
  uint64_t intact = 0, changed = 0, cut = 0, others = 0, delivered_intact = 0, delivered_other = 0, fed = 0;
  uint64_t negative_distances = 0;
  lt::LinkTrackParser parser([&](const lt::LinkTrackFrame& f) {
    for (const auto& n : f.nodes) negative_distances += n.distance_m < 0;
    auto it = intact_sent.find(identity(f));
    if (it != intact_sent.end() && it->second == contentHash(lt::encodeFrame(f))) {
      intact_sent.erase(it);
      ++delivered_intact;
    } else {
      ++delivered_other;
    }
  });
  const auto start = std::chrono::steady_clock::now();
  constexpr int kFrames = 1'000'000;
  std::vector<uint8_t> chunk;
  for (int n = 0; n < kFrames; ++n) {
    const lt::LinkTrackFrame frame = randomFrame(rng);
    std::vector<uint8_t> f = lt::encodeFrame(frame);
    const int what = static_cast<int>(rng() % 8);
    if (what == 0) {  // one byte changed, anywhere (a changed header byte makes it garbage)
      const std::size_t at = rng() % f.size();
      f[at] = static_cast<uint8_t>(f[at] ^ (1 + rng() % 255));
      ++changed;
    } else if (what == 1) {  // cut short
      f.resize(1 + rng() % (f.size() - 1));
      ++cut;
    } else {  // intact
      if (what == 2) {  // garbage before it, rich in header bytes and plausible starts
        std::vector<uint8_t> g(rng() % 40);
        for (auto& b : g) b = static_cast<uint8_t>(rng() % 4 == 0 ? 0x55 : rng() % 4 == 0 ? 4 + rng() % 2 : rng());
        chunk.insert(chunk.end(), g.begin(), g.end());
      } else if (what == 3) {  // a frame of another type before it
        const auto o = otherFrame(rng);
        chunk.insert(chunk.end(), o.begin(), o.end());
        ++others;
      }
      intact_sent[identity(frame)] = contentHash(f);
      ++intact;
    }
    chunk.insert(chunk.end(), f.begin(), f.end());
    if (chunk.size() > 4096 || n == kFrames - 1) {
      feedInPieces(parser, chunk, rng);
      fed += chunk.size();
      chunk.clear();
    }
  }
  parser.flush();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const auto& c = parser.counts();
  const uint64_t damaged = changed + cut;
  std::printf("fuzz: %d frames (%llu intact, %llu changed, %llu cut, %llu other-type) in %.2f s: intact read %llu, "
              "damaged read %llu; checksum %llu, length %llu, cut short %llu, other types %llu, resyncs %llu, "
              "skipped %llu of %llu bytes; %llu negative distances reported\n",
              kFrames, (unsigned long long)intact, (unsigned long long)changed, (unsigned long long)cut,
              (unsigned long long)others, seconds, (unsigned long long)delivered_intact,
              (unsigned long long)delivered_other, (unsigned long long)c.checksum_failures,
              (unsigned long long)c.length_errors, (unsigned long long)c.cut_short,
              (unsigned long long)c.other_types, (unsigned long long)c.resyncs,
              (unsigned long long)c.bytes_skipped, (unsigned long long)c.bytes,
              (unsigned long long)negative_distances);
  EXPECT_EQ(c.bytes, fed);
  EXPECT_EQ(c.bytes, c.frame_bytes + c.other_bytes + c.bytes_skipped);
  EXPECT_EQ(c.frames, delivered_intact + delivered_other);
  // A changed byte always changes the sum mod 256, so a damaged frame read as good is one whose
  // lengths were changed or cut and still agreed, then passed the checksum (1 in 256): fewer
  // than 1 in 256 of the damaged frames.
  EXPECT_LE(delivered_other, damaged / 256);
  // Such a frame takes the start of the frame behind it (at most two short ones): no intact
  // frame is lost otherwise.
  EXPECT_LE(intact - delivered_intact, 2 * delivered_other);
  EXPECT_GE(delivered_intact, intact - intact / 1000);
  // Every damaged frame left a trace: a failed checksum or length, a cut, or a resync.
  EXPECT_GE(c.checksum_failures + c.length_errors + c.cut_short + c.resyncs + delivered_other, damaged);
  EXPECT_GE(c.cut_short, cut / 2);
  EXPECT_GE(c.other_types + 2 * delivered_other, others);
  EXPECT_GT(negative_distances, 0u);  // reported, not refused
  EXPECT_LT(seconds, 60.0);  // no hang (a generous bound, not a speed test)
}

TEST(LinkTrackFuzz, MillionRandomByteRunsNeverCrash) {
  std::mt19937_64 rng(7);
  uint64_t delivered = 0, roundtrips = 0, fed = 0;
  lt::LinkTrackParser parser([&](const lt::LinkTrackFrame& f) {
    ++delivered;
    EXPECT_LE(f.nodes.size(), 255u);
    // Whatever passed is a well-formed frame: it encodes and decodes to itself.
    if (roundtrips < 2000) {
      const auto bytes = lt::encodeFrame(f);
      lt::LinkTrackFrame back;
      EXPECT_TRUE(lt::decodeFrame(bytes.data(), bytes.size(), back));
      EXPECT_EQ(back.nodes.size(), f.nodes.size());
      ++roundtrips;
    }
  });
  std::vector<uint8_t> buf;
  for (int n = 0; n < 1'000'000; ++n) {
    // A header, a function mark, and half the time a length and node count that agree: the
    // hardest garbage, which only the checksum can refuse.
    const bool nf2 = rng() & 1;
    const std::size_t count = rng() % 12;
    const bool consistent = rng() & 1;
    const std::size_t length = consistent ? (nf2 ? 120 + 13 * count : 22 + 7 * count) : 4 + rng() % 200;
    buf.assign(length, 0);
    for (auto& b : buf) b = static_cast<uint8_t>(rng());
    buf[0] = 0x55;
    buf[1] = rng() % 8 == 0 ? static_cast<uint8_t>(rng()) : (nf2 ? 0x04 : 0x05);
    if (consistent) {
      buf[2] = static_cast<uint8_t>(length);
      buf[3] = static_cast<uint8_t>(length >> 8);
      buf[nf2 ? 118 : 20] = static_cast<uint8_t>(count);
    }
    parser.feed(buf.data(), buf.size());
    fed += buf.size();
  }
  parser.flush();
  const auto& c = parser.counts();
  std::printf("random: delivered %llu; checksum %llu, length %llu, cut short %llu, other types %llu, resyncs %llu, "
              "skipped %llu of %llu bytes\n",
              (unsigned long long)delivered, (unsigned long long)c.checksum_failures,
              (unsigned long long)c.length_errors, (unsigned long long)c.cut_short,
              (unsigned long long)c.other_types, (unsigned long long)c.resyncs,
              (unsigned long long)c.bytes_skipped, (unsigned long long)fed);
  EXPECT_EQ(c.bytes, fed);
  EXPECT_EQ(c.bytes, c.frame_bytes + c.other_bytes + c.bytes_skipped);
  EXPECT_EQ(c.frames, delivered);
  // About 7/16 of the runs are consistent NodeFrame2/3: 1 in 256 of them passes the checksum.
  EXPECT_LT(delivered, 1'000'000u * 7 / 16 / 256 * 3 / 2);
  EXPECT_GT(c.checksum_failures, 100'000u);
  EXPECT_GT(c.length_errors, 100'000u);
}

// Signed messages: the signer's trailer, the verifier's refusals (bad tag, wrong key, truncated,
// unsigned, replayed, too old, another channel), its reorder window per channel and the sender's
// stale horizon, a restarted sender, key
// files, and an LcmBus over memq:// with a key refusing what a keyless publisher sends.
#include <gtest/gtest.h>

#include <glint/agent_state_t.hpp>
#include <glint/formation_t.hpp>
#include <glint/status_t.hpp>
#include <glint/uwb_range_t.hpp>
#include <glint/velocity_cmd_t.hpp>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <random>

#include "runtime/bus.hpp"
#include "runtime/log_bus.hpp"
#include "runtime/signing.hpp"

using glint::runtime::installSigning;
using glint::runtime::LcmBus;
using glint::runtime::MessageSigner;
using glint::runtime::MessageVerifier;
using glint::runtime::SwarmKey;
using glint::runtime::SwarmKeyError;
using Result = glint::runtime::MessageVerifier::Result;

namespace {

SwarmKey randomKey(uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<uint8_t> bytes(32);
  for (auto& b : bytes) b = static_cast<uint8_t>(rng());
  return SwarmKey::fromBytes(bytes);
}

std::vector<uint8_t> payload(std::size_t n, uint8_t first = 7) {
  std::vector<uint8_t> p(n);
  for (std::size_t k = 0; k < n; ++k) p[k] = static_cast<uint8_t>(first + k * 13);
  return p;
}

struct Fixture : ::testing::Test {
  SwarmKey key = randomKey(1);
  MessageSigner signer{key, "glint-sim", 1000};
  MessageVerifier verifier{key};
  std::vector<uint8_t> signedMessage(const std::string& channel, const std::vector<uint8_t>& p) {
    std::vector<uint8_t> m = p;
    signer.sign(channel, &m);
    return m;
  }
  // Each call a fresh copy, so the verifier never takes it for one delivery to several subscribers.
  Result verify(const std::string& channel, std::vector<uint8_t> m, uint32_t* size = nullptr) {
    uint32_t payload_size = 0;
    copies_.push_back(std::move(m));
    const auto& c = copies_.back();
    const Result r = verifier.verify(channel, c.data(), static_cast<uint32_t>(c.size()), &payload_size);
    if (size != nullptr) *size = payload_size;
    return r;
  }
  std::vector<std::vector<uint8_t>> copies_;
};

std::string writeFile(const std::string& name, const std::string& content) {
  const std::string path = ::testing::TempDir() + "/" + name + "_" + std::to_string(getpid());
  std::ofstream(path, std::ios::binary) << content;
  return path;
}

}  // namespace

TEST_F(Fixture, GoodMessageIsAcceptedAndNarrowedToItsPayload) {
  const auto p = payload(100);
  const auto m = signedMessage("TRUTH", p);
  // payload + magic + "glint-sim" + length + counter + HMAC
  EXPECT_EQ(m.size(), p.size() + 4 + 9 + 1 + 8 + 32);
  EXPECT_TRUE(std::equal(p.begin(), p.end(), m.begin()));
  uint32_t size = 0;
  EXPECT_EQ(verify("TRUTH", m, &size), Result::kAccepted);
  EXPECT_EQ(size, 100u);
  EXPECT_EQ(verifier.counts().accepted, 1);
  EXPECT_EQ(verifier.counts().rejected(), 0);
  EXPECT_EQ(signer.nextCounter(), 1001u);
}

TEST_F(Fixture, AnyFlippedByteIsABadSignature) {
  const auto m = signedMessage("TRUTH", payload(60));
  int bad = 0, other = 0;
  for (std::size_t k = 0; k < m.size(); ++k) {
    auto altered = m;
    altered[k] ^= 0x01;
    const Result r = verify("TRUTH", altered);
    bad += r == Result::kBadSignature ? 1 : 0;
    other += r == Result::kBadSignature ? 0 : 1;
    EXPECT_NE(r, Result::kAccepted) << "byte " << k;
  }
  // A flipped tag length or magic no longer parses as a trailer (unsigned/truncated): refused too.
  EXPECT_GE(bad, static_cast<int>(m.size()) - 5);
  EXPECT_EQ(verifier.counts().accepted, 0);
  EXPECT_EQ(verifier.counts().rejected(), static_cast<int64_t>(m.size()));
  EXPECT_EQ(bad + other, static_cast<int>(m.size()));
}

TEST_F(Fixture, WrongKeyAndAnotherChannelAreBadSignatures) {
  MessageSigner stranger(randomKey(2), "glint-sim", 5000);
  auto m = payload(40);
  stranger.sign("CMD_VEL_1", &m);
  EXPECT_EQ(verify("CMD_VEL_1", m), Result::kBadSignature);
  // A genuine message moved to another channel.
  EXPECT_EQ(verify("CMD_VEL_2", signedMessage("CMD_VEL_1", payload(40))), Result::kBadSignature);
  EXPECT_EQ(verifier.counts().bad_signature, 2);
}

TEST_F(Fixture, TruncatedTrailerIsRefused) {
  const auto m = signedMessage("UWB_RANGE", payload(36));
  for (std::size_t cut = 1; cut < 4 + 9 + 1 + 8 + 32; ++cut) {
    std::vector<uint8_t> t(m.begin(), m.end() - static_cast<std::ptrdiff_t>(cut));
    const Result r = verify("UWB_RANGE", t);
    // While the magic is whole the cut is recognised; once it is cut too the rest is unsigned.
    if (cut <= 9 + 1 + 8 + 32)
      EXPECT_TRUE(r == Result::kTruncated || r == Result::kBadSignature) << "cut " << cut;
    else
      EXPECT_EQ(r, Result::kUnsigned) << "cut " << cut;
  }
  EXPECT_EQ(verifier.counts().accepted, 0);
  EXPECT_GT(verifier.counts().truncated, 40);
}

TEST_F(Fixture, UnsignedMessagesAreRefused) {
  EXPECT_EQ(verify("FORMATION", payload(0)), Result::kUnsigned);
  EXPECT_EQ(verify("FORMATION", payload(3)), Result::kUnsigned);
  EXPECT_EQ(verify("FORMATION", payload(200)), Result::kUnsigned);
  std::vector<uint8_t> zeros(300, 0);
  EXPECT_EQ(verify("FORMATION", zeros), Result::kUnsigned);
  EXPECT_EQ(verifier.counts().unsigned_messages, 4);
}

TEST_F(Fixture, ReplayedMessageIsRefused) {
  const auto m = signedMessage("CMD_VEL_1", payload(50));
  EXPECT_EQ(verify("CMD_VEL_1", m), Result::kAccepted);
  EXPECT_EQ(verify("CMD_VEL_1", m), Result::kReplayed);
  // Later, after newer traffic from the same sender: still refused.
  for (int k = 0; k < 10; ++k) EXPECT_EQ(verify("CMD_VEL_1", signedMessage("CMD_VEL_1", payload(50))), Result::kAccepted);
  EXPECT_EQ(verify("CMD_VEL_1", m), Result::kReplayed);
  // And once it is older than the window.
  for (int k = 0; k < 100; ++k) verify("CMD_VEL_1", signedMessage("CMD_VEL_1", payload(50)));
  EXPECT_EQ(verify("CMD_VEL_1", m), Result::kReplayed);
  EXPECT_EQ(verifier.counts().replayed, 3);
  EXPECT_EQ(verifier.counts().accepted, 111);
}

TEST_F(Fixture, OneMessageToSeveralSubscriptionsOfALogIsOneDelivery) {
  const auto m = signedMessage("AGENT_STATE_2", payload(80));
  // Live (no delivery clock): one subscription per channel, every repeat is a replay.
  EXPECT_EQ(verify("AGENT_STATE_2", m), Result::kAccepted);
  EXPECT_EQ(verify("AGENT_STATE_2", m), Result::kReplayed);
  // A log hands one event to each estimator on it: the same event is one delivery.
  MessageVerifier on_log(key);
  int64_t event = 1;
  on_log.setDeliveryClock([&] { return event; });
  const auto m2 = signedMessage("AGENT_STATE_2", payload(80));
  uint32_t size = 0;
  const auto n = static_cast<uint32_t>(m2.size());
  for (int k = 0; k < 4; ++k) EXPECT_EQ(on_log.verify("AGENT_STATE_2", m2.data(), n, &size), Result::kAccepted);
  // The same bytes again as a later record of the log: a replay.
  ++event;
  EXPECT_EQ(on_log.verify("AGENT_STATE_2", m2.data(), n, &size), Result::kReplayed);
  // Nor does a repeat after another message, in the same event, pass.
  ++event;
  const auto m3 = signedMessage("AGENT_STATE_1", payload(80));
  EXPECT_EQ(on_log.verify("AGENT_STATE_1", m3.data(), static_cast<uint32_t>(m3.size()), &size), Result::kAccepted);
  EXPECT_EQ(on_log.verify("AGENT_STATE_2", m2.data(), n, &size), Result::kReplayed);
  EXPECT_EQ(on_log.counts().accepted, 5);
  EXPECT_EQ(on_log.counts().replayed, 2);
}

TEST_F(Fixture, ReorderWithinTheWindowIsAcceptedOnce) {
  const int w = glint::runtime::kReplayWindow;
  std::vector<std::vector<uint8_t>> sent;
  for (int k = 0; k < w + 6; ++k) sent.push_back(signedMessage("REL_POSE_0", payload(30)));
  // 0..w+5 sent; received: w-1 first, then the others, newest first.
  EXPECT_EQ(verify("REL_POSE_0", sent[w - 1]), Result::kAccepted);
  for (int k = w - 2; k >= 0; --k) EXPECT_EQ(verify("REL_POSE_0", sent[k]), Result::kAccepted) << k;
  for (int k = w - 2; k >= 0; --k) EXPECT_EQ(verify("REL_POSE_0", sent[k]), Result::kReplayed) << k;
  EXPECT_EQ(verify("REL_POSE_0", sent[w + 5]), Result::kAccepted);
  // Now w+5 is the highest: 6..w+4 are in the window, 0..5 are not.
  EXPECT_EQ(verify("REL_POSE_0", sent[w + 2]), Result::kAccepted);
  EXPECT_EQ(verify("REL_POSE_0", sent[5]), Result::kReplayed);
  EXPECT_EQ(verifier.counts().accepted, w + 2);
}

// One sender's channels on different buses reach a receiver of several interleaved by its
// sockets' scheduling: each channel's own order is what counts, however far the others ran
// ahead; a replay is still refused on its channel, and a capture far older than the sender's
// newest is refused on a channel not heard before.
TEST_F(Fixture, ChannelsOfOneSenderKeepTheirOwnOrder) {
  std::vector<std::vector<uint8_t>> odom, truth;
  for (int k = 0; k < 3000; ++k) {
    odom.push_back(signedMessage("ODOM_1", payload(40)));
    truth.push_back(signedMessage("TRUTH", payload(60)));
  }
  for (const auto& m : truth) EXPECT_EQ(verify("TRUTH", m), Result::kAccepted);  // 6000 counters ahead
  for (const auto& m : odom) EXPECT_EQ(verify("ODOM_1", m), Result::kAccepted);
  EXPECT_EQ(verify("ODOM_1", odom[2999]), Result::kReplayed);
  EXPECT_EQ(verify("TRUTH", truth[10]), Result::kReplayed);
  EXPECT_EQ(verifier.counts().accepted, 6000);
  // The horizon: a first message on a new channel more than kStaleHorizon below the newest.
  const auto old_formation = signedMessage("FORMATION", payload(28));
  MessageSigner later(key, "glint-sim", signer.nextCounter() + glint::runtime::kStaleHorizon + 1);
  std::vector<uint8_t> status = payload(8);
  later.sign("STATUS_SIM_ALL", &status);
  EXPECT_EQ(verify("STATUS_SIM_ALL", status), Result::kAccepted);
  EXPECT_EQ(verify("FORMATION", old_formation), Result::kReplayed);
  std::vector<uint8_t> formation = payload(28);
  later.sign("FORMATION", &formation);
  EXPECT_EQ(verify("FORMATION", formation), Result::kAccepted);
}

TEST_F(Fixture, RestartedSenderGoesOnAboveItsLastCounter) {
  // Live processes start the counter at the wall clock's microseconds: a restart one second
  // later starts a million above, whatever the first run sent (less than a message per µs).
  MessageSigner first(key, "glint-controller/1", 1'700'000'000'000'000ull);
  std::vector<uint8_t> last;
  for (int k = 0; k < 5000; ++k) {
    last = payload(20);
    first.sign("CMD_VEL_1", &last);
    EXPECT_EQ(verify("CMD_VEL_1", last), Result::kAccepted);
  }
  MessageSigner restarted(key, "glint-controller/1", 1'700'000'001'000'000ull);
  auto m = payload(20);
  restarted.sign("CMD_VEL_1", &m);
  EXPECT_EQ(verify("CMD_VEL_1", m), Result::kAccepted);
  EXPECT_EQ(verify("CMD_VEL_1", last), Result::kReplayed);  // the first run's traffic is old now
  // Senders are independent: another one's counters do not matter.
  MessageSigner other(key, "glint-controller/2", 5);
  auto o = payload(20);
  other.sign("CMD_VEL_2", &o);
  EXPECT_EQ(verify("CMD_VEL_2", o), Result::kAccepted);
}

TEST(SwarmKeyFile, HexAndRawKeysLoadShortAndWeakOnesAreRefused) {
  const std::string hex = "3f9a0c21d87e4b5566a1f0e2c93b7d48a5e6017c2b9d4f8e31a0c6b7d5e29f14\n";
  const SwarmKey k = SwarmKey::fromFile(writeFile("key_hex", hex));
  ASSERT_EQ(k.bytes.size(), 32u);
  EXPECT_EQ(k.bytes[0], 0x3f);
  EXPECT_EQ(k.bytes[31], 0x14);
  std::string raw(48, '\0');
  std::mt19937 rng(3);
  for (auto& c : raw) c = static_cast<char>(rng());
  EXPECT_EQ(SwarmKey::fromFile(writeFile("key_raw", raw)).bytes.size(), 48u);

  auto refusal = [](const std::string& path) {
    try {
      SwarmKey::fromFile(path);
    } catch (const SwarmKeyError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(refusal(writeFile("key_short", "3f9a0c21d87e4b5566a1f0e2c93b7d48")).find("holds 16 bytes"), std::string::npos);
  EXPECT_NE(refusal(writeFile("key_same", std::string(64, 'a'))).find("weak"), std::string::npos);
  EXPECT_NE(refusal(writeFile("key_phrase", "correct horse battery staple correct horse")).find("weak"), std::string::npos);
  EXPECT_NE(refusal(writeFile("key_odd", hex.substr(0, 63))).find("odd number"), std::string::npos);
  EXPECT_NE(refusal(writeFile("key_big", std::string(10000, 'x'))).find("not a key file"), std::string::npos);
  EXPECT_NE(refusal("/nonexistent/swarm.key").find("cannot read"), std::string::npos);
}

// A process with the key hears only signed messages: what a keyless publisher sends on
// CMD_VEL_1, UWB_RANGE and FORMATION is refused and counted; the signed ones are delivered.
TEST(SignedLcmBus, KeylessPublisherIsRefusedSignedOneDelivered) {
  const SwarmKey key = randomKey(4);
  LcmBus receiver("memq://");
  const auto signing = installSigning(receiver, key, "receiver", 1);
  int cmds = 0, ranges = 0, formations = 0;
  double last_range = 0;
  receiver.subscribe<glint::velocity_cmd_t>("CMD_VEL_[0-9]+", [&](const glint::velocity_cmd_t&, const std::string&) { ++cmds; }, 100);
  receiver.subscribe<glint::uwb_range_t>("UWB_RANGE", [&](const glint::uwb_range_t& r, const std::string&) {
    ++ranges;
    last_range = r.range_m;
  }, 100);
  receiver.subscribe<glint::formation_t>("FORMATION", [&](const glint::formation_t&, const std::string&) { ++formations; }, 100);

  glint::velocity_cmd_t cmd{};
  cmd.target_id = 1;
  cmd.vel_mps[0] = 3.0;
  glint::uwb_range_t range{};
  range.initiator_id = 0;
  range.responder_id = 1;
  glint::formation_t formation{};
  formation.num_agents = 1;
  formation.agent_id = {1};
  formation.offset_m = {{25.0, 0.0, 0.0}};

  // memq:// is one bus per LCM instance: the keyless "attacker" publishes on the receiver's bus
  // without its filters, as raw bytes.
  auto rawPublish = [&](const std::string& channel, const auto& msg) {
    std::vector<uint8_t> bytes(static_cast<std::size_t>(msg.getEncodedSize()));
    msg.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
    // Without the outbound filter: what a process without the key would put on the wire.
    glint::runtime::Bus::OutboundFilter none;
    receiver.setOutboundFilter(none);
    receiver.publishBytes(channel, bytes.data(), static_cast<uint32_t>(bytes.size()));
  };
  for (int k = 0; k < 10; ++k) {
    range.range_m = 99.0;
    rawPublish("CMD_VEL_1", cmd);
    rawPublish("UWB_RANGE", range);
    rawPublish("FORMATION", formation);
  }
  // The genuine ones, signed by a swarm member.
  MessageSigner member(key, "glint-sim", 42);
  receiver.setOutboundFilter([&](const std::string& channel, std::vector<uint8_t>* bytes) { member.sign(channel, bytes); });
  range.range_m = 4.5;
  for (int k = 0; k < 5; ++k) {
    receiver.publish("CMD_VEL_1", cmd);
    receiver.publish("UWB_RANGE", range);
    receiver.publish("FORMATION", formation);
  }
  for (int k = 0; k < 100 && receiver.spinOnce(10) > 0; ++k) {
  }
  EXPECT_EQ(cmds, 5);
  EXPECT_EQ(ranges, 5);
  EXPECT_EQ(formations, 5);
  EXPECT_DOUBLE_EQ(last_range, 4.5);
  EXPECT_EQ(receiver.counters().rejected, 30);
  EXPECT_EQ(receiver.counters().received, 15);
  EXPECT_EQ(receiver.counters().decode_errors, 0);
  EXPECT_EQ(signing.verifier->counts().unsigned_messages, 30);
  EXPECT_EQ(signing.verifier->counts().accepted, 15);
}

// A signed message still decodes with LCM's generated code, trailer and all (what lcm-spy and
// lcm-logger's readers do), and a keyless log reader with trailer stripping gets the payload.
TEST(SignedLcmBus, GeneratedDecodeIgnoresTheTrailer) {
  MessageSigner signer(randomKey(5), "glint-estimator/3", 1);
  glint::status_t s{};
  s.utime = 123456;
  s.process = "glint-estimator";
  s.detail = "fine";
  std::vector<uint8_t> bytes(static_cast<std::size_t>(s.getEncodedSize()));
  s.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  const std::size_t encoded = bytes.size();
  signer.sign("STATUS_ESTIMATOR_3", &bytes);
  glint::status_t back;
  ASSERT_EQ(back.decode(bytes.data(), 0, static_cast<int>(bytes.size())), static_cast<int>(encoded));
  EXPECT_EQ(back.utime, 123456);
  EXPECT_EQ(back.detail, "fine");
  glint::runtime::SignatureTrailer t;
  ASSERT_EQ(glint::runtime::parseTrailer(bytes.data(), static_cast<uint32_t>(bytes.size()), &t),
            glint::runtime::TrailerParse::kOk);
  EXPECT_EQ(t.payload_size, encoded);
  EXPECT_EQ(t.sender, "glint-estimator/3");
  EXPECT_EQ(t.counter, 1u);
}

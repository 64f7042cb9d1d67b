// What signing costs per message, with a swarm key (HMAC-SHA256) and with identities (Ed25519):
// signing (the publisher) and verifying (each receiver) a typical AGENT_STATE (4 ranges, 10 Hz
// per aircraft) and REL_POSE (4 neighbours), and one status heartbeat, through the same code the
// bus runs; and what refusing costs before the signature (a channel the identity may not
// publish, a suspect over the budget).
#include <benchmark/benchmark.h>

#include <glint/agent_state_t.hpp>
#include <glint/relative_poses_t.hpp>
#include <glint/status_t.hpp>

#include <unistd.h>

#include <cstdio>
#include <random>

#include "runtime/identity.hpp"
#include "sanity/carried_range.hpp"
#include "runtime/signing.hpp"

namespace {

using glint::runtime::MessageSigner;
using glint::runtime::MessageVerifier;
using glint::runtime::SwarmKey;
SwarmKey key() {
  std::mt19937 rng(11);
  std::vector<uint8_t> bytes(32);
  for (auto& b : bytes) b = static_cast<uint8_t>(rng());
  return SwarmKey::fromBytes(bytes);
}

using glint::runtime::IdentityKey;
using glint::runtime::Permissions;

// One identity's key and the permissions that know it (glint-estimator/0 publishes REL_POSE_0,
// STATUS_ESTIMATOR_0; for the benchmark also AGENT_STATE_2).
struct Identity {
  IdentityKey key = IdentityKey::generate();
  std::shared_ptr<const Permissions> permissions;
  Identity() {
    auto ids = glint::runtime::swarmIdentities(5);
    for (auto& id : ids) id.public_key = IdentityKey::generate().publicKey();
    for (auto& id : ids)
      if (id.name == "glint-estimator/0") id.public_key = key.publicKey(), id.publish.push_back("AGENT_STATE_2");
    permissions = std::make_shared<const Permissions>(std::move(ids));
  }
  IdentityKey copy() const {
    const std::string path = "/tmp/glint_bench_identity_" + std::to_string(::getpid());
    std::remove(path.c_str());
    key.writeFile(path);
    auto k = IdentityKey::fromFile(path);
    std::remove(path.c_str());
    return k;
  }
};

MessageSigner signerFor(int scheme, const Identity& id, uint64_t counter) {
  return scheme == 0 ? MessageSigner(key(), "glint-estimator/0", counter) : MessageSigner(id.copy(), "glint-estimator/0", counter);
}
MessageVerifier verifierFor(int scheme, const Identity& id) {
  return scheme == 0 ? MessageVerifier(key()) : MessageVerifier(id.permissions);
}

template <class Msg>
std::vector<uint8_t> encode(const Msg& msg) {
  std::vector<uint8_t> bytes(static_cast<std::size_t>(msg.getEncodedSize()));
  msg.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  return bytes;
}

std::vector<uint8_t> agentState() {
  glint::agent_state_t s{};
  s.utime = 12'000'000;
  s.sender_id = 2;
  s.vel_mps[0] = 0.3;
  s.height_m = 1.5;
  s.num_ranges = 4;
  for (int k = 0; k < 4; ++k) {
    glint::uwb_range_t r{};
    r.utime = s.utime - k * 20'000;
    r.initiator_id = 2;
    r.responder_id = k == 2 ? 4 : k;
    r.range_m = 3.0 + k;
    s.ranges.push_back(*glint::sanity::carry(r, s.utime));
  }
  return encode(s);
}

std::vector<uint8_t> relPoses() {
  glint::relative_poses_t p{};
  p.utime = 12'000'000;
  p.sender_id = 0;
  p.num_poses = 4;
  for (int k = 1; k <= 4; ++k) {
    glint::relative_pose_t r{};
    r.utime = p.utime;
    r.target_id = k;
    r.valid = true;
    r.position_m[0] = k;
    r.covariance[0] = 0.01;
    p.poses.push_back(r);
  }
  return encode(p);
}

std::vector<uint8_t> status() {
  glint::status_t s{};
  s.process = "glint-estimator";
  s.detail = "aml, 4 neighbours";
  return encode(s);
}

std::vector<uint8_t> message(int which) { return which == 0 ? agentState() : which == 1 ? relPoses() : status(); }
const char* channelOf(int which) { return which == 0 ? "AGENT_STATE_2" : which == 1 ? "REL_POSE_0" : "STATUS_ESTIMATOR_0"; }

void BM_Sign(benchmark::State& state) {
  const auto payload = message(static_cast<int>(state.range(0)));
  const std::string channel = channelOf(static_cast<int>(state.range(0)));
  const Identity id;
  MessageSigner signer = signerFor(static_cast<int>(state.range(1)), id, 1'700'000'000'000'000ull);
  std::vector<uint8_t> bytes;
  bytes.reserve(payload.size() + 128);
  for (auto _ : state) {
    bytes.assign(payload.begin(), payload.end());
    signer.sign(channel, &bytes);
    benchmark::DoNotOptimize(bytes.data());
  }
  state.counters["payload_B"] = static_cast<double>(payload.size());
  state.counters["signed_B"] = static_cast<double>(bytes.size());
}

void BM_Verify(benchmark::State& state) {
  const auto payload = message(static_cast<int>(state.range(0)));
  const std::string channel = channelOf(static_cast<int>(state.range(0)));
  const Identity id;
  MessageSigner signer = signerFor(static_cast<int>(state.range(1)), id, 1);
  MessageVerifier verifier = verifierFor(static_cast<int>(state.range(1)), id);
  // A ring of fresh signed messages, verified in order (each accepted once; new ones signed
  // outside the timing when the ring wraps).
  constexpr int kRing = 4096;
  std::vector<std::vector<uint8_t>> ring(kRing);
  auto refill = [&] {
    for (auto& m : ring) {
      m = payload;
      signer.sign(channel, &m);
    }
  };
  refill();
  int next = 0;
  uint32_t size = 0;
  for (auto _ : state) {
    if (next == kRing) {
      state.PauseTiming();
      refill();
      next = 0;
      state.ResumeTiming();
    }
    const auto& m = ring[next++];
    if (verifier.verify(channel, m.data(), static_cast<uint32_t>(m.size()), &size) != MessageVerifier::Result::kAccepted)
      state.SkipWithError("a fresh signed message was refused");
  }
}

// Identities: what a refusal costs before any signature. 0: a compromised controller's real key
// on another aircraft's CMD_VEL (not permitted); 1: a forger's message from a suspect sender once
// the budget is spent (over budget).
void BM_RefuseBeforeSignature(benchmark::State& state) {
  const Identity id;
  MessageVerifier verifier(id.permissions);
  int64_t now_us = 0;
  verifier.setBudgetClock([&] { return now_us; });
  const auto payload = relPoses();
  std::vector<uint8_t> m = payload;
  std::string channel = "CMD_VEL_1";
  if (state.range(0) == 0) {
    MessageSigner controller(IdentityKey::generate(), "glint-controller/3", 1);
    controller.sign(channel, &m);
  } else {
    channel = "REL_POSE_0";
    MessageSigner forger(IdentityKey::generate(), "glint-estimator/0", 1);
    forger.sign(channel, &m);
    uint32_t size = 0;
    // Make the sender a suspect and spend the budget (the clock stands still: no refill).
    for (int k = 0; k < 100; ++k) verifier.verify(channel, m.data(), static_cast<uint32_t>(m.size()), &size);
  }
  const auto expected = state.range(0) == 0 ? MessageVerifier::Result::kNotPermitted : MessageVerifier::Result::kOverBudget;
  uint32_t size = 0;
  for (auto _ : state)
    if (verifier.verify(channel, m.data(), static_cast<uint32_t>(m.size()), &size) != expected)
      state.SkipWithError("not refused before the signature");
}

}  // namespace

// {message, scheme}: message 0 AGENT_STATE (4 ranges), 1 REL_POSE (4 neighbours), 2 STATUS
// heartbeat; scheme 0 a swarm key (HMAC-SHA256), 1 identities (Ed25519).
BENCHMARK(BM_Sign)->ArgsProduct({{0, 1, 2}, {0, 1}})->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Verify)->ArgsProduct({{0, 1, 2}, {0, 1}})->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RefuseBeforeSignature)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();

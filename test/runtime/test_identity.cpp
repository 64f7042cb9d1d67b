// Identities: Ed25519 keys and key files, the permissions file as hostile input, the GLE1
// trailer, the verifier's order of checks (unknown identity, channel not permitted, replay, budget,
// signature), a compromised identity's reach, the budget under a forged flood, and a bus with
// identities over memq:// and on a log.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <glint/velocity_cmd_t.hpp>

#include <filesystem>
#include <fstream>
#include <cstring>
#include <random>

#include "runtime/bus.hpp"
#include "runtime/identity.hpp"
#include "runtime/log_bus.hpp"
#include "runtime/log_file.hpp"
#include "runtime/signing.hpp"

namespace fs = std::filesystem;
using glint::runtime::IdentityError;
using glint::runtime::IdentityKey;
using glint::runtime::MessageSigner;
using glint::runtime::MessageVerifier;
using glint::runtime::Permissions;
using glint::runtime::VerifyBudget;
using Result = glint::runtime::MessageVerifier::Result;

namespace {

std::string tempPath(const std::string& name) {
  return ::testing::TempDir() + "/glint_identity_" + std::to_string(getpid()) + "_" + name;
}

// A small swarm: its keys (by name) and permissions.
struct Swarm {
  std::map<std::string, IdentityKey> keys;
  std::shared_ptr<const Permissions> permissions;
  explicit Swarm(int aircraft) {
    auto ids = glint::runtime::swarmIdentities(aircraft);
    for (auto& id : ids) {
      auto key = IdentityKey::generate();
      id.public_key = key.publicKey();
      keys.emplace(id.name, std::move(key));
    }
    permissions = std::make_shared<const Permissions>(std::move(ids));
  }
  // A signer with name's key claiming to be claimed (the same unless it lies).
  MessageSigner signer(const std::string& name, uint64_t counter = 1, std::string claimed = "") {
    const IdentityKey& key = keys.at(name);
    // Keys move into signers: make an equal copy through a file round trip.
    const std::string path = tempPath("copy_" + std::to_string(copies++));
    fs::remove(path);
    key.writeFile(path);
    return MessageSigner(IdentityKey::fromFile(path), claimed.empty() ? name : claimed, counter);
  }
  int copies = 0;
};

std::vector<uint8_t> payload(std::size_t n, uint8_t first = 7) {
  std::vector<uint8_t> p(n);
  for (std::size_t k = 0; k < n; ++k) p[k] = static_cast<uint8_t>(first + k * 13);
  return p;
}

std::vector<uint8_t> signedBy(MessageSigner& signer, const std::string& channel, std::vector<uint8_t> p) {
  signer.sign(channel, &p);
  return p;
}

Result verify(MessageVerifier& v, const std::string& channel, const std::vector<uint8_t>& m, uint32_t* size = nullptr) {
  uint32_t payload_size = 0;
  const Result r = v.verify(channel, m.data(), static_cast<uint32_t>(m.size()), &payload_size);
  if (size != nullptr) *size = payload_size;
  return r;
}

}  // namespace

TEST(IdentityKey, SignsAndAnotherKeyCannotPass) {
  Swarm swarm(2);
  MessageVerifier verifier(swarm.permissions);
  auto controller = swarm.signer("glint-controller/1");
  const auto m = signedBy(controller, "CMD_VEL_1", payload(40));
  // The trailer: GLE1, the tag, its length, the counter, 64 signature bytes.
  ASSERT_EQ(m.size(), 40u + 4 + 18 + 1 + 8 + 64);
  EXPECT_EQ(std::string(m.begin() + 40, m.begin() + 44), "GLE1");
  uint32_t size = 0;
  EXPECT_EQ(verify(verifier, "CMD_VEL_1", m, &size), Result::kAccepted);
  EXPECT_EQ(size, 40u);
  EXPECT_EQ(verifier.counts().verifications, 1);

  // Every single flipped bit (payload, tag, counter, signature) is refused.
  int refused = 0, flips = 0;
  for (std::size_t byte = 0; byte < m.size(); byte += 3) {
    auto bad = m;
    bad[byte] ^= 0x10;
    MessageVerifier fresh(swarm.permissions);
    ++flips;
    refused += verify(fresh, "CMD_VEL_1", bad) != Result::kAccepted ? 1 : 0;
  }
  EXPECT_EQ(refused, flips);
  // Moved to another channel the identity may publish: the signature covers the channel.
  auto status = swarm.signer("glint-controller/1", 5);
  MessageVerifier v2(swarm.permissions);
  EXPECT_EQ(verify(v2, "STATUS_CONTROLLER_1", m), Result::kBadSignature);
  // Controller 0's key claiming to be controller 1: the signature is not controller 1's.
  auto liar = swarm.signer("glint-controller/0", 100, "glint-controller/1");
  EXPECT_EQ(verify(verifier, "CMD_VEL_1", signedBy(liar, "CMD_VEL_1", payload(40))), Result::kBadSignature);
}

TEST(IdentityKey, FilesAreWrittenOnceWithMode0600AndRefusedWhenOthersCanRead) {
  const std::string path = tempPath("key");
  fs::remove(path);
  const auto key = IdentityKey::generate();
  key.writeFile(path);
  struct stat st {};
  ASSERT_EQ(::stat(path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  EXPECT_EQ(IdentityKey::fromFile(path).publicKey(), key.publicKey());
  EXPECT_THROW(key.writeFile(path), IdentityError);  // never overwritten
  ::chmod(path.c_str(), 0644);
  try {
    (void)IdentityKey::fromFile(path);
    FAIL() << "a world-readable key was taken";
  } catch (const IdentityError& e) {
    EXPECT_NE(std::string(e.what()).find("chmod 600"), std::string::npos) << e.what();
  }
  // Not a key: text, an RSA-less garbage PEM, too long.
  const std::string junk = tempPath("junk");
  for (const std::string& text : {std::string("hello"), std::string("-----BEGIN PRIVATE KEY-----\nAAAA\n-----END PRIVATE KEY-----\n"),
                                  std::string(5000, 'a')}) {
    fs::remove(junk);
    std::ofstream(junk) << text;
    ::chmod(junk.c_str(), 0600);
    EXPECT_THROW((void)IdentityKey::fromFile(junk), IdentityError);
  }
  EXPECT_THROW((void)IdentityKey::fromFile(tempPath("absent")), IdentityError);
}

TEST(Permissions, RoundTripAndHostileFiles) {
  Swarm swarm(3);
  const Permissions back = Permissions::fromText(swarm.permissions->toYaml());
  ASSERT_EQ(back.size(), swarm.permissions->size());
  for (std::size_t k = 0; k < back.size(); ++k) {
    EXPECT_EQ(back.identity(k).name, swarm.permissions->identity(k).name);
    EXPECT_EQ(back.identity(k).public_key, swarm.permissions->identity(k).public_key);
    EXPECT_EQ(back.identity(k).publish, swarm.permissions->identity(k).publish);
  }
  const std::string key(64, 'a');
  auto one = [&](const std::string& entry) {
    return "format: glint-permissions-1\nidentities:\n" + entry;
  };
  const std::vector<std::pair<std::string, std::string>> bad{
      {"", "not a glint permissions file"},
      {"format: glint-permissions-1\n", "identities"},
      {"{{{", "not YAML"},
      {one("  - name: a\n    publish: [X]\n"), "needs name, public_key and publish"},
      {one("  - name: a\n    public_key: abc\n    publish: [X]\n"), "64 hex digits"},
      {one("  - name: a\n    public_key: " + std::string(64, 'z') + "\n    publish: [X]\n"), "not hex"},
      {one("  - name: a\n    public_key: " + key + "\n    publish: X\n"), "not a list"},
      {one("  - name: a\n    public_key: " + key + "\n    publish: [\"(\"]\n"), "not a regex"},
      {one("  - name: a\n    public_key: " + key + "\n    publish: [X]\n  - name: a\n    public_key: " + key +
           "\n    publish: [X]\n"),
       "listed twice"},
      {one("  - name: \"\"\n    public_key: " + key + "\n    publish: [X]\n"), "1 to 255 bytes"},
  };
  for (const auto& [text, why] : bad) {
    try {
      (void)Permissions::fromText(text, "p.yaml");
      ADD_FAILURE() << "taken: " << text;
    } catch (const IdentityError& e) {
      EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what() << " (wanted: " << why << ")";
    }
  }
  // Too many identities is refused before any of them is built.
  std::string many = "format: glint-permissions-1\nidentities:\n";
  for (std::size_t k = 0; k <= glint::runtime::kMaxIdentities; ++k) many += "  - {}\n";
  EXPECT_THROW((void)Permissions::fromText(many), IdentityError);
}

TEST(Permissions, EachProcessMayPublishOnlyItsOwnChannels) {
  Swarm swarm(3);
  const auto& p = *swarm.permissions;
  auto may = [&](const std::string& who, const std::string& channel) {
    const int k = p.find(who);
    EXPECT_GE(k, 0) << who;
    return k >= 0 && p.mayPublish(static_cast<std::size_t>(k), channel);
  };
  EXPECT_TRUE(may("glint-controller/1", "CMD_VEL_1"));
  EXPECT_FALSE(may("glint-controller/2", "CMD_VEL_1"));
  EXPECT_FALSE(may("glint-controller/1", "CMD_VEL_10"));  // anchored
  EXPECT_FALSE(may("glint-controller/1", "ODOM_1"));
  EXPECT_TRUE(may("glint-sim", "ODOM_2"));
  EXPECT_TRUE(may("glint-mavlink/2", "ODOM_2"));
  EXPECT_FALSE(may("glint-mavlink/0", "ODOM_2"));
  EXPECT_TRUE(may("glint-estimator/0", "REL_POSE_0"));
  EXPECT_FALSE(may("glint-estimator/0", "FORMATION"));
  EXPECT_TRUE(may("glint-uwb/2", "UWB_RANGE"));
  EXPECT_EQ(p.find("glint-controller/3"), -1);
  // Many made-up channels: each is refused, the cache stays bounded (no growth to test here but
  // the answers stay right past it).
  const int k = p.find("glint-agent/0");
  for (int c = 0; c < 3000; ++c) EXPECT_FALSE(p.mayPublish(static_cast<std::size_t>(k), "X_" + std::to_string(c)));
  EXPECT_TRUE(p.mayPublish(static_cast<std::size_t>(k), "AGENT_STATE_0"));
}

TEST(IdentityVerifier, CheapChecksComeBeforeTheSignature) {
  Swarm swarm(3);
  MessageVerifier verifier(swarm.permissions);
  // A compromised aircraft 2: its controller's real key on aircraft 1's commands, its bridge's on
  // aircraft 0's odometry. Refused for the channel, no signature computed.
  auto controller2 = swarm.signer("glint-controller/2");
  auto bridge2 = swarm.signer("glint-mavlink/2");
  for (int k = 0; k < 100; ++k) {
    EXPECT_EQ(verify(verifier, "CMD_VEL_1", signedBy(controller2, "CMD_VEL_1", payload(40))), Result::kNotPermitted);
    EXPECT_EQ(verify(verifier, "ODOM_0", signedBy(bridge2, "ODOM_0", payload(90))), Result::kNotPermitted);
  }
  // An unknown name, whatever it signs.
  Swarm other(3);
  auto stranger = other.signer("glint-controller/1", 1, "glint-controller/7");
  EXPECT_EQ(verify(verifier, "CMD_VEL_1", signedBy(stranger, "CMD_VEL_1", payload(40))), Result::kUnknownSender);
  EXPECT_EQ(verifier.counts().verifications, 0);
  EXPECT_EQ(verifier.counts().not_permitted, 200);
  EXPECT_EQ(verifier.counts().unknown_sender, 1);
  // Its own channels still work: a compromised aircraft can lie only about itself.
  EXPECT_EQ(verify(verifier, "CMD_VEL_2", signedBy(controller2, "CMD_VEL_2", payload(40))), Result::kAccepted);
  // Replays are refused before the signature too.
  const auto m = signedBy(controller2, "CMD_VEL_2", payload(40));
  EXPECT_EQ(verify(verifier, "CMD_VEL_2", m), Result::kAccepted);
  const int64_t verified = verifier.counts().verifications;
  EXPECT_EQ(verify(verifier, "CMD_VEL_2", m), Result::kReplayed);
  EXPECT_EQ(verifier.counts().verifications, verified);
  // A swarm key's trailer where identities are required.
  std::mt19937 rng(3);
  std::vector<uint8_t> secret(32);
  for (auto& b : secret) b = static_cast<uint8_t>(rng());
  MessageSigner shared(glint::runtime::SwarmKey::fromBytes(secret), "glint-controller/2", 1);
  EXPECT_EQ(verify(verifier, "CMD_VEL_2", signedBy(shared, "CMD_VEL_2", payload(40))), Result::kWrongScheme);
  // And an identity's trailer to a swarm-key verifier.
  MessageVerifier keyed(glint::runtime::SwarmKey::fromBytes(secret));
  EXPECT_EQ(verify(keyed, "CMD_VEL_2", signedBy(controller2, "CMD_VEL_2", payload(40))), Result::kWrongScheme);
}

TEST(IdentityVerifier, AForgedFloodCostsAtMostTheBudgetAndHonestSendersPassUntouched) {
  Swarm swarm(3);
  VerifyBudget budget;  // suspects: 200 verifications per second together, burst 50, for 2 s
  MessageVerifier verifier(swarm.permissions, budget);
  int64_t now_us = 0;
  verifier.setBudgetClock([&] { return now_us; });
  auto sim = swarm.signer("glint-sim");
  auto controller1 = swarm.signer("glint-controller/1", 1'000'000);
  // The forger: controller 1's name, its channel, counters ahead of the real one, a made-up key.
  Swarm forger_keys(3);
  auto forger = forger_keys.signer("glint-controller/1", 2'000'000);
  // (A failed signature does not move the window, so a few forged messages sent over and over
  // cost the verifier what fresh ones would; signing 100 000 would only slow the test.)
  std::vector<std::vector<uint8_t>> pool;
  for (int k = 0; k < 16; ++k) pool.push_back(signedBy(forger, "CMD_VEL_1", payload(40)));
  int64_t honest_sim = 0, honest_sim_ok = 0, honest_c1 = 0, honest_c1_ok = 0, forged = 0, forged_ok = 0;
  // 10 s: the forger at 10 000/s, the simulator at 1000/s, controller 1 at 20/s (1 ms steps).
  for (int step = 0; step < 10'000; ++step) {
    now_us = int64_t{step} * 1000;
    for (int k = 0; k < 10; ++k, ++forged)
      forged_ok += verify(verifier, "CMD_VEL_1", pool[static_cast<std::size_t>(forged) % pool.size()]) == Result::kAccepted;
    ++honest_sim;
    honest_sim_ok += verify(verifier, "ODOM_1", signedBy(sim, "ODOM_1", payload(90))) == Result::kAccepted;
    if (step % 50 == 0) {
      ++honest_c1;
      honest_c1_ok += verify(verifier, "CMD_VEL_1", signedBy(controller1, "CMD_VEL_1", payload(40))) == Result::kAccepted;
    }
  }
  const auto& c = verifier.counts();
  std::printf("forged %lld (accepted %lld): verified %lld signatures in all, %lld bad, %lld over budget; "
              "simulator %lld/%lld, controller 1 %lld/%lld accepted\n",
              static_cast<long long>(forged), static_cast<long long>(forged_ok), static_cast<long long>(c.verifications),
              static_cast<long long>(c.bad_signature), static_cast<long long>(c.over_budget),
              static_cast<long long>(honest_sim_ok), static_cast<long long>(honest_sim),
              static_cast<long long>(honest_c1_ok), static_cast<long long>(honest_c1));
  EXPECT_EQ(forged_ok, 0);
  // The honest sender beside the flood loses nothing and waits on no budget.
  EXPECT_EQ(honest_sim_ok, honest_sim);
  // Verifications: every honest message, and of the 100 000 forged at most the budget: 50 + 200/s.
  EXPECT_LE(c.verifications - honest_sim - honest_c1, 50 + 200 * 10 + 1);
  EXPECT_EQ(c.bad_signature + c.over_budget, forged + (honest_c1 - honest_c1_ok));
  // The impersonated sender loses messages while the flood lasts (its share of the budget), counted.
  EXPECT_GT(honest_c1_ok, 0);
  EXPECT_LT(honest_c1_ok, honest_c1);

  // The flood stops: after suspect_s every message of controller 1 is verified again.
  int64_t after = 0;
  for (int step = 0; step < 100; ++step) {
    now_us = 10'000'000 + 2'100'000 + int64_t{step} * 50'000;
    after += verify(verifier, "CMD_VEL_1", signedBy(controller1, "CMD_VEL_1", payload(40))) == Result::kAccepted;
  }
  EXPECT_EQ(after, 100);
}

TEST(IdentityVerifier, OnALogEveryMessageIsVerifiedAndOneRecordForSeveralSubscribersOnce) {
  Swarm swarm(2);
  const std::string log_path = tempPath("log.lcmlog");
  {
    glint::runtime::LogWriter writer(log_path);
    auto controller = swarm.signer("glint-controller/0");
    auto liar = swarm.signer("glint-controller/1");
    glint::velocity_cmd_t cmd{};
    for (int k = 0; k < 50; ++k) {
      cmd.utime = 1'000'000 + k * 100'000;
      cmd.sender_id = 0;
      cmd.target_id = 0;
      std::vector<uint8_t> bytes(static_cast<std::size_t>(cmd.getEncodedSize()));
      cmd.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
      auto forged = bytes;
      controller.sign("CMD_VEL_0", &bytes);
      writer.write(cmd.utime, "CMD_VEL_0", bytes.data(), static_cast<uint32_t>(bytes.size()));
      liar.sign("CMD_VEL_0", &forged);  // aircraft 1's controller commanding aircraft 0
      writer.write(cmd.utime, "CMD_VEL_0", forged.data(), static_cast<uint32_t>(forged.size()));
    }
    writer.flush();
  }
  glint::runtime::LogBus bus(glint::runtime::LogBusOptions{log_path, "", ""});
  auto s = glint::runtime::installSigning(bus, nullptr, swarm.permissions, "glint-eval", 1);
  int first = 0, second = 0;
  bus.subscribe<glint::velocity_cmd_t>("CMD_VEL_0", [&](const glint::velocity_cmd_t&, const std::string&) { ++first; }, 10);
  bus.subscribe<glint::velocity_cmd_t>("CMD_VEL_.*", [&](const glint::velocity_cmd_t&, const std::string&) { ++second; }, 10);
  bus.run();
  EXPECT_EQ(first, 50);
  EXPECT_EQ(second, 50);
  EXPECT_EQ(s.verifier->counts().verifications, 50);  // once per record, not per subscriber
  EXPECT_EQ(s.verifier->counts().not_permitted, 100);  // the forged records, at both subscriptions
}

TEST(IdentityBus, MemqRefusesWhatTheCompromisedIdentityMayNotPublish) {
  Swarm swarm(2);
  const std::string dir = tempPath("keys");
  fs::remove_all(dir);
  fs::create_directories(dir);
  auto write = [&](const std::string& name) {
    const std::string path = dir + "/" + glint::runtime::identityKeyFileName(name);
    swarm.keys.at(name).writeFile(path);
    return path;
  };
  glint::runtime::LcmBus bus("memq://");
  glint::runtime::installSigning(bus, std::make_unique<IdentityKey>(IdentityKey::fromFile(write("glint-sim"))),
                                 swarm.permissions, "glint-sim", 1);
  int heard = 0;
  bus.subscribe<glint::velocity_cmd_t>("CMD_VEL_.*", [&](const glint::velocity_cmd_t&, const std::string&) { ++heard; }, 100);
  glint::velocity_cmd_t cmd{};
  cmd.utime = 1;
  int odometry = 0;
  bus.subscribe<glint::velocity_cmd_t>("ODOM_0", [&](const glint::velocity_cmd_t&, const std::string&) { ++odometry; }, 100);
  bus.publish("CMD_VEL_0", cmd);  // the simulator may not command: refused by its own bus too
  bus.publish("ODOM_0", cmd);     // (any bytes) on a channel it may publish
  for (int k = 0; k < 10; ++k) bus.spinOnce(10);
  EXPECT_EQ(heard, 0);
  EXPECT_EQ(odometry, 1);
  EXPECT_EQ(bus.counters().rejected, 1);
}

// Mutated and random trailers (both schemes, any length): never accepted, never a crash, each
// refusal counted; the budget keeps the verifier's cost bounded through it all.
TEST(IdentityVerifier, FuzzedTrailersAreCountedAndNeverAccepted) {
  Swarm swarm(2);
  MessageVerifier verifier(swarm.permissions);
  auto agent = swarm.signer("glint-agent/1");
  std::vector<std::vector<uint8_t>> seeds;
  for (int k = 0; k < 8; ++k) seeds.push_back(signedBy(agent, "AGENT_STATE_1", payload(20 + 30 * k)));
  std::mt19937_64 rng(42);
  int64_t accepted = 0, tries = 0;
  for (int k = 0; k < 200'000; ++k, ++tries) {
    std::vector<uint8_t> m;
    if (k % 4 == 0) {  // random bytes, sometimes ending in a plausible trailer shape
      m.resize(rng() % 200);
      for (auto& b : m) b = static_cast<uint8_t>(rng());
      if (m.size() > 100 && rng() % 2 == 0) std::memcpy(m.data() + m.size() - 64 - 8 - 1 - 13 - 4, "GLE1", 4);
    } else {
      m = seeds[rng() % seeds.size()];
      const int edits = 1 + static_cast<int>(rng() % 4);
      for (int e = 0; e < edits; ++e) {
        switch (rng() % 3) {
          case 0: m[rng() % m.size()] ^= static_cast<uint8_t>(1 + rng() % 255); break;
          case 1: m.resize(rng() % (m.size() + 1)); break;
          case 2: m.insert(m.begin() + static_cast<long>(rng() % (m.size() + 1)), static_cast<uint8_t>(rng())); break;
        }
        if (m.empty()) m.push_back(0);
      }
    }
    accepted += verify(verifier, "AGENT_STATE_1", m) == Result::kAccepted ? 1 : 0;
  }
  EXPECT_EQ(accepted, 0);
  const auto& c = verifier.counts();
  EXPECT_EQ(c.rejected(), tries);
  std::printf("%lld fuzzed: %lld unsigned, %lld truncated, %lld bad, %lld replayed, %lld unknown, %lld over budget; "
              "%lld signatures verified\n",
              static_cast<long long>(tries), static_cast<long long>(c.unsigned_messages), static_cast<long long>(c.truncated),
              static_cast<long long>(c.bad_signature), static_cast<long long>(c.replayed),
              static_cast<long long>(c.unknown_sender), static_cast<long long>(c.over_budget),
              static_cast<long long>(c.verifications));
}

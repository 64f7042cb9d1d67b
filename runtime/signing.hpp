// Authenticated messages: every process signs what it publishes and refuses what is unsigned,
// badly signed or replayed, on every channel. Two schemes:
//   - a swarm key: one shared secret, HMAC-SHA256 (anyone holding it can sign as anyone);
//   - identities (runtime/identity.hpp): each process its own Ed25519 key, receivers hold the
//     public keys and a permissions file (who may publish which channels).
//
// Wire format: a trailer after the LCM encoding, so LCM's own tools (lcm-spy, lcm-logger,
// lcm-logplayer) and every generated decode keep working, since a decode reads only the bytes
// its type needs:
//
//   [payload][magic "GLS1"][sender tag, 1..255 B][tag length u8][counter u64 BE][HMAC-SHA256 32 B]
//   [payload][magic "GLE1"][sender tag, 1..255 B][tag length u8][counter u64 BE][Ed25519 64 B]
//
// The trailer parses from the end (the tag's length follows the tag). The HMAC or signature
// covers the channel (length-prefixed, so a message cannot be moved to another channel), and
// every byte before it: payload, magic, tag and counter.
//
// Sender tag: the process name and its aircraft id ("glint-estimator/3"; "glint-sim" for a
// swarm-wide process). Counter: strictly increasing per sender. A live process starts it at its
// wall-clock microseconds at start and adds one per message, so a restarted sender goes on above
// where it stopped (as long as it published less than one message per microsecond on average).
// On a log the counter starts at 1 and counts messages, so a replay writes the same bytes every
// time.
//
// Replay protection, per sender and channel (the signature binds the channel, so a message can
// only be replayed on its own): a counter above the channel's highest accepted is accepted; one
// up to kReplayWindow - 1 below it is accepted once (a reorder window, kept as a bitmap); one
// older or already seen is refused, and so is one more than kStaleHorizon below the newest the
// sender was heard with on any channel. Per channel because one sender's channels travel on
// different buses (the simulator's odometry on each aircraft's link, its truth and formation on
// buses of their own): each bus keeps its own order, but a receiver of several hears them
// interleaved by its sockets' scheduling, hundreds of counters apart at forty aircraft. Limit: a
// receiver that has not yet heard a sender accepts its first signed message whatever its
// counter (and a sender's first on a channel, within the horizon), so a message captured earlier
// can be replayed once to a process that starts after it was sent (and before the real sender
// speaks again).
//
// With identities a message's cheap checks come before its signature (an Ed25519 verification
// costs ~70 us, an HMAC ~1 us): the sender must be a known identity, the channel one it may
// publish, the counter not already seen. And a verification budget: a sender whose signature
// failed in the last VerifyBudget::suspect_s is a suspect, and suspects' messages are verified
// only from one shared budget (the rest refused unverified, counted over_budget). Senders with no
// recent failure are verified whatever their rate, so a flood of forged signatures costs at most
// the budget and never delays the honest senders; only the impersonated sender loses messages
// while it lasts. A log (replay, evaluation) has no budget: it verifies everything.
#pragma once

#include <bitset>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace glint::runtime {

class Bus;
class IdentityKey;
class Permissions;

inline constexpr char kSignatureMagic[4] = {'G', 'L', 'S', '1'};
inline constexpr char kIdentitySignatureMagic[4] = {'G', 'L', 'E', '1'};
inline constexpr std::size_t kHmacBytes = 32;
inline constexpr std::size_t kMinSwarmKeyBytes = 32;
inline constexpr std::size_t kMaxSenderTagBytes = 255;
inline constexpr int kReplayWindow = 1024;                  // counters, per sender and channel
inline constexpr uint64_t kStaleHorizon = uint64_t{1} << 20;  // counters behind the sender's newest

class SwarmKeyError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The shared secret. From a file of 32+ random bytes, raw or as hex text (whitespace ignored).
// Throws SwarmKeyError naming the problem: unreadable, too short, too long, or weak (few distinct
// byte values, e.g. a repeated character or a short pass phrase).
struct SwarmKey {
  std::vector<uint8_t> bytes;
  static SwarmKey fromFile(const std::string& path);
  static SwarmKey fromBytes(std::vector<uint8_t> bytes, const std::string& origin = "the key");
};

// HMAC-SHA256 with one key (OpenSSL libcrypto), reused for every message.
class Hmac {
 public:
  explicit Hmac(const SwarmKey& key);
  ~Hmac();
  Hmac(const Hmac&) = delete;
  Hmac& operator=(const Hmac&) = delete;
  // HMAC over [u32 BE channel length][channel][data].
  void compute(const std::string& channel, const uint8_t* data, std::size_t size, uint8_t out[kHmacBytes]);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

enum class SignatureScheme { kSwarmKey, kIdentity };

// A parsed trailer (no verification): where the payload ends, who claims to have sent it.
struct SignatureTrailer {
  SignatureScheme scheme = SignatureScheme::kSwarmKey;
  uint32_t payload_size = 0;
  std::string sender;
  uint64_t counter = 0;
  const uint8_t* auth = nullptr;  // the HMAC (32 B) or the Ed25519 signature (64 B)
  uint32_t signed_size = 0;       // the bytes the HMAC or signature covers (after the channel)
};
enum class TrailerParse { kOk, kNone, kTruncated };
// kNone: no trailer magic where one would be (an unsigned message); kTruncated: the message ends
// with part of a trailer, or a tag length that does not fit.
TrailerParse parseTrailer(const uint8_t* data, uint32_t size, SignatureTrailer* out);

class MessageSigner {
 public:
  MessageSigner(const SwarmKey& key, std::string sender_tag, uint64_t first_counter);
  // Signs with an identity (the key is copied in; sender_tag is the identity's name).
  MessageSigner(IdentityKey key, std::string sender_tag, uint64_t first_counter);
  ~MessageSigner();
  // Appends the trailer to *bytes (the LCM encoding of a message for channel).
  void sign(const std::string& channel, std::vector<uint8_t>* bytes);
  uint64_t nextCounter() const { return counter_; }
  int64_t signedCount() const { return signed_; }
  const std::string& senderTag() const { return tag_; }

 private:
  std::unique_ptr<Hmac> hmac_;
  std::unique_ptr<IdentityKey> identity_;
  std::vector<uint8_t> scratch_;  // [channel length][channel][bytes]: what Ed25519 signs
  std::string tag_;
  uint64_t counter_;
  int64_t signed_ = 0;
};

// The verification budget for identities (see the top of this file).
struct VerifyBudget {
  double suspect_s = 2.0;            // a failed signature makes its sender a suspect this long
  double suspect_rate_per_s = 200;   // verifications of suspects' messages per second, all suspects together
  double suspect_burst = 50;
};

struct VerifierCounts {
  int64_t accepted = 0;
  int64_t unsigned_messages = 0;  // no trailer
  int64_t truncated = 0;          // a partial trailer
  int64_t bad_signature = 0;      // wrong key, altered bytes, another channel
  int64_t replayed = 0;           // counter already seen, or older than the window
  int64_t too_many_senders = 0;
  int64_t unknown_sender = 0;  // identities: a name not in the permissions
  int64_t not_permitted = 0;   // identities: a channel the sender may not publish
  int64_t over_budget = 0;     // identities: a suspect's message refused unverified
  int64_t verifications = 0;   // signatures (or HMACs) computed
  int64_t rejected() const {
    return unsigned_messages + truncated + bad_signature + replayed + too_many_senders + unknown_sender + not_permitted +
           over_budget;
  }
};

class MessageVerifier {
 public:
  enum class Result {
    kAccepted, kUnsigned, kTruncated, kBadSignature, kReplayed, kTooManySenders, kUnknownSender, kNotPermitted,
    kOverBudget, kWrongScheme
  };
  static constexpr std::size_t kMaxSenders = 4096;
  static constexpr std::size_t kMaxChannelsPerSender = 4096;  // beyond: refused as too many senders

  explicit MessageVerifier(const SwarmKey& key);
  // Identities: only GLE1 trailers of known identities on channels they may publish.
  MessageVerifier(std::shared_ptr<const Permissions> permissions, VerifyBudget budget = {});
  ~MessageVerifier();
  // The budget's clock (monotonic us; default steady_clock); a negative function result or no
  // budget (setBudgetEnabled(false), as on a log) verifies everything.
  void setBudgetClock(std::function<int64_t()> clock) { budget_clock_ = std::move(clock); }
  void setBudgetEnabled(bool enabled) { budget_enabled_ = enabled; }
  // For a bus that hands one message to several subscriptions of the same channel (a log with
  // several process objects on it): a number that changes with every message the bus receives
  // (LogBus: the input events read). The last accepted message seen again while it is unchanged
  // is the same delivery, not a replay. Without one (live processes, one subscription per
  // channel) every repeat is a replay.
  void setDeliveryClock(std::function<int64_t()> clock) { delivery_clock_ = std::move(clock); }
  // Checks the message; on kAccepted *payload_size is the LCM encoding's size.
  Result verify(const std::string& channel, const uint8_t* data, uint32_t size, uint32_t* payload_size,
                std::string* sender = nullptr);
  const VerifierCounts& counts() const { return counts_; }
  bool hasSwarmKey() const { return hmac_ != nullptr; }
  // A short reason for Bus::reject (no counters in it: the bus logs each reason once).
  static std::string describe(Result result, const std::string& sender);

 private:
  struct Window {
    uint64_t highest = 0;
    std::bitset<kReplayWindow> seen;  // bit k: highest - k was accepted
  };
  // One sender's windows: per channel, and the newest counter on any of them.
  struct SenderWindows {
    uint64_t newest = 0;
    std::map<std::string, Window> channels;
  };
  Result check(const std::string& channel, const uint8_t* data, uint32_t size, uint32_t* payload_size,
               std::string* sender);
  Result checkIdentity(const std::string& channel, const uint8_t* data, const SignatureTrailer& t);
  // Replay windows: may this counter be accepted on channel (no change; a first message from
  // the sender is), and note it as accepted (false: no room for another channel).
  static bool fresh(const SenderWindows& w, const std::string& channel, uint64_t counter);
  static bool note(SenderWindows* w, const std::string& channel, uint64_t counter);

  std::unique_ptr<Hmac> hmac_;
  std::map<std::string, SenderWindows> windows_;
  // Identities: per identity index its window and when its last signature failed.
  std::shared_ptr<const Permissions> permissions_;
  struct IdentityState {
    SenderWindows windows;  // empty until its first accepted message: fresh() accepts any
    int64_t last_failure_us = INT64_MIN / 2;
  };
  std::vector<IdentityState> identity_states_;
  std::vector<uint8_t> scratch_;
  VerifyBudget budget_;
  bool budget_enabled_ = true;
  std::function<int64_t()> budget_clock_;
  double suspect_tokens_ = 0;
  int64_t tokens_at_us_ = INT64_MIN;
  VerifierCounts counts_;
  // The last accepted delivery, to tell one message's several subscriptions from a replay.
  std::function<int64_t()> delivery_clock_;
  bool have_last_ = false;
  int64_t last_delivery_ = 0;
  std::string last_channel_, last_sender_;
  uint64_t last_counter_ = 0;
  std::size_t last_auth_size_ = 0;
  uint8_t last_auth_[64] = {};  // an HMAC (32 B) or an Ed25519 signature (64 B)
};

// Installs signing on a bus: every published message signed as sender_tag, every received one
// verified (refusals counted as rejected by the bus, the reason logged once). The signer and
// verifier live as long as the bus's filters.
struct BusSigning {
  std::shared_ptr<MessageSigner> signer;
  std::shared_ptr<MessageVerifier> verifier;
};
// On a LogBus the verifier's delivery clock is the log's event count (see setDeliveryClock).
BusSigning installSigning(Bus& bus, const SwarmKey& key, const std::string& sender_tag, uint64_t first_counter);
// With identities: signed with key as sender_tag, verified against permissions (no budget on a
// LogBus). key may be null for a reader that publishes nothing signed (glint-eval).
BusSigning installSigning(Bus& bus, std::unique_ptr<IdentityKey> key, std::shared_ptr<const Permissions> permissions,
                          const std::string& sender_tag, uint64_t first_counter, VerifyBudget budget = {});
// For a reader without the key (glint-replay without --swarm-key): trailers are stripped without
// being checked, so decoding sees exactly the LCM encoding; unsigned messages pass unchanged.
void installTrailerStripping(Bus& bus);

// "glint-estimator", 3 -> "glint-estimator/3"; id < 0 -> the name (cut to 255 bytes).
std::string senderTag(const std::string& process_name, int id);

}  // namespace glint::runtime

// Authenticated messages: with a swarm key every process signs what it publishes and refuses
// what is unsigned, badly signed or replayed, on every channel.
//
// Wire format: a trailer after the LCM encoding, so LCM's own tools (lcm-spy, lcm-logger,
// lcm-logplayer) and every generated decode keep working, since a decode reads only the bytes
// its type needs:
//
//   [payload][magic "GLS1"][sender tag, 1..255 B][tag length u8][counter u64 BE][HMAC-SHA256 32 B]
//
// The trailer parses from the end (the tag's length follows the tag). The HMAC covers the channel
// (length-prefixed, so a message cannot be moved to another channel), and every byte before the
// HMAC: payload, magic, tag and counter.
//
// Sender tag: the process name and its aircraft id ("glint-estimator/3"; "glint-sim" for a
// swarm-wide process). Counter: strictly increasing per sender. A live process starts it at its
// wall-clock microseconds at start and adds one per message, so a restarted sender goes on above
// where it stopped (as long as it published less than one message per microsecond on average).
// On a log the counter starts at 1 and counts messages, so a replay writes the same bytes every
// time.
//
// Replay protection, per sender: a counter above the highest accepted is accepted; one up to 63
// below it is accepted once (a 64-message reorder window, kept as a bitmap); anything older or
// already seen is refused. Limit: a receiver that has not yet heard a sender accepts its first
// signed message whatever its counter, so a message captured earlier can be replayed once to a
// process that starts after it was sent (and before the real sender speaks again).
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace glint::runtime {

class Bus;

inline constexpr char kSignatureMagic[4] = {'G', 'L', 'S', '1'};
inline constexpr std::size_t kHmacBytes = 32;
inline constexpr std::size_t kMinSwarmKeyBytes = 32;
inline constexpr std::size_t kMaxSenderTagBytes = 255;
inline constexpr int kReplayWindow = 64;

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

// A parsed trailer (no verification): where the payload ends, who claims to have sent it.
struct SignatureTrailer {
  uint32_t payload_size = 0;
  std::string sender;
  uint64_t counter = 0;
  const uint8_t* hmac = nullptr;
};
enum class TrailerParse { kOk, kNone, kTruncated };
// kNone: no trailer magic where one would be (an unsigned message); kTruncated: the message ends
// with part of a trailer, or a tag length that does not fit.
TrailerParse parseTrailer(const uint8_t* data, uint32_t size, SignatureTrailer* out);

class MessageSigner {
 public:
  MessageSigner(const SwarmKey& key, std::string sender_tag, uint64_t first_counter);
  // Appends the trailer to *bytes (the LCM encoding of a message for channel).
  void sign(const std::string& channel, std::vector<uint8_t>* bytes);
  uint64_t nextCounter() const { return counter_; }
  int64_t signedCount() const { return signed_; }
  const std::string& senderTag() const { return tag_; }

 private:
  Hmac hmac_;
  std::string tag_;
  uint64_t counter_;
  int64_t signed_ = 0;
};

struct VerifierCounts {
  int64_t accepted = 0;
  int64_t unsigned_messages = 0;  // no trailer
  int64_t truncated = 0;          // a partial trailer
  int64_t bad_signature = 0;      // wrong key, altered bytes, another channel
  int64_t replayed = 0;           // counter already seen, or older than the window
  int64_t too_many_senders = 0;
  int64_t rejected() const { return unsigned_messages + truncated + bad_signature + replayed + too_many_senders; }
};

class MessageVerifier {
 public:
  enum class Result { kAccepted, kUnsigned, kTruncated, kBadSignature, kReplayed, kTooManySenders };
  static constexpr std::size_t kMaxSenders = 4096;

  explicit MessageVerifier(const SwarmKey& key);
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
  // A short reason for Bus::reject (no counters in it: the bus logs each reason once).
  static std::string describe(Result result, const std::string& sender);

 private:
  struct Window {
    uint64_t highest = 0;
    uint64_t seen = 0;  // bit k: highest - k was accepted
  };
  Result check(const std::string& channel, const uint8_t* data, uint32_t size, uint32_t* payload_size,
               std::string* sender);

  Hmac hmac_;
  std::map<std::string, Window> windows_;
  VerifierCounts counts_;
  // The last accepted delivery, to tell one message's several subscriptions from a replay.
  std::function<int64_t()> delivery_clock_;
  bool have_last_ = false;
  int64_t last_delivery_ = 0;
  std::string last_channel_, last_sender_;
  uint64_t last_counter_ = 0;
  uint8_t last_hmac_[kHmacBytes] = {};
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
// For a reader without the key (glint-replay without --swarm-key): trailers are stripped without
// being checked, so decoding sees exactly the LCM encoding; unsigned messages pass unchanged.
void installTrailerStripping(Bus& bus);

// "glint-estimator", 3 -> "glint-estimator/3"; id < 0 -> the name (cut to 255 bytes).
std::string senderTag(const std::string& process_name, int id);

}  // namespace glint::runtime

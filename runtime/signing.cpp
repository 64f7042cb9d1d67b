#include "runtime/signing.hpp"

#include <openssl/core_names.h>
#include <openssl/crypto.h>
#include <openssl/evp.h>
#include <openssl/params.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cstring>
#include <fstream>
#include <iterator>

#include <chrono>
#include <climits>

#include "runtime/bus.hpp"
#include "runtime/identity.hpp"
#include "runtime/log_bus.hpp"

namespace glint::runtime {

namespace {

// A key file is small; anything bigger is not one (and is not read whole).
constexpr std::size_t kMaxKeyFileBytes = 4096;
// 32 random bytes show ~30 distinct values; fewer than 16 means text or a pattern, not randomness.
constexpr int kMinDistinctKeyBytes = 16;
// magic + tag length + counter, without the tag and the HMAC or signature.
constexpr std::size_t kTrailerHeadBytes = sizeof(kSignatureMagic) + 1 + 8;
constexpr std::size_t kTrailerFixedBytes = kTrailerHeadBytes + kHmacBytes;

void putChannelPrefix(const std::string& channel, std::vector<uint8_t>* out) {
  const auto n = static_cast<uint32_t>(channel.size());
  out->clear();
  out->push_back(static_cast<uint8_t>(n >> 24)), out->push_back(static_cast<uint8_t>(n >> 16));
  out->push_back(static_cast<uint8_t>(n >> 8)), out->push_back(static_cast<uint8_t>(n));
  out->insert(out->end(), channel.begin(), channel.end());
}

int hexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

void putU64(uint64_t v, uint8_t* out) {
  for (int k = 7; k >= 0; --k, v >>= 8) out[k] = static_cast<uint8_t>(v & 0xff);
}

uint64_t getU64(const uint8_t* in) {
  uint64_t v = 0;
  for (int k = 0; k < 8; ++k) v = (v << 8) | in[k];
  return v;
}

}  // namespace

// ---- SwarmKey

SwarmKey SwarmKey::fromFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SwarmKeyError("cannot read the swarm key file " + path);
  std::string text;
  text.resize(kMaxKeyFileBytes + 1);
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<std::size_t>(in.gcount()));
  if (text.size() > kMaxKeyFileBytes)
    throw SwarmKeyError("the swarm key file " + path + " is longer than " + std::to_string(kMaxKeyFileBytes) +
                        " bytes: not a key file");
  // Hex text if every non-blank character is a hex digit, else the raw bytes.
  std::string hex;
  bool is_hex = true;
  for (char c : text) {
    if (std::isspace(static_cast<unsigned char>(c))) continue;
    if (hexValue(c) < 0) {
      is_hex = false;
      break;
    }
    hex.push_back(c);
  }
  std::vector<uint8_t> bytes;
  if (is_hex && !hex.empty()) {
    if (hex.size() % 2 != 0) throw SwarmKeyError("the swarm key file " + path + " holds an odd number of hex digits");
    for (std::size_t k = 0; k < hex.size(); k += 2)
      bytes.push_back(static_cast<uint8_t>(hexValue(hex[k]) * 16 + hexValue(hex[k + 1])));
  } else {
    bytes.assign(text.begin(), text.end());
  }
  return fromBytes(std::move(bytes), "the swarm key file " + path);
}

SwarmKey SwarmKey::fromBytes(std::vector<uint8_t> bytes, const std::string& origin) {
  const std::string make = " (make one with: head -c 32 /dev/urandom | od -An -tx1 | tr -d ' \\n' > swarm.key)";
  if (bytes.size() < kMinSwarmKeyBytes)
    throw SwarmKeyError(origin + " holds " + std::to_string(bytes.size()) + " bytes; a swarm key needs at least " +
                        std::to_string(kMinSwarmKeyBytes) + " random bytes" + make);
  std::array<bool, 256> seen{};
  int distinct = 0;
  for (uint8_t b : bytes) distinct += seen[b] ? 0 : 1, seen[b] = true;
  if (distinct < kMinDistinctKeyBytes)
    throw SwarmKeyError(origin + " is weak: only " + std::to_string(distinct) +
                        " distinct byte values (a pattern or a pass phrase, not random bytes)" + make);
  SwarmKey key;
  key.bytes = std::move(bytes);
  return key;
}

// ---- Hmac

struct Hmac::Impl {
  EVP_MAC* mac = nullptr;
  EVP_MAC_CTX* ctx = nullptr;
  ~Impl() {
    EVP_MAC_CTX_free(ctx);
    EVP_MAC_free(mac);
  }
};

Hmac::Hmac(const SwarmKey& key) : impl_(std::make_unique<Impl>()) {
  impl_->mac = EVP_MAC_fetch(nullptr, "HMAC", nullptr);
  if (impl_->mac != nullptr) impl_->ctx = EVP_MAC_CTX_new(impl_->mac);
  char digest[] = "SHA256";
  const OSSL_PARAM params[] = {OSSL_PARAM_construct_utf8_string(OSSL_MAC_PARAM_DIGEST, digest, 0),
                               OSSL_PARAM_construct_end()};
  if (impl_->ctx == nullptr || EVP_MAC_init(impl_->ctx, key.bytes.data(), key.bytes.size(), params) != 1)
    throw std::runtime_error("OpenSSL could not set up HMAC-SHA256");
}

Hmac::~Hmac() = default;

void Hmac::compute(const std::string& channel, const uint8_t* data, std::size_t size, uint8_t out[kHmacBytes]) {
  uint8_t length[4];
  const auto n = static_cast<uint32_t>(channel.size());
  length[0] = static_cast<uint8_t>(n >> 24), length[1] = static_cast<uint8_t>(n >> 16);
  length[2] = static_cast<uint8_t>(n >> 8), length[3] = static_cast<uint8_t>(n);
  std::size_t out_size = 0;
  // A null key restarts the MAC with the key already set: no key schedule per message.
  const bool ok = EVP_MAC_init(impl_->ctx, nullptr, 0, nullptr) == 1 && EVP_MAC_update(impl_->ctx, length, 4) == 1 &&
                  EVP_MAC_update(impl_->ctx, reinterpret_cast<const uint8_t*>(channel.data()), channel.size()) == 1 &&
                  EVP_MAC_update(impl_->ctx, data, size) == 1 &&
                  EVP_MAC_final(impl_->ctx, out, &out_size, kHmacBytes) == 1 && out_size == kHmacBytes;
  // Never leave a usable tag behind on failure: an all-zero one matches nothing signed.
  if (!ok) std::memset(out, 0, kHmacBytes);
}

// ---- the trailer

namespace {

// The trailer of one scheme, if its magic is where that scheme's layout puts it.
bool parseScheme(const uint8_t* data, uint32_t size, std::size_t auth_size, const char magic_bytes[4],
                 SignatureScheme scheme, SignatureTrailer* out) {
  if (size < kTrailerHeadBytes + auth_size + 1) return false;
  const uint8_t* auth = data + size - auth_size;
  const uint8_t* counter = auth - 8;
  const std::size_t tag_size = counter[-1];
  if (tag_size == 0 || tag_size + kTrailerHeadBytes + auth_size > size) return false;
  const uint8_t* tag = counter - 1 - tag_size;
  const uint8_t* magic = tag - sizeof(kSignatureMagic);
  if (std::memcmp(magic, magic_bytes, sizeof(kSignatureMagic)) != 0) return false;
  out->scheme = scheme;
  out->payload_size = static_cast<uint32_t>(magic - data);
  out->sender.assign(reinterpret_cast<const char*>(tag), tag_size);
  out->counter = getU64(counter);
  out->auth = auth;
  out->signed_size = static_cast<uint32_t>(size - auth_size);
  return true;
}

}  // namespace

TrailerParse parseTrailer(const uint8_t* data, uint32_t size, SignatureTrailer* out) {
  if (parseScheme(data, size, kEd25519SignatureBytes, kIdentitySignatureMagic, SignatureScheme::kIdentity, out) ||
      parseScheme(data, size, kHmacBytes, kSignatureMagic, SignatureScheme::kSwarmKey, out))
    return TrailerParse::kOk;
  // No trailer where one would be: a cut trailer if a magic is in the message's last bytes, else
  // an unsigned message.
  const std::size_t tail = kTrailerHeadBytes + kEd25519SignatureBytes + kMaxSenderTagBytes;
  const uint32_t from = size > tail ? static_cast<uint32_t>(size - tail) : 0;
  for (uint32_t k = from; k + sizeof(kSignatureMagic) <= size; ++k)
    if (std::memcmp(data + k, kSignatureMagic, sizeof(kSignatureMagic)) == 0 ||
        std::memcmp(data + k, kIdentitySignatureMagic, sizeof(kIdentitySignatureMagic)) == 0)
      return TrailerParse::kTruncated;
  return TrailerParse::kNone;
}

std::string senderTag(const std::string& process_name, int id) {
  std::string tag = id >= 0 ? process_name + "/" + std::to_string(id) : process_name;
  if (tag.empty()) tag = "?";
  if (tag.size() > kMaxSenderTagBytes) tag.resize(kMaxSenderTagBytes);
  return tag;
}

// ---- MessageSigner

MessageSigner::MessageSigner(const SwarmKey& key, std::string sender_tag, uint64_t first_counter)
    : hmac_(std::make_unique<Hmac>(key)), tag_(std::move(sender_tag)), counter_(first_counter) {
  if (tag_.empty() || tag_.size() > kMaxSenderTagBytes)
    throw std::invalid_argument("a sender tag has 1 to 255 bytes");
}

MessageSigner::MessageSigner(IdentityKey key, std::string sender_tag, uint64_t first_counter)
    : identity_(std::make_unique<IdentityKey>(std::move(key))), tag_(std::move(sender_tag)), counter_(first_counter) {
  if (tag_.empty() || tag_.size() > kMaxSenderTagBytes)
    throw std::invalid_argument("a sender tag has 1 to 255 bytes");
}

MessageSigner::~MessageSigner() = default;

void MessageSigner::sign(const std::string& channel, std::vector<uint8_t>* bytes) {
  const char* magic = identity_ ? kIdentitySignatureMagic : kSignatureMagic;
  bytes->insert(bytes->end(), magic, magic + sizeof(kSignatureMagic));
  bytes->insert(bytes->end(), tag_.begin(), tag_.end());
  bytes->push_back(static_cast<uint8_t>(tag_.size()));
  uint8_t counter[8];
  putU64(counter_++, counter);
  bytes->insert(bytes->end(), counter, counter + 8);
  if (identity_) {
    putChannelPrefix(channel, &scratch_);
    scratch_.insert(scratch_.end(), bytes->begin(), bytes->end());
    uint8_t signature[kEd25519SignatureBytes];
    identity_->sign(scratch_.data(), scratch_.size(), signature);
    bytes->insert(bytes->end(), signature, signature + kEd25519SignatureBytes);
  } else {
    uint8_t mac[kHmacBytes];
    hmac_->compute(channel, bytes->data(), bytes->size(), mac);
    bytes->insert(bytes->end(), mac, mac + kHmacBytes);
  }
  ++signed_;
}

// ---- MessageVerifier

MessageVerifier::MessageVerifier(const SwarmKey& key) : hmac_(std::make_unique<Hmac>(key)) {}

MessageVerifier::MessageVerifier(std::shared_ptr<const Permissions> permissions, VerifyBudget budget)
    : permissions_(std::move(permissions)), budget_(budget) {
  if (!permissions_) throw std::invalid_argument("a verifier needs its permissions");
  identity_states_.resize(permissions_->size());
  budget_clock_ = [] {
    return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
  };
}

MessageVerifier::~MessageVerifier() = default;

bool MessageVerifier::fresh(const SenderWindows& w, const std::string& channel, uint64_t counter) {
  if (counter + kStaleHorizon < w.newest) return false;  // far behind what the sender has sent since
  const auto it = w.channels.find(channel);
  if (it == w.channels.end()) return true;
  const Window& c = it->second;
  if (counter > c.highest) return true;
  const uint64_t behind = c.highest - counter;
  return behind < static_cast<uint64_t>(kReplayWindow) && !c.seen.test(behind);
}

bool MessageVerifier::note(SenderWindows* w, const std::string& channel, uint64_t counter) {
  auto it = w->channels.find(channel);
  if (it == w->channels.end()) {
    if (w->channels.size() >= kMaxChannelsPerSender) return false;
    it = w->channels.emplace(channel, Window{counter, {}}).first;
  }
  Window& c = it->second;
  if (counter > c.highest) {
    const uint64_t shift = counter - c.highest;
    if (shift >= static_cast<uint64_t>(kReplayWindow)) c.seen.reset();
    else c.seen <<= shift;
    c.highest = counter;
  }
  c.seen.set(c.highest - counter);
  w->newest = std::max(w->newest, counter);
  return true;
}

MessageVerifier::Result MessageVerifier::checkIdentity(const std::string& channel, const uint8_t* data,
                                                       const SignatureTrailer& t) {
  if (t.scheme != SignatureScheme::kIdentity) return Result::kWrongScheme;
  // The cheap checks first: who, where, and not seen before.
  const int index = permissions_->find(t.sender);
  if (index < 0) return Result::kUnknownSender;
  if (!permissions_->mayPublish(static_cast<std::size_t>(index), channel)) return Result::kNotPermitted;
  IdentityState& state = identity_states_[static_cast<std::size_t>(index)];
  if (!fresh(state.windows, channel, t.counter)) return Result::kReplayed;
  // Then the budget: a suspect's messages are verified only while the shared tokens last.
  const int64_t now = budget_enabled_ ? budget_clock_() : -1;
  if (now >= 0 && now - state.last_failure_us < static_cast<int64_t>(budget_.suspect_s * 1e6)) {
    if (tokens_at_us_ == INT64_MIN) tokens_at_us_ = now, suspect_tokens_ = budget_.suspect_burst;
    suspect_tokens_ = std::min(budget_.suspect_burst,
                               suspect_tokens_ + static_cast<double>(now - tokens_at_us_) * 1e-6 * budget_.suspect_rate_per_s);
    tokens_at_us_ = now;
    if (suspect_tokens_ < 1.0) return Result::kOverBudget;
    suspect_tokens_ -= 1.0;
  }
  putChannelPrefix(channel, &scratch_);
  scratch_.insert(scratch_.end(), data, data + t.signed_size);
  ++counts_.verifications;
  if (!permissions_->verify(static_cast<std::size_t>(index), scratch_.data(), scratch_.size(), t.auth)) {
    if (now >= 0) state.last_failure_us = now;
    return Result::kBadSignature;
  }
  if (!note(&state.windows, channel, t.counter)) return Result::kTooManySenders;
  return Result::kAccepted;
}

MessageVerifier::Result MessageVerifier::verify(const std::string& channel, const uint8_t* data, uint32_t size,
                                                uint32_t* payload_size, std::string* sender) {
  const Result result = check(channel, data, size, payload_size, sender);
  switch (result) {
    case Result::kAccepted: ++counts_.accepted; break;
    case Result::kUnsigned: ++counts_.unsigned_messages; break;
    case Result::kTruncated: ++counts_.truncated; break;
    case Result::kBadSignature: ++counts_.bad_signature; break;
    case Result::kReplayed: ++counts_.replayed; break;
    case Result::kTooManySenders: ++counts_.too_many_senders; break;
    case Result::kUnknownSender: ++counts_.unknown_sender; break;
    case Result::kNotPermitted: ++counts_.not_permitted; break;
    case Result::kOverBudget: ++counts_.over_budget; break;
    case Result::kWrongScheme: ++counts_.bad_signature; break;
  }
  return result;
}

MessageVerifier::Result MessageVerifier::check(const std::string& channel, const uint8_t* data, uint32_t size,
                                               uint32_t* payload_size, std::string* sender) {
  const bool had_last = have_last_;
  have_last_ = false;  // only the very next call can be the same delivery
  SignatureTrailer t;
  switch (parseTrailer(data, size, &t)) {
    case TrailerParse::kNone: return Result::kUnsigned;
    case TrailerParse::kTruncated: return Result::kTruncated;
    case TrailerParse::kOk: break;
  }
  if (sender != nullptr) *sender = t.sender;
  const std::size_t auth_size = t.scheme == SignatureScheme::kIdentity ? kEd25519SignatureBytes : kHmacBytes;
  // One record of a log handed to several subscriptions: the same bytes in the same input event
  // were accepted a moment ago (checked before any cryptography: a signature costs ~70 us).
  const int64_t delivery = delivery_clock_ ? delivery_clock_() : 0;
  const bool same_delivery = delivery_clock_ && had_last && delivery == last_delivery_ && last_counter_ == t.counter &&
                             last_auth_size_ == auth_size && std::memcmp(last_auth_, t.auth, auth_size) == 0 &&
                             last_channel_ == channel && last_sender_ == t.sender;
  if (!same_delivery) {
    if (permissions_) {
      const Result result = checkIdentity(channel, data, t);
      if (result != Result::kAccepted) return result;
    } else {
      if (t.scheme != SignatureScheme::kSwarmKey) return Result::kWrongScheme;
      uint8_t mac[kHmacBytes];
      ++counts_.verifications;
      hmac_->compute(channel, data, t.signed_size, mac);
      if (CRYPTO_memcmp(mac, t.auth, kHmacBytes) != 0) return Result::kBadSignature;
      auto it = windows_.find(t.sender);
      if (it == windows_.end()) {
        if (windows_.size() >= kMaxSenders) return Result::kTooManySenders;
        it = windows_.emplace(t.sender, SenderWindows{}).first;
      } else if (!fresh(it->second, channel, t.counter)) {
        return Result::kReplayed;
      }
      if (!note(&it->second, channel, t.counter)) return Result::kTooManySenders;
    }
  }
  have_last_ = true;
  last_delivery_ = delivery;
  last_counter_ = t.counter;
  last_auth_size_ = auth_size;
  std::memcpy(last_auth_, t.auth, auth_size);
  if (last_channel_ != channel) last_channel_ = channel;
  if (last_sender_ != t.sender) last_sender_ = t.sender;
  *payload_size = t.payload_size;
  return Result::kAccepted;
}

std::string MessageVerifier::describe(Result result, const std::string& sender) {
  switch (result) {
    case Result::kAccepted: return "accepted";
    case Result::kUnsigned: return "unsigned (no swarm signature)";
    case Result::kTruncated: return "truncated swarm signature";
    case Result::kBadSignature: return "bad signature (another key, or altered)";
    case Result::kReplayed: return "replayed or too old (counter already seen from " + sender + ")";
    case Result::kTooManySenders: return "too many signed senders (or channels of one sender)";
    case Result::kUnknownSender: return "signed by an unknown identity (" + sender + ")";
    case Result::kNotPermitted: return sender + " may not publish on this channel";
    case Result::kOverBudget: return "not verified: over the budget for suspect senders (" + sender + ")";
    case Result::kWrongScheme: return "signed with the other scheme (swarm key against identities)";
  }
  return "?";
}

// ---- on a bus

namespace {

// The bytes before a trailer (unchecked), for a relevance test's decode.
uint32_t trailerPayloadSize(const uint8_t* data, uint32_t size) {
  SignatureTrailer t;
  return parseTrailer(data, size, &t) == TrailerParse::kOk ? t.payload_size : size;
}

// own: a log whose own loopback deliveries pass as they are (a replay that publishes unsigned).
void installFilters(Bus& bus, const BusSigning& s, const LogBus* own = nullptr) {
  bus.setPayloadView(trailerPayloadSize);
  if (s.signer)
    bus.setOutboundFilter([signer = s.signer](const std::string& channel, std::vector<uint8_t>* bytes) {
      signer->sign(channel, bytes);
    });
  bus.setInboundFilter([verifier = s.verifier, own](const std::string& channel, const uint8_t** data, uint32_t* size,
                                               std::string* why) {
    if (own != nullptr && own->deliveringOwn()) {
      SignatureTrailer t;
      if (parseTrailer(*data, *size, &t) == TrailerParse::kOk) *size = t.payload_size;
      return true;
    }
    uint32_t payload = 0;
    std::string sender;
    const auto result = verifier->verify(channel, *data, *size, &payload, &sender);
    if (result != MessageVerifier::Result::kAccepted) {
      *why = MessageVerifier::describe(result, sender);
      return false;
    }
    *size = payload;
    return true;
  });
}

}  // namespace

BusSigning installSigning(Bus& bus, const SwarmKey& key, const std::string& sender_tag, uint64_t first_counter) {
  BusSigning s{std::make_shared<MessageSigner>(key, sender_tag, first_counter), std::make_shared<MessageVerifier>(key)};
  if (auto* log = dynamic_cast<LogBus*>(&bus))
    s.verifier->setDeliveryClock([log] { return log->stats().events_in; });
  installFilters(bus, s);
  return s;
}

BusSigning installSigning(Bus& bus, std::unique_ptr<IdentityKey> key, std::shared_ptr<const Permissions> permissions,
                          const std::string& sender_tag, uint64_t first_counter, VerifyBudget budget) {
  BusSigning s;
  if (key) s.signer = std::make_shared<MessageSigner>(std::move(*key), sender_tag, first_counter);
  s.verifier = std::make_shared<MessageVerifier>(std::move(permissions), budget);
  if (auto* log = dynamic_cast<LogBus*>(&bus)) {
    s.verifier->setDeliveryClock([log] { return log->stats().events_in; });
    s.verifier->setBudgetEnabled(false);
    installFilters(bus, s, s.signer ? nullptr : log);  // unsigned output: its own messages are trusted
    return s;
  }
  installFilters(bus, s);
  return s;
}

void installTrailerStripping(Bus& bus) {
  bus.setPayloadView(trailerPayloadSize);
  bus.setInboundFilter([](const std::string&, const uint8_t** data, uint32_t* size, std::string*) {
    SignatureTrailer t;
    if (parseTrailer(*data, *size, &t) == TrailerParse::kOk) *size = t.payload_size;
    return true;
  });
}

}  // namespace glint::runtime

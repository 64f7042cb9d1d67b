#include "runtime/identity.hpp"

#include <fcntl.h>
#include <openssl/bio.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <sys/stat.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <cstdio>
#include <fstream>
#include <mutex>
#include <sstream>

namespace glint::runtime {

namespace {

constexpr std::size_t kMaxKeyFileBytes = 4096;
constexpr std::size_t kMaxIdentityNameBytes = 255;
constexpr std::size_t kMaxPatternBytes = 1024;
// Decisions cached per identity; beyond this many channels each is decided by the regexes again
// (a flood of made-up channel names cannot grow the cache).
constexpr std::size_t kMaxCachedChannels = 1024;

int hexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

std::string readSmallFile(const std::string& path, std::size_t limit, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IdentityError("cannot read the " + what + " " + path);
  std::string text(limit + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<std::size_t>(in.gcount()));
  if (text.size() > limit)
    throw IdentityError("the " + what + " " + path + " is longer than " + std::to_string(limit) + " bytes");
  return text;
}

struct PkeyFree {
  void operator()(EVP_PKEY* p) const { EVP_PKEY_free(p); }
};
using PkeyPtr = std::unique_ptr<EVP_PKEY, PkeyFree>;

}  // namespace

// ---- IdentityKey

struct IdentityKey::Impl {
  PkeyPtr pkey;
  EVP_MD_CTX* ctx = EVP_MD_CTX_new();
  ~Impl() { EVP_MD_CTX_free(ctx); }
};

IdentityKey::IdentityKey(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {
  if (impl_->ctx == nullptr) throw IdentityError("OpenSSL could not make a signing context");
}
IdentityKey::IdentityKey(IdentityKey&&) noexcept = default;
IdentityKey& IdentityKey::operator=(IdentityKey&&) noexcept = default;
IdentityKey::~IdentityKey() = default;

IdentityKey IdentityKey::generate() {
  auto impl = std::make_unique<Impl>();
  impl->pkey.reset(EVP_PKEY_Q_keygen(nullptr, nullptr, "ED25519"));
  if (!impl->pkey) throw IdentityError("OpenSSL could not generate an Ed25519 key");
  return IdentityKey(std::move(impl));
}

IdentityKey IdentityKey::fromFile(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw IdentityError("cannot read the identity key " + path);
  if ((st.st_mode & (S_IRWXG | S_IRWXO)) != 0)
    throw IdentityError("the identity key " + path + " is readable by others (mode " +
                        std::to_string((st.st_mode >> 6) & 7) + std::to_string((st.st_mode >> 3) & 7) +
                        std::to_string(st.st_mode & 7) + "): chmod 600 it");
  const std::string text = readSmallFile(path, kMaxKeyFileBytes, "identity key");
  BIO* bio = BIO_new_mem_buf(text.data(), static_cast<int>(text.size()));
  auto impl = std::make_unique<Impl>();
  impl->pkey.reset(bio != nullptr ? PEM_read_bio_PrivateKey(bio, nullptr, nullptr, nullptr) : nullptr);
  BIO_free(bio);
  if (!impl->pkey) throw IdentityError("the identity key " + path + " is not a PEM private key");
  if (EVP_PKEY_get_id(impl->pkey.get()) != EVP_PKEY_ED25519)
    throw IdentityError("the identity key " + path + " is not an Ed25519 key");
  return IdentityKey(std::move(impl));
}

void IdentityKey::writeFile(const std::string& path) const {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0600);
  if (fd < 0) throw IdentityError("cannot create " + path + " (it must not exist yet)");
  FILE* file = ::fdopen(fd, "w");
  const bool ok = file != nullptr && PEM_write_PrivateKey(file, impl_->pkey.get(), nullptr, nullptr, 0, nullptr, nullptr) == 1;
  const bool closed = file != nullptr ? std::fclose(file) == 0 : ::close(fd) == 0;
  if (!ok || !closed) throw IdentityError("could not write the identity key " + path);
}

std::vector<uint8_t> IdentityKey::publicKey() const {
  std::vector<uint8_t> out(kEd25519PublicKeyBytes);
  std::size_t size = out.size();
  if (EVP_PKEY_get_raw_public_key(impl_->pkey.get(), out.data(), &size) != 1 || size != kEd25519PublicKeyBytes)
    throw IdentityError("OpenSSL could not give the public key");
  return out;
}

void IdentityKey::sign(const uint8_t* data, std::size_t size, uint8_t out[kEd25519SignatureBytes]) const {
  std::size_t sig_size = kEd25519SignatureBytes;
  const bool ok = EVP_DigestSignInit(impl_->ctx, nullptr, nullptr, nullptr, impl_->pkey.get()) == 1 &&
                  EVP_DigestSign(impl_->ctx, out, &sig_size, data, size) == 1 && sig_size == kEd25519SignatureBytes;
  // Never leave a usable signature behind on failure: all zeros verifies for nothing.
  if (!ok) std::fill(out, out + kEd25519SignatureBytes, uint8_t{0});
}

std::string identityKeyFileName(const std::string& identity) {
  std::string name = identity;
  for (char& c : name)
    if (c == '/') c = '-';
  return name + ".key";
}

std::string hexString(const std::vector<uint8_t>& bytes) {
  static const char* digits = "0123456789abcdef";
  std::string out;
  out.reserve(bytes.size() * 2);
  for (uint8_t b : bytes) out.push_back(digits[b >> 4]), out.push_back(digits[b & 15]);
  return out;
}

// ---- Permissions

struct Permissions::Entry {
  Identity identity;
  PkeyPtr public_key;
  std::vector<std::regex> patterns;
  // The receiving thread is the bus's one thread; the lock only keeps a second caller safe.
  mutable std::mutex mutex;
  mutable EVP_MD_CTX* ctx = nullptr;
  mutable std::unordered_map<std::string, bool> decisions;

  explicit Entry(Identity id) : identity(std::move(id)) {}
  Entry(const Entry&) = delete;
  Entry& operator=(const Entry&) = delete;
  ~Entry() { EVP_MD_CTX_free(ctx); }
};

Permissions::Permissions(std::vector<Identity> identities) {
  if (identities.size() > kMaxIdentities)
    throw IdentityError(std::to_string(identities.size()) + " identities; at most " + std::to_string(kMaxIdentities));
  entries_.reserve(identities.size());
  for (auto& id : identities) {
    if (id.name.empty() || id.name.size() > kMaxIdentityNameBytes)
      throw IdentityError("an identity name has 1 to 255 bytes");
    if (by_name_.count(id.name) != 0) throw IdentityError("the identity " + id.name + " is listed twice");
    if (id.public_key.size() != kEd25519PublicKeyBytes)
      throw IdentityError(id.name + ": a public key has 32 bytes (64 hex digits)");
    if (id.publish.size() > kMaxPublishPatterns)
      throw IdentityError(id.name + ": more than " + std::to_string(kMaxPublishPatterns) + " publish patterns");
    auto owned = std::make_unique<Entry>(std::move(id));
    Entry& entry = *owned;
    entry.public_key.reset(EVP_PKEY_new_raw_public_key(EVP_PKEY_ED25519, nullptr, entry.identity.public_key.data(),
                                                       entry.identity.public_key.size()));
    if (!entry.public_key) throw IdentityError(entry.identity.name + ": not an Ed25519 public key");
    entry.ctx = EVP_MD_CTX_new();
    if (entry.ctx == nullptr) throw IdentityError("OpenSSL could not make a verification context");
    for (const auto& pattern : entry.identity.publish) {
      if (pattern.empty() || pattern.size() > kMaxPatternBytes)
        throw IdentityError(entry.identity.name + ": a publish pattern has 1 to 1024 bytes");
      try {
        entry.patterns.emplace_back(pattern, std::regex::ECMAScript | std::regex::optimize);
      } catch (const std::regex_error& e) {
        throw IdentityError(entry.identity.name + ": the publish pattern \"" + pattern + "\" is not a regex: " + e.what());
      }
    }
    by_name_.emplace(entry.identity.name, static_cast<int>(entries_.size()));
    entries_.push_back(std::move(owned));
  }
}

Permissions::Permissions(Permissions&&) noexcept = default;
Permissions::~Permissions() = default;

Permissions Permissions::fromFile(const std::string& path) {
  return fromText(readSmallFile(path, kMaxPermissionsFileBytes, "permissions file"), path);
}

Permissions Permissions::fromText(const std::string& yaml_text, const std::string& origin) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw IdentityError(origin + ": not YAML: " + e.what());
  }
  if (!root.IsMap() || !root["format"] || root["format"].as<std::string>("") != "glint-permissions-1")
    throw IdentityError(origin + ": not a glint permissions file (format: glint-permissions-1 missing)");
  const YAML::Node list = root["identities"];
  if (!list || !list.IsSequence()) throw IdentityError(origin + ": identities: a list is missing");
  if (list.size() > kMaxIdentities)
    throw IdentityError(origin + ": " + std::to_string(list.size()) + " identities; at most " +
                        std::to_string(kMaxIdentities));
  std::vector<Identity> identities;
  identities.reserve(list.size());
  for (std::size_t k = 0; k < list.size(); ++k) {
    const YAML::Node node = list[k];
    const std::string where = origin + ": identities[" + std::to_string(k) + "]";
    if (!node.IsMap() || !node["name"] || !node["public_key"] || !node["publish"])
      throw IdentityError(where + ": needs name, public_key and publish");
    Identity id;
    try {
      id.name = node["name"].as<std::string>();
      const std::string hex = node["public_key"].as<std::string>();
      if (hex.size() != 2 * kEd25519PublicKeyBytes)
        throw IdentityError(where + ": public_key has " + std::to_string(hex.size()) + " characters, not 64 hex digits");
      for (std::size_t j = 0; j < hex.size(); j += 2) {
        const int hi = hexValue(hex[j]), lo = hexValue(hex[j + 1]);
        if (hi < 0 || lo < 0) throw IdentityError(where + ": public_key is not hex");
        id.public_key.push_back(static_cast<uint8_t>(hi * 16 + lo));
      }
      const YAML::Node publish = node["publish"];
      if (!publish.IsSequence()) throw IdentityError(where + ": publish is not a list");
      if (publish.size() > kMaxPublishPatterns)
        throw IdentityError(where + ": more than " + std::to_string(kMaxPublishPatterns) + " publish patterns");
      for (const auto& p : publish) id.publish.push_back(p.as<std::string>());
    } catch (const YAML::Exception& e) {
      throw IdentityError(where + ": " + e.what());
    }
    identities.push_back(std::move(id));
  }
  try {
    return Permissions(std::move(identities));
  } catch (const IdentityError& e) {
    throw IdentityError(origin + ": " + e.what());
  }
}

std::string Permissions::toYaml() const {
  YAML::Emitter out;
  out << YAML::BeginMap << YAML::Key << "format" << YAML::Value << "glint-permissions-1";
  out << YAML::Key << "identities" << YAML::Value << YAML::BeginSeq;
  for (const auto& owned : entries_) {
    const Entry& e = *owned;
    out << YAML::BeginMap << YAML::Key << "name" << YAML::Value << e.identity.name;
    out << YAML::Key << "public_key" << YAML::Value << hexString(e.identity.public_key);
    out << YAML::Key << "publish" << YAML::Value << YAML::Flow << e.identity.publish << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  return std::string("# glint permissions: which identity may publish which channels (made by glint-keys)\n") +
         out.c_str() + "\n";
}

const Permissions::Identity& Permissions::identity(std::size_t index) const { return entries_.at(index)->identity; }

int Permissions::find(const std::string& name) const {
  const auto it = by_name_.find(name);
  return it == by_name_.end() ? -1 : it->second;
}

bool Permissions::mayPublish(std::size_t index, const std::string& channel) const {
  const Entry& e = *entries_.at(index);
  std::lock_guard<std::mutex> lock(e.mutex);
  if (const auto it = e.decisions.find(channel); it != e.decisions.end()) return it->second;
  bool allowed = false;
  for (const auto& re : e.patterns)
    if (std::regex_match(channel, re)) {
      allowed = true;
      break;
    }
  if (e.decisions.size() < kMaxCachedChannels) e.decisions.emplace(channel, allowed);
  return allowed;
}

bool Permissions::verify(std::size_t index, const uint8_t* data, std::size_t size, const uint8_t* signature) const {
  const Entry& e = *entries_.at(index);
  std::lock_guard<std::mutex> lock(e.mutex);
  return EVP_DigestVerifyInit(e.ctx, nullptr, nullptr, nullptr, e.public_key.get()) == 1 &&
         EVP_DigestVerify(e.ctx, signature, kEd25519SignatureBytes, data, size) == 1;
}

// ---- the swarm's identities

std::vector<Permissions::Identity> swarmIdentities(int aircraft) {
  std::vector<Permissions::Identity> out;
  auto add = [&](std::string name, std::vector<std::string> publish) {
    out.push_back(Permissions::Identity{std::move(name), {}, std::move(publish)});
  };
  // The simulator stands in for every aircraft's sensors and autopilot.
  add("glint-sim", {"TRUTH", "FORMATION", "ODOM_[0-9]+", "UWB_RANGE", "CAMERA_[0-9]+", "STATUS_SIM_ALL"});
  add("glint-launch", {"STATUS_LAUNCH_ALL"});
  add("glint-record", {"STATUS_RECORD_ALL"});
  add("glint-status", {"STATUS_STATUS_ALL"});
  add("glint-view", {"STATUS_VIEW_ALL"});
  for (int i = 0; i < aircraft; ++i) {
    const std::string n = std::to_string(i);
    add("glint-agent/" + n, {"AGENT_STATE_" + n, "BLOBS_" + n, "IMAGE_" + n, "STATUS_AGENT_" + n});
    add("glint-estimator/" + n, {"REL_POSE_" + n, "STATUS_ESTIMATOR_" + n});
    add("glint-controller/" + n, {"CMD_VEL_" + n, "STATUS_CONTROLLER_" + n});
    add("glint-mavlink/" + n, {"ODOM_" + n, "STATUS_MAVLINK_" + n});
    add("glint-uwb/" + n, {"UWB_RANGE", "STATUS_UWB_" + n});
    add("glint-camera/" + n, {"CAMERA_" + n, "BLOBS_" + n, "STATUS_CAMERA_" + n});
  }
  return out;
}

}  // namespace glint::runtime

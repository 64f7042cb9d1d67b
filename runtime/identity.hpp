// Per-process identities: each process signs with its own Ed25519 key, and a receiver holds only
// public keys and a permissions file saying which identity may publish which channels. A process
// that is taken over (its key stolen) can then publish only what that process publishes anyway:
// controller 3's key cannot sign CMD_VEL_1, nor the simulator's ODOM_2.
//
// Identity names are the sender tags of runtime/signing.hpp ("glint-controller/3", "glint-sim").
// A swarm's keys and permissions are made by glint-keys (runtime/tools/keys_main.cpp):
//
//   DIR/permissions.yaml   every identity: its public key (hex) and the channels it may publish
//   DIR/keys/NAME.key      one private key per identity (PKCS#8 PEM, mode 0600), NAME being the
//                          identity with '/' as '-' ("glint-controller-3.key")
//
// permissions.yaml:
//   format: glint-permissions-1
//   identities:
//     - name: glint-controller/3
//       public_key: 3f0c...   (64 hex digits: the raw Ed25519 public key)
//       publish: [CMD_VEL_3, STATUS_CONTROLLER_3]   (regexes, anchored like subscriptions)
//
// Every field is checked as hostile input: sizes before allocation, hex digits, key validity, a
// name at most once, each regex compiled, at most kMaxIdentities entries.
#pragma once

#include <cstdint>
#include <memory>
#include <regex>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

namespace glint::runtime {

inline constexpr std::size_t kEd25519PublicKeyBytes = 32;
inline constexpr std::size_t kEd25519SignatureBytes = 64;
inline constexpr std::size_t kMaxIdentities = 16384;
inline constexpr std::size_t kMaxPermissionsFileBytes = 16 << 20;
inline constexpr std::size_t kMaxPublishPatterns = 256;

class IdentityError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// An Ed25519 key pair (OpenSSL libcrypto).
class IdentityKey {
 public:
  static IdentityKey generate();
  // A PKCS#8 PEM private key. Refused: unreadable, too long, not Ed25519, or readable by group or
  // others (a private key shared that way is no longer one process's secret).
  static IdentityKey fromFile(const std::string& path);
  // Writes the private key as PKCS#8 PEM with mode 0600 (the file must not exist yet).
  void writeFile(const std::string& path) const;

  IdentityKey(IdentityKey&&) noexcept;
  IdentityKey& operator=(IdentityKey&&) noexcept;
  ~IdentityKey();

  std::vector<uint8_t> publicKey() const;  // the raw 32 bytes
  // Signs data (Ed25519 signs the message itself, no separate digest).
  void sign(const uint8_t* data, std::size_t size, uint8_t out[kEd25519SignatureBytes]) const;

 private:
  struct Impl;
  explicit IdentityKey(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// "glint-controller/3" -> "glint-controller-3.key": the identity's key file name in DIR/keys.
std::string identityKeyFileName(const std::string& identity);
std::string hexString(const std::vector<uint8_t>& bytes);

// Who may publish what: the public keys and publish patterns of a swarm's identities.
class Permissions {
 public:
  struct Identity {
    std::string name;
    std::vector<uint8_t> public_key;
    std::vector<std::string> publish;  // regexes (anchored)
  };

  static Permissions fromFile(const std::string& path);
  static Permissions fromText(const std::string& yaml_text, const std::string& origin = "the permissions");
  explicit Permissions(std::vector<Identity> identities);  // throws IdentityError
  Permissions(Permissions&&) noexcept;
  ~Permissions();

  std::string toYaml() const;
  std::size_t size() const { return entries_.size(); }
  const Identity& identity(std::size_t index) const;
  // The index of a known identity, or -1.
  int find(const std::string& name) const;
  // May identity `index` publish on `channel`? (Decisions are cached per identity.)
  bool mayPublish(std::size_t index, const std::string& channel) const;
  // Ed25519 verification with identity `index`'s public key.
  bool verify(std::size_t index, const uint8_t* data, std::size_t size, const uint8_t* signature) const;

 private:
  struct Entry;
  std::vector<std::unique_ptr<Entry>> entries_;
  std::unordered_map<std::string, int> by_name_;
};

// The channels each process kind publishes, for `aircraft` aircraft: what glint-keys writes. The
// swarm-wide processes (the simulator, the launcher, the recorder, glint-status, glint-view) and per aircraft i the agent,
// estimator, controller, autopilot bridge, UWB driver, camera driver and simulated camera.
std::vector<Permissions::Identity> swarmIdentities(int aircraft);

}  // namespace glint::runtime

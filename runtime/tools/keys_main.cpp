// glint-keys: a swarm's identities (runtime/identity.hpp).
//   glint-keys make --aircraft N --out DIR   one Ed25519 key per process of N aircraft and the
//                                            swarm-wide processes, and DIR/permissions.yaml
//   glint-keys add DIR --name NAME --publish REGEX...   one more identity (e.g. a ground station)
//   glint-keys check DIR                     every key matches its identity; lists them
// Keys are written once (never overwritten), mode 0600 in DIR/keys (mode 0700). Copy to each
// aircraft only its own keys and the permissions file.
#include <sys/stat.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "runtime/cli_checks.hpp"
#include "runtime/identity.hpp"

namespace fs = std::filesystem;
using glint::runtime::IdentityKey;
using glint::runtime::Permissions;

namespace {

void writeText(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << text;
    if (!out.flush()) throw std::runtime_error("cannot write " + tmp.string());
  }
  fs::rename(tmp, path);  // a reader never sees half a file
}

// New keys for identities (their public keys filled in); written into dir/keys only once the
// permissions they make are valid (a bad pattern leaves no key behind).
std::vector<IdentityKey> newKeys(std::vector<Permissions::Identity>* identities) {
  std::vector<IdentityKey> keys;
  for (auto& id : *identities) {
    keys.push_back(IdentityKey::generate());
    id.public_key = keys.back().publicKey();
  }
  return keys;
}

void writeKeys(const fs::path& dir, const std::vector<Permissions::Identity>& identities,
               const std::vector<IdentityKey>& keys) {
  const fs::path folder = dir / "keys";
  fs::create_directories(folder);
  ::chmod(folder.c_str(), 0700);
  for (std::size_t k = 0; k < keys.size(); ++k)
    keys[k].writeFile((folder / glint::runtime::identityKeyFileName(identities[k].name)).string());
}

int make(int aircraft, const std::string& out) {
  const fs::path dir(out);
  if (fs::exists(dir / "permissions.yaml") || fs::exists(dir / "keys"))
    throw std::runtime_error(out + " already holds identities (keys are never overwritten)");
  auto identities = glint::runtime::swarmIdentities(aircraft);
  const auto keys = newKeys(&identities);
  const Permissions permissions(identities);
  writeKeys(dir, identities, keys);
  writeText(dir / "permissions.yaml", permissions.toYaml());
  std::printf("glint-keys: %zu identities for %d aircraft in %s (keys/ is secret: give each aircraft only its own)\n",
              permissions.size(), aircraft, out.c_str());
  return 0;
}

int add(const std::string& out, const std::string& name, const std::vector<std::string>& publish) {
  const fs::path dir(out);
  Permissions old = Permissions::fromFile((dir / "permissions.yaml").string());
  if (old.find(name) >= 0) throw std::runtime_error(out + " already has the identity " + name);
  std::vector<Permissions::Identity> identities;
  for (std::size_t k = 0; k < old.size(); ++k) identities.push_back(old.identity(k));
  std::vector<Permissions::Identity> added{{name, {}, publish}};
  const auto keys = newKeys(&added);
  identities.push_back(added.front());
  const Permissions permissions(std::move(identities));  // checks the new name and patterns
  writeKeys(dir, added, keys);
  writeText(dir / "permissions.yaml", permissions.toYaml());
  std::printf("glint-keys: added %s (%zu identities)\n", name.c_str(), permissions.size());
  return 0;
}

int check(const std::string& in) {
  const fs::path dir(in);
  const Permissions permissions = Permissions::fromFile((dir / "permissions.yaml").string());
  int missing = 0, wrong = 0;
  for (std::size_t k = 0; k < permissions.size(); ++k) {
    const auto& id = permissions.identity(k);
    const fs::path key_path = dir / "keys" / glint::runtime::identityKeyFileName(id.name);
    std::string state = "ok";
    if (!fs::exists(key_path)) {
      state = "no key here", ++missing;
    } else {
      try {
        if (IdentityKey::fromFile(key_path.string()).publicKey() != id.public_key) state = "KEY MISMATCH", ++wrong;
      } catch (const std::exception& e) {
        state = e.what(), ++wrong;
      }
    }
    std::string channels;
    for (const auto& p : id.publish) channels += (channels.empty() ? "" : " ") + p;
    std::printf("%-24s %-12s %s\n", id.name.c_str(), state.c_str(), channels.c_str());
  }
  std::printf("glint-keys: %zu identities, %d without a key here, %d wrong\n", permissions.size(), missing, wrong);
  return wrong == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"glint-keys: a swarm's Ed25519 identities and channel permissions"};
  app.require_subcommand(1);
  int aircraft = 0;
  std::string dir, name;
  std::vector<std::string> publish;
  auto* make_cmd = app.add_subcommand("make", "keys and permissions for a swarm");
  make_cmd->add_option("--aircraft", aircraft, "number of aircraft")->required()->check(CLI::Range(1, 1024));
  make_cmd->add_option("--out", dir, "the folder to make (keys/ and permissions.yaml)")->required();
  auto* add_cmd = app.add_subcommand("add", "one more identity");
  add_cmd->add_option("DIR", dir, "a glint-keys folder")->required()->check(CLI::ExistingDirectory);
  add_cmd->add_option("--name", name, "the identity (a process name, /id for one aircraft's)")->required();
  add_cmd->add_option("--publish", publish, "channels it may publish (regexes)")->required();
  auto* check_cmd = app.add_subcommand("check", "every key matches its identity");
  check_cmd->add_option("DIR", dir, "a glint-keys folder")->required()->check(CLI::ExistingDirectory);
  if (const int code = glint::runtime::cli::parse(app, argc, argv); code >= 0) return code;
  try {
    if (make_cmd->parsed()) return make(aircraft, dir);
    if (add_cmd->parsed()) return add(dir, name, publish);
    return check(dir);
  } catch (const std::exception& e) {
    std::cerr << "glint-keys: error: " << e.what() << "\n";
    return 2;
  }
}

// glint's MAVLink codec (autopilot/mavlink_codec) against an implementation that is not ours:
// node-mavlink 2.3.0 with mavlink-mappings 1.0.21-20250824-1 (the generated common.xml set), run
// as a child process through test/autopilot/node/mavlink_peer.mjs. Both codecs were written from
// the same specification by different people, so agreement on random values is evidence that each
// reads the specification the same way; every case is batched into one node run per direction.
//
// Covered: the message layouts (field order, offsets, CRC_EXTRA, lengths); our v2 frames read by
// node-mavlink; node-mavlink's v2 and v1 frames read by our Parser (values bit-exact, and the bytes
// compared with our own encoding of the same values); signed frames verified both ways, and a
// wrong key refused on both sides. Divergences of node-mavlink from the specification that the
// tests pin (so a change of either side shows): an all-zero payload is truncated to zero bytes
// (the specification keeps one), and its v1 frames carry the extension fields.
//
// Without node or test/autopilot/node/node_modules the tests skip: run scripts/setup.
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "autopilot/mavlink_codec.hpp"

extern char** environ;

namespace mav = glint::mavlink;
using nlohmann::json;

namespace {

const std::string kPeerDir = GLINT_MAVLINK_PEER_DIR;
const std::string kNode = GLINT_NODE_EXECUTABLE;
constexpr int kCasesPerType = 256;       // random value sets per message type and direction (≥ 200)
constexpr int kSignedCasesPerType = 32;  // signing adds no per-type logic: fewer suffice
constexpr uint64_t kSeed = 0x61696e74'6d61766cULL;
constexpr std::size_t kMaxReportedFailures = 10;  // details of the first few; the rest counted

// ---------------------------------------------------------------------------------------------
// The peer process.

std::string whyNoPeer() {
  if (kNode.empty() || access(kNode.c_str(), X_OK) != 0) return "node is not installed";
  if (access((kPeerDir + "/node_modules/node-mavlink/package.json").c_str(), R_OK) != 0)
    return "node-mavlink is not installed in " + kPeerDir + "/node_modules";
  return {};
}

#define GLINT_SKIP_WITHOUT_PEER()                                                        \
  do {                                                                                   \
    if (const std::string why = whyNoPeer(); !why.empty())                               \
      GTEST_SKIP() << why << " (run scripts/setup to install the conformance peer)";     \
  } while (0)

struct PeerOutput {
  std::vector<std::string> lines;
  std::string failure;  // empty: node ran and exited 0
  double seconds = 0;
};

// Runs mavlink_peer.mjs with `args` over `input` (one line each). stdin comes from a file and stderr
// goes to one, so neither side can block on a full pipe while the other waits.
PeerOutput runPeer(const std::vector<std::string>& args, const std::vector<std::string>& input) {
  PeerOutput result;
  const auto started = std::chrono::steady_clock::now();
  const std::string tmp = std::filesystem::temp_directory_path().string();
  std::string in_path = tmp + "/glint_mavlink_peer_in_XXXXXX";
  std::string err_path = tmp + "/glint_mavlink_peer_err_XXXXXX";
  const int in_fd = mkostemp(in_path.data(), O_CLOEXEC);
  const int err_fd = mkostemp(err_path.data(), O_CLOEXEC);
  int out_pipe[2] = {-1, -1};
  if (in_fd < 0 || err_fd < 0 || pipe2(out_pipe, O_CLOEXEC) != 0) {
    result.failure = std::string("cannot make the peer's files: ") + std::strerror(errno);
    return result;
  }
  {
    std::string text;
    for (const auto& line : input) text += line + '\n';
    std::size_t done = 0;
    while (done < text.size()) {
      const ssize_t n = write(in_fd, text.data() + done, text.size() - done);
      if (n <= 0) break;
      done += static_cast<std::size_t>(n);
    }
    close(in_fd);
  }
  const std::string script = kPeerDir + "/mavlink_peer.mjs";
  std::vector<std::string> argv_text{kNode, script};
  argv_text.insert(argv_text.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_text) argv.push_back(a.data());
  argv.push_back(nullptr);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, in_path.c_str(), O_RDONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, out_pipe[1], 1);
  posix_spawn_file_actions_adddup2(&actions, err_fd, 2);
  pid_t pid = -1;
  const int spawn_error = posix_spawn(&pid, kNode.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  close(out_pipe[1]);

  std::string out;
  if (spawn_error == 0) {
    char chunk[65536];
    ssize_t n = 0;
    while ((n = read(out_pipe[0], chunk, sizeof chunk)) > 0 || (n < 0 && errno == EINTR))
      if (n > 0) out.append(chunk, static_cast<std::size_t>(n));
    int status = 0;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
      std::ifstream err_file(err_path);
      std::stringstream err;
      err << err_file.rdbuf();
      result.failure = "node exited with status " + std::to_string(status) + ": " + err.str();
    }
  } else {
    result.failure = std::string("cannot start node: ") + std::strerror(spawn_error);
  }
  close(out_pipe[0]);
  close(err_fd);
  unlink(in_path.c_str());
  unlink(err_path.c_str());

  std::istringstream lines(out);
  for (std::string line; std::getline(lines, line);) result.lines.push_back(line);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return result;
}

// ---------------------------------------------------------------------------------------------
// Cases counted per message type and direction, printed as a table at the end of the run.

std::map<std::string, std::map<std::string, int>>& caseCounts() {
  static std::map<std::string, std::map<std::string, int>> counts;  // message -> direction -> cases
  return counts;
}

class CaseTable : public ::testing::Environment {
 public:
  void TearDown() override {
    auto& counts = caseCounts();
    if (counts.empty()) return;
    std::vector<std::string> directions;
    for (const auto& [message, by_direction] : counts)
      for (const auto& [direction, n] : by_direction)
        if (std::find(directions.begin(), directions.end(), direction) == directions.end())
          directions.push_back(direction);
    std::printf("\nMAVLink conformance cases against node-mavlink (message x direction):\n");
    std::printf("%-31s", "message");
    for (const auto& d : directions) std::printf(" %22s", d.c_str());
    std::printf("\n");
    std::map<std::string, int> totals;
    for (const auto& [message, by_direction] : counts) {
      std::printf("%-31s", message.c_str());
      for (const auto& d : directions) {
        const auto it = by_direction.find(d);
        if (it == by_direction.end()) {
          std::printf(" %22s", "-");
        } else {
          std::printf(" %22d", it->second);
          totals[d] += it->second;
        }
      }
      std::printf("\n");
    }
    std::printf("%-31s", "total");
    for (const auto& d : directions) std::printf(" %22d", totals[d]);
    std::printf("\n");
  }
};
[[maybe_unused]] const auto* const kCaseTable = ::testing::AddGlobalTestEnvironment(new CaseTable);

void countCases(const std::string& direction, const std::map<std::string, int>& per_message) {
  for (const auto& [message, n] : per_message) {
    caseCounts()[message][direction] += n;
    ::testing::Test::RecordProperty("cases." + direction + "." + message, n);
  }
}

// Reports the first few failing cases in detail and counts all of them.
class Failures {
 public:
  void add(const std::string& what) {
    if (++count_ <= kMaxReportedFailures) ADD_FAILURE() << what;
  }
  std::size_t count() const { return count_; }

 private:
  std::size_t count_ = 0;
};

// ---------------------------------------------------------------------------------------------
// Bytes, hex and text.

std::string toHex(const std::vector<uint8_t>& bytes) {
  static const char* digits = "0123456789abcdef";
  std::string s;
  for (uint8_t b : bytes) {
    s.push_back(digits[b >> 4]);
    s.push_back(digits[b & 0xF]);
  }
  return s;
}

std::optional<std::vector<uint8_t>> fromHex(const std::string& s) {
  if (s.size() % 2 != 0) return std::nullopt;
  std::vector<uint8_t> bytes;
  for (std::size_t k = 0; k < s.size(); k += 2) {
    unsigned value = 0;
    if (std::sscanf(s.c_str() + k, "%2x", &value) != 1) return std::nullopt;
    bytes.push_back(static_cast<uint8_t>(value));
  }
  return bytes;
}

template <std::size_t N> std::string keyHex(const std::array<uint8_t, N>& key) {
  return toHex(std::vector<uint8_t>(key.begin(), key.end()));
}

// char[] travels as a string whose code points are the bytes (the peer's convention), i.e. latin-1
// written as UTF-8 in JSON; the peer's strings are compared with ours in that form.
template <std::size_t N> std::string charArrayToUtf8(const std::array<char, N>& text) {
  std::string out;
  for (char c : text) {
    const auto b = static_cast<uint8_t>(c);
    if (b == 0) break;
    if (b < 0x80) {
      out.push_back(static_cast<char>(b));
    } else {
      out.push_back(static_cast<char>(0xC0 | (b >> 6)));
      out.push_back(static_cast<char>(0x80 | (b & 0x3F)));
    }
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// Visitors over a message's fields (Msg::fields, wire order).

template <class T> struct IsStdArray : std::false_type {};
template <class T, std::size_t N> struct IsStdArray<std::array<T, N>> : std::true_type {};

using Rng = std::mt19937_64;

// Finite floats only (NaN has no single value to compare); of every magnitude.
float randomFloat(Rng& rng) {
  static const float kSpecial[] = {0.0f, -0.0f, 1.0f, -1.0f,
                                   std::numeric_limits<float>::max(), std::numeric_limits<float>::lowest(),
                                   std::numeric_limits<float>::min(), -std::numeric_limits<float>::min(),
                                   std::numeric_limits<float>::denorm_min(), -std::numeric_limits<float>::denorm_min(),
                                   std::numeric_limits<float>::epsilon(), 3.14159265f};
  switch (rng() % 8) {
    case 0: return kSpecial[rng() % std::size(kSpecial)];
    case 1:
    case 2: {  // any bit pattern but Inf/NaN's exponent: subnormals to FLT_MAX, both signs
      uint32_t bits = 0;
      do bits = static_cast<uint32_t>(rng()); while (((bits >> 23) & 0xFF) == 0xFF);
      float f;
      std::memcpy(&f, &bits, sizeof f);
      return f;
    }
    case 3: return std::uniform_real_distribution<float>(-1.0f, 1.0f)(rng) *
                   std::pow(10.0f, static_cast<float>(static_cast<int>(rng() % 61) - 30));
    case 4: return static_cast<float>(static_cast<int>(rng() % 2001) - 1000);  // whole numbers (command params)
    default: return std::uniform_real_distribution<float>(-1000.0f, 1000.0f)(rng);  // physical ranges
  }
}

template <class T> T randomScalar(Rng& rng) {
  if constexpr (std::is_floating_point_v<T>) {
    return randomFloat(rng);
  } else {
    static_assert(std::is_integral_v<T>);
    const uint64_t pick = rng();
    switch (pick % 8) {
      case 0: return 0;
      case 1: return std::numeric_limits<T>::max();
      case 2: return std::numeric_limits<T>::min();
      case 3: return static_cast<T>((pick >> 8) & 0x7F);  // small: zero high bytes, truncation inside a field
      default: {
        const uint64_t bits = rng();
        T value;
        std::memcpy(&value, &bits, sizeof value);  // little-endian: the low bytes
        return value;
      }
    }
  }
}

struct Randomize {
  Rng& rng;
  template <class T> void operator()(const char*, T& value) { value = randomScalar<T>(rng); }
  template <std::size_t N> void operator()(const char*, std::array<char, N>& text) {
    text.fill('\0');
    const std::size_t pick = rng() % 8;
    const std::size_t length = pick == 0 ? 0 : pick == 1 ? N : rng() % (N + 1);  // empty and full text too
    for (std::size_t k = 0; k < length; ++k) text[k] = static_cast<char>(1 + rng() % 255);  // any byte but NUL
  }
  template <class T, std::size_t N> void operator()(const char*, std::array<T, N>& values) {
    for (T& v : values) v = randomScalar<T>(rng);
  }
};

// Zeroes the fields from index `from` on (wire order): trailing zeros, so v2 truncation happens.
struct ZeroFrom {
  std::size_t from;
  std::size_t index = 0;
  template <class T> void operator()(const char*, T& value) {
    if (index++ >= from) value = T{};
  }
};

// Zeroes the extension fields (those at or beyond the base length).
struct ZeroExtensions {
  std::size_t base_length;
  std::size_t offset = 0;
  template <class T> void operator()(const char*, T& value) {
    if (offset >= base_length) value = T{};
    offset += sizeof(T);
  }
};

struct CountFields {
  std::size_t n = 0;
  template <class T> void operator()(const char*, T&) { ++n; }
};

// What a random case was made of, to check truncation and zero payloads.
struct Shape {
  bool all_zero = false;
  bool trailing_zero = false;  // zeroed from some field on
};

template <class Msg> Msg randomMessage(Rng& rng, int case_index, Shape* shape) {
  Msg msg{};
  msg.fields(Randomize{rng});
  CountFields count;
  msg.fields(count);
  *shape = {};
  if (case_index == 0) {  // all zero: the smallest frame each side makes
    msg.fields(ZeroFrom{0});
    shape->all_zero = true;
  } else if (case_index % 3 == 1 && count.n > 1) {
    msg.fields(ZeroFrom{1 + static_cast<std::size_t>(rng() % (count.n - 1))});
    shape->trailing_zero = true;
  }
  return msg;
}

template <class Msg> bool payloadAllZero(const Msg& msg) {
  uint8_t payload[256] = {};
  mav::encodePayload(msg, payload);
  for (std::size_t k = 0; k < Msg::kLength; ++k)
    if (payload[k] != 0) return false;
  return true;
}

template <class T> json scalarToJson(T value) {
  if constexpr (std::is_same_v<T, uint64_t> || std::is_same_v<T, int64_t>) return std::to_string(value);
  else if constexpr (std::is_floating_point_v<T>) return static_cast<double>(value);  // exact; nlohmann keeps -0.0
  else return static_cast<int64_t>(value);
}

struct ToJson {
  json& out;
  template <class T> void operator()(const char* name, const T& value) { out[name] = scalarToJson(value); }
  template <std::size_t N> void operator()(const char* name, const std::array<char, N>& text) {
    out[name] = charArrayToUtf8(text);
  }
  template <class T, std::size_t N> void operator()(const char* name, const std::array<T, N>& values) {
    json a = json::array();
    for (const T& v : values) a.push_back(scalarToJson(v));
    out[name] = a;
  }
};

template <class Msg> json fieldsJson(Msg msg) {
  json out = json::object();
  msg.fields(ToJson{out});
  return out;
}

template <class T> std::string describe(T value) {
  char buf[64];
  if constexpr (std::is_floating_point_v<T>) {
    uint32_t bits;
    std::memcpy(&bits, &value, sizeof bits);
    std::snprintf(buf, sizeof buf, "%.9g (0x%08" PRIx32 ")", static_cast<double>(value), bits);
  } else if constexpr (std::is_signed_v<T>) {
    std::snprintf(buf, sizeof buf, "%lld", static_cast<long long>(value));
  } else {
    std::snprintf(buf, sizeof buf, "%llu", static_cast<unsigned long long>(value));
  }
  return buf;
}

// Compares our values with the peer's decoded JSON: integers bit-exact, floats by value (the JSON
// number of a float32 widened to a double is exact, but JSON has no -0: -0.0 arrives as 0), text
// as a string (node-mavlink stops at the first NUL, as we do).
struct CompareJson {
  const json& fields;
  std::string& diffs;
  std::size_t visited = 0;

  template <class T> bool same(const json& j, T ours, std::string* theirs) {
    *theirs = j.dump();
    if constexpr (std::is_same_v<T, uint64_t> || std::is_same_v<T, int64_t>) {
      if (!j.is_string()) return false;
      return j.get<std::string>() == std::to_string(ours);
    } else if constexpr (std::is_floating_point_v<T>) {
      if (!j.is_number()) return false;
      const double d = j.get<double>();
      const float f = static_cast<float>(d);
      return static_cast<double>(f) == d && f == ours;  // their value is a float32, and ours
    } else {
      if (!j.is_number_integer()) return false;
      return j.get<int64_t>() == static_cast<int64_t>(ours);
    }
  }
  void note(const char* name, const std::string& ours, const std::string& theirs) {
    diffs += std::string("  ") + name + ": ours " + ours + ", node-mavlink " + theirs + "\n";
  }
  const json* find(const char* name) {
    ++visited;
    const auto it = fields.find(name);
    if (it == fields.end()) {
      note(name, "present", "absent");
      return nullptr;
    }
    return &*it;
  }
  template <class T> void operator()(const char* name, const T& value) {
    const json* j = find(name);
    std::string theirs;
    if (j && !same(*j, value, &theirs)) note(name, describe(value), theirs);
  }
  template <std::size_t N> void operator()(const char* name, const std::array<char, N>& text) {
    const json* j = find(name);
    if (!j) return;
    const std::string ours = charArrayToUtf8(text);
    if (!j->is_string() || j->get<std::string>() != ours) note(name, json(ours).dump(), j->dump());
  }
  template <class T, std::size_t N> void operator()(const char* name, const std::array<T, N>& values) {
    const json* j = find(name);
    if (!j) return;
    if (!j->is_array() || j->size() != N) {
      note(name, std::to_string(N) + " elements", j->dump());
      return;
    }
    for (std::size_t k = 0; k < N; ++k) {
      std::string theirs;
      if (!same((*j)[k], values[k], &theirs))
        note((std::string(name) + "[" + std::to_string(k) + "]").c_str(), describe(values[k]), theirs);
    }
  }
};

template <class Msg> std::string compareWithJson(Msg msg, const json& fields) {
  std::string diffs;
  CompareJson compare{fields, diffs};
  msg.fields(compare);
  if (fields.is_object() && compare.visited != fields.size())
    diffs += "  node-mavlink has " + std::to_string(fields.size()) + " fields, ours " +
             std::to_string(compare.visited) + "\n";
  return diffs;
}

// A message's fields as raw bytes with their wire offsets: for bit-exact comparison of two structs.
struct FieldBytes {
  std::string name;
  std::size_t offset;
  std::string bytes;
  std::string text;
};

struct Flatten {
  std::vector<FieldBytes>& out;
  std::size_t offset = 0;
  template <class T> static std::string describeAll(const T& value) {
    if constexpr (IsStdArray<T>::value) {
      using E = typename T::value_type;
      if constexpr (std::is_same_v<E, char>) {
        return json(charArrayToUtf8(value)).dump();
      } else {
        std::string s = "[";
        for (const E& e : value) s += (s.size() > 1 ? ", " : "") + describe(e);
        return s + "]";
      }
    } else {
      return describe(value);
    }
  }
  template <class T> void operator()(const char* name, const T& value) {
    std::string bytes(sizeof(T), '\0');
    std::memcpy(bytes.data(), &value, sizeof(T));
    out.push_back({name, offset, bytes, describeAll(value)});
    offset += sizeof(T);
  }
};

template <class Msg> std::vector<FieldBytes> flatten(Msg msg) {
  std::vector<FieldBytes> out;
  msg.fields(Flatten{out});
  return out;
}

// Ours (decoded) against what was sent, bit for bit; with `base_only`, the extension fields are
// expected to be zero (a v1 frame has none).
template <class Msg> std::string compareBitExact(const Msg& decoded, const Msg& sent, bool base_only = false) {
  const auto got = flatten(decoded);
  const auto want = flatten(sent);
  std::string diffs;
  for (std::size_t k = 0; k < got.size(); ++k) {
    const bool extension = got[k].offset >= Msg::kBaseLength;
    if (base_only && extension) {
      if (got[k].bytes != std::string(got[k].bytes.size(), '\0'))
        diffs += "  " + got[k].name + " (extension): decoded " + got[k].text + ", expected zero in a v1 frame\n";
    } else if (got[k].bytes != want[k].bytes) {
      diffs += "  " + got[k].name + ": decoded " + got[k].text + ", sent " + want[k].text + "\n";
    }
  }
  return diffs;
}

// Our parser over one frame: the frames it handed on.
struct OurParser {
  std::vector<mav::Frame> frames;
  mav::Parser parser{[this](const mav::Frame& f) { frames.push_back(f); }};
  explicit OurParser(std::optional<mav::VerifyOptions> verify = std::nullopt) {
    if (verify) parser.enableVerification(*verify);
  }
  void feed(const std::vector<uint8_t>& bytes) { parser.feed(bytes.data(), bytes.size()); }
};

// A few senders with their own ids and sequence counters, so ids and the seq wrap are exercised.
struct Senders {
  struct Sender {
    mav::Encoder encoder;
    uint8_t next_seq = 0;
  };
  std::vector<Sender> all;
  Senders(Rng& rng, int n) {
    for (int k = 0; k < n; ++k)
      all.push_back({mav::Encoder(static_cast<uint8_t>(1 + rng() % 255), static_cast<uint8_t>(rng() % 256))});
  }
  Sender& pick(Rng& rng) { return all[rng() % all.size()]; }
};

json request(const char* name, uint8_t sysid, uint8_t compid, uint8_t seq, int version, json fields) {
  return json{{"name", name}, {"sysid", sysid}, {"compid", compid}, {"seq", seq}, {"version", version},
              {"fields", std::move(fields)}};
}

std::string frameDiffs(const mav::Frame& f, uint32_t msgid, uint8_t sysid, uint8_t compid, uint8_t seq, int version) {
  std::string diffs;
  auto expect = [&](const char* what, long long got, long long want) {
    if (got != want)
      diffs += std::string("  ") + what + ": " + std::to_string(got) + ", expected " + std::to_string(want) + "\n";
  };
  expect("msgid", f.msgid, msgid);
  expect("sysid", f.sysid, sysid);
  expect("compid", f.compid, compid);
  expect("seq", f.seq, seq);
  expect("version", f.version, version);
  return diffs;
}

json parsePeerLine(const std::string& line) {
  json j = json::parse(line, nullptr, /*allow_exceptions=*/false);
  return j.is_discarded() ? json{{"error", "not JSON: " + line}} : j;
}

// ---------------------------------------------------------------------------------------------
// Our structs and theirs describe the same messages (from common.xml): the same fields in the same
// wire order and offsets, the same CRC_EXTRA and lengths, the extensions where we put them.

template <class T> std::string typeName() {
  if constexpr (std::is_same_v<T, float>) return "float";
  else if constexpr (std::is_same_v<T, double>) return "double";
  else if constexpr (std::is_same_v<T, char>) return "char";
  else if constexpr (std::is_same_v<T, uint8_t>) return "uint8_t";
  else if constexpr (std::is_same_v<T, int8_t>) return "int8_t";
  else if constexpr (std::is_same_v<T, uint16_t>) return "uint16_t";
  else if constexpr (std::is_same_v<T, int16_t>) return "int16_t";
  else if constexpr (std::is_same_v<T, uint32_t>) return "uint32_t";
  else if constexpr (std::is_same_v<T, int32_t>) return "int32_t";
  else if constexpr (std::is_same_v<T, uint64_t>) return "uint64_t";
  else if constexpr (std::is_same_v<T, int64_t>) return "int64_t";
  else return "?";
}

struct Layout {
  json& fields;
  std::size_t base_length;
  std::size_t offset = 0;
  template <class T> void operator()(const char* name, const T&) {
    std::string type;
    std::size_t array_length = 0;
    if constexpr (IsStdArray<T>::value) {
      type = typeName<typename T::value_type>() + "[]";
      array_length = std::tuple_size_v<T>;
    } else {
      type = typeName<T>();
    }
    fields.push_back({{"name", name}, {"type", type}, {"offset", offset}, {"array_length", array_length},
                      {"extension", offset >= base_length}});
    offset += sizeof(T);
  }
};

}  // namespace

TEST(MavlinkConformance, MessageLayoutsMatchNodeMavlink) {
  GLINT_SKIP_WITHOUT_PEER();
  std::vector<std::string> names;
  std::vector<json> ours;
  mav::forEachMessageType([&](auto proto) {
    using Msg = decltype(proto);
    json fields = json::array();
    proto.fields(Layout{fields, Msg::kBaseLength});
    names.push_back(Msg::kName);
    ours.push_back({{"name", Msg::kName}, {"msgid", Msg::kId}, {"crc_extra", Msg::kCrcExtra},
                    {"payload_length", Msg::kLength}, {"fields", fields}});
  });
  const auto peer = runPeer({"layout"}, names);
  ASSERT_TRUE(peer.failure.empty()) << peer.failure;
  ASSERT_EQ(peer.lines.size(), names.size());
  for (std::size_t k = 0; k < names.size(); ++k) {
    json theirs = parsePeerLine(peer.lines[k]);
    // node-mavlink types HEARTBEAT.mavlink_version as the XML does ("uint8_t_mavlink_version", a
    // uint8_t whose value the generators fix); the wire type is uint8_t.
    for (auto& f : theirs["fields"])
      if (f["type"] == "uint8_t_mavlink_version") f["type"] = "uint8_t";
    EXPECT_EQ(theirs, ours[k]) << names[k] << "\n  node-mavlink: " << theirs.dump() << "\n  ours:         " << ours[k].dump();
  }
}

// (a) Our v2 frames of random values decode in node-mavlink to the same values.
TEST(MavlinkConformance, OurV2FramesDecodeInNodeMavlink) {
  GLINT_SKIP_WITHOUT_PEER();
  Rng rng(kSeed ^ 0x01);
  Senders senders(rng, 8);
  struct Case {
    std::string label;
    std::vector<uint8_t> frame;
    uint8_t sysid, compid, seq;
    std::function<std::string(const json&)> compare_fields;
  };
  std::vector<Case> cases;
  std::map<std::string, int> per_message, truncated;
  mav::forEachMessageType([&](auto proto) {
    using Msg = decltype(proto);
    for (int i = 0; i < kCasesPerType; ++i) {
      Shape shape;
      const Msg msg = randomMessage<Msg>(rng, i, &shape);
      auto& sender = senders.pick(rng);
      Case c{std::string(Msg::kName) + " case " + std::to_string(i), sender.encoder.encode(msg),
             sender.encoder.sysid(), sender.encoder.compid(), sender.next_seq++,
             [msg](const json& fields) { return compareWithJson(msg, fields); }};
      if (c.frame[1] < Msg::kLength) ++truncated[Msg::kName];
      cases.push_back(std::move(c));
      ++per_message[Msg::kName];
    }
  });
  std::vector<std::string> lines;
  for (const auto& c : cases) lines.push_back(toHex(c.frame));
  const auto peer = runPeer({"decode"}, lines);
  ASSERT_TRUE(peer.failure.empty()) << peer.failure;
  ASSERT_EQ(peer.lines.size(), cases.size());

  Failures failures;
  for (std::size_t k = 0; k < cases.size(); ++k) {
    const Case& c = cases[k];
    const json got = parsePeerLine(peer.lines[k]);
    std::string diffs;
    if (got.contains("error")) {
      diffs = "  node-mavlink: " + got["error"].dump() + "\n";
    } else {
      diffs = c.compare_fields(got["fields"]);
      // The header, read back: ids, seq, version, unsigned, and the truncated length as sent.
      auto expect = [&](const char* key, const json& want) {
        if (got.value(key, json()) != want)
          diffs += std::string("  ") + key + ": node-mavlink " + got.value(key, json()).dump() + ", sent " + want.dump() + "\n";
      };
      expect("sysid", c.sysid);
      expect("compid", c.compid);
      expect("seq", c.seq);
      expect("version", 2);
      expect("signed", false);
      expect("payload_length", c.frame[1]);
    }
    if (!diffs.empty()) failures.add(c.label + " (frame " + lines[k] + "):\n" + diffs);
  }
  EXPECT_EQ(failures.count(), 0u) << "of " << cases.size() << " frames";
  countCases("ours_v2->node", per_message);
  for (const auto& [name, n] : truncated) RecordProperty("truncated." + name, n);
  std::printf("[ node ] %zu frames decoded in %.2f s\n", cases.size(), peer.seconds);
}

// (a) node-mavlink's v2 frames of random values decode in our Parser to the same values, bit for
// bit; and they are the very bytes our Encoder makes of those values, but for one case: an
// all-zero payload, which node-mavlink truncates to zero bytes where the specification keeps the
// first byte ("the first byte of the payload is never truncated", serialization, payload
// truncation) and our Encoder does. Fields are compared, not bytes, for that case.
TEST(MavlinkConformance, NodeV2FramesDecodeInOurParser) {
  GLINT_SKIP_WITHOUT_PEER();
  Rng rng(kSeed ^ 0x02);
  Senders senders(rng, 8);
  struct Case {
    std::string label;
    std::vector<uint8_t> ours;  // our Encoder's frame of the same values, ids and seq
    bool all_zero;
    std::function<std::string(const mav::Frame&)> compare;
  };
  std::vector<Case> cases;
  std::vector<std::string> lines;
  std::map<std::string, int> per_message;
  mav::forEachMessageType([&](auto proto) {
    using Msg = decltype(proto);
    for (int i = 0; i < kCasesPerType; ++i) {
      Shape shape;
      const Msg msg = randomMessage<Msg>(rng, i, &shape);
      auto& sender = senders.pick(rng);
      const uint8_t sysid = sender.encoder.sysid(), compid = sender.encoder.compid(), seq = sender.next_seq++;
      lines.push_back(request(Msg::kName, sysid, compid, seq, 2, fieldsJson(msg)).dump());
      cases.push_back({std::string(Msg::kName) + " case " + std::to_string(i), sender.encoder.encode(msg),
                       payloadAllZero(msg), [msg, sysid, compid, seq](const mav::Frame& f) {
                         return frameDiffs(f, Msg::kId, sysid, compid, seq, 2) + compareBitExact(f.as<Msg>(), msg);
                       }});
      ++per_message[Msg::kName];
    }
  });
  const auto peer = runPeer({"encode"}, lines);
  ASSERT_TRUE(peer.failure.empty()) << peer.failure;
  ASSERT_EQ(peer.lines.size(), cases.size());

  Failures failures;
  std::size_t same_bytes = 0, zero_payload_frames = 0;
  for (std::size_t k = 0; k < cases.size(); ++k) {
    const Case& c = cases[k];
    const auto frame = fromHex(peer.lines[k]);
    if (!frame) {
      failures.add(c.label + ": node-mavlink did not encode: " + peer.lines[k]);
      continue;
    }
    OurParser ours;
    ours.feed(*frame);
    std::string diffs;
    if (ours.frames.size() != 1) {
      diffs = "  our parser handed on " + std::to_string(ours.frames.size()) + " frames (crc errors " +
              std::to_string(ours.parser.counts().crc_errors) + ")\n";
    } else {
      diffs = c.compare(ours.frames[0]);
    }
    if (*frame == c.ours) {
      ++same_bytes;
    } else if (c.all_zero && (*frame)[1] == 0 && c.ours[1] == 1) {
      ++zero_payload_frames;  // the one known divergence (see above)
    } else {
      diffs += "  bytes differ from our encoding " + toHex(c.ours) + "\n";
    }
    if (!diffs.empty()) failures.add(c.label + " (node-mavlink frame " + peer.lines[k] + "):\n" + diffs);
  }
  EXPECT_EQ(failures.count(), 0u) << "of " << cases.size() << " frames";
  EXPECT_EQ(same_bytes + zero_payload_frames, cases.size());

  // The same frames back to back as one stream in random pieces (a link's reads): every one found,
  // in order, nothing skipped, the zero-length payloads included.
  OurParser stream;
  std::vector<uint8_t> all;
  for (const auto& line : peer.lines)
    if (const auto frame = fromHex(line)) all.insert(all.end(), frame->begin(), frame->end());
  for (std::size_t at = 0; at < all.size();) {
    const std::size_t piece = std::min<std::size_t>(all.size() - at, 1 + rng() % 300);
    stream.parser.feed(all.data() + at, piece);
    at += piece;
  }
  stream.parser.flush();
  ASSERT_EQ(stream.frames.size(), cases.size());
  EXPECT_EQ(stream.parser.counts().bytes_skipped, 0u);
  EXPECT_EQ(stream.parser.counts().crc_errors, 0u);
  std::size_t stream_failures = 0;
  for (std::size_t k = 0; k < cases.size(); ++k)
    if (!cases[k].compare(stream.frames[k]).empty() && ++stream_failures <= kMaxReportedFailures)
      ADD_FAILURE() << cases[k].label << " differs when read from the stream";
  EXPECT_EQ(stream_failures, 0u);
  countCases("node_v2->ours", per_message);
  RecordProperty("byte_identical_frames", static_cast<int>(same_bytes));
  RecordProperty("all_zero_payload_frames", static_cast<int>(zero_payload_frames));
  std::printf("[ node ] %zu frames encoded in %.2f s: %zu byte-identical to ours, %zu all-zero payloads "
              "(node-mavlink 0 bytes, ours 1)\n",
              cases.size(), peer.seconds, same_bytes, zero_payload_frames);
}

// (a) node-mavlink's v1 frames (message ids < 256) decode in our Parser: the base fields as sent,
// the extensions zero (a v1 sender has none to send). node-mavlink writes v1 frames with the
// extension fields' bytes too (the full length, here zeros): the specification's v1 frame ends at
// the base fields. Our reader takes what the frame carries, so the values agree either way; the
// bytes are compared up to the base length.
TEST(MavlinkConformance, NodeV1FramesDecodeInOurParser) {
  GLINT_SKIP_WITHOUT_PEER();
  Rng rng(kSeed ^ 0x03);
  Senders senders(rng, 8);
  struct Case {
    std::string label;
    std::vector<uint8_t> ours;  // our encodeV1 of the same values
    std::size_t base_length, length;
    std::function<std::string(const mav::Frame&)> compare;
  };
  std::vector<Case> cases;
  std::vector<std::string> lines;
  std::map<std::string, int> per_message;
  mav::forEachMessageType([&](auto proto) {
    using Msg = decltype(proto);
    if constexpr (Msg::kId < 256) {
      for (int i = 0; i < kCasesPerType; ++i) {
        Shape shape;
        Msg msg = randomMessage<Msg>(rng, i, &shape);
        msg.fields(ZeroExtensions{Msg::kBaseLength});
        auto& sender = senders.pick(rng);
        const uint8_t sysid = sender.encoder.sysid(), compid = sender.encoder.compid(), seq = sender.next_seq++;
        lines.push_back(request(Msg::kName, sysid, compid, seq, 1, fieldsJson(msg)).dump());
        cases.push_back({std::string(Msg::kName) + " v1 case " + std::to_string(i), sender.encoder.encodeV1(msg),
                         Msg::kBaseLength, Msg::kLength, [msg, sysid, compid, seq](const mav::Frame& f) {
                           return frameDiffs(f, Msg::kId, sysid, compid, seq, 1) +
                                  compareBitExact(f.as<Msg>(), msg, /*base_only=*/true);
                         }});
        ++per_message[Msg::kName];
      }
    }
  });
  const auto peer = runPeer({"encode"}, lines);
  ASSERT_TRUE(peer.failure.empty()) << peer.failure;
  ASSERT_EQ(peer.lines.size(), cases.size());

  Failures failures;
  std::size_t with_extension_bytes = 0;
  for (std::size_t k = 0; k < cases.size(); ++k) {
    const Case& c = cases[k];
    const auto frame = fromHex(peer.lines[k]);
    if (!frame || frame->size() < 8) {
      failures.add(c.label + ": node-mavlink did not encode: " + peer.lines[k]);
      continue;
    }
    OurParser ours;
    ours.feed(*frame);
    std::string diffs;
    if (ours.frames.size() != 1) {
      diffs = "  our parser handed on " + std::to_string(ours.frames.size()) + " frames (crc errors " +
              std::to_string(ours.parser.counts().crc_errors) + ")\n";
    } else {
      diffs = c.compare(ours.frames[0]);
    }
    const std::size_t length = (*frame)[1];
    if (length == c.length && c.length != c.base_length) ++with_extension_bytes;
    if (length != c.base_length && length != c.length) diffs += "  payload length " + std::to_string(length) + "\n";
    // magic, seq, ids, msgid and the base fields: the bytes our v1 frame has (its length byte aside).
    const std::size_t common = 6 + c.base_length;
    if (frame->size() < common || (*frame)[0] != c.ours[0] ||
        !std::equal(frame->begin() + 2, frame->begin() + static_cast<std::ptrdiff_t>(common), c.ours.begin() + 2))
      diffs += "  header or base fields differ from our v1 frame " + toHex(c.ours) + "\n";
    if (length == c.base_length && *frame != c.ours) diffs += "  bytes differ from our v1 frame " + toHex(c.ours) + "\n";
    if (!diffs.empty()) failures.add(c.label + " (node-mavlink frame " + peer.lines[k] + "):\n" + diffs);
  }
  EXPECT_EQ(failures.count(), 0u) << "of " << cases.size() << " frames";
  countCases("node_v1->ours", per_message);
  RecordProperty("v1_frames_with_extension_bytes", static_cast<int>(with_extension_bytes));
  std::printf("[ node ] %zu v1 frames encoded in %.2f s; %zu of them carry the extension fields' bytes\n",
              cases.size(), peer.seconds, with_extension_bytes);
}

// The v1 divergence pinned: node-mavlink puts extension values in a v1 frame (length = the full
// message, not the base). Our Parser reads what such a frame carries (as the reference C library's
// decoders do: they copy min(len, message length) bytes whatever the version) and the base
// fields are never disturbed by it.
TEST(MavlinkConformance, NodeV1FramesCarryExtensionsAndWeReadThem) {
  GLINT_SKIP_WITHOUT_PEER();
  Rng rng(kSeed ^ 0x04);
  std::vector<std::string> lines;
  std::vector<std::function<std::string(const std::vector<uint8_t>&)>> checks;
  mav::forEachMessageType([&](auto proto) {
    using Msg = decltype(proto);
    if constexpr (Msg::kId < 256 && Msg::kLength > Msg::kBaseLength) {
      for (int i = 0; i < 16; ++i) {
        Shape shape;
        const Msg msg = randomMessage<Msg>(rng, 2 + 3 * i, &shape);  // no zeroed tail: extensions set
        lines.push_back(request(Msg::kName, 1, 1, 0, 1, fieldsJson(msg)).dump());
        checks.push_back([msg](const std::vector<uint8_t>& frame) {
          std::string diffs;
          if (frame[1] != Msg::kLength)
            diffs += "  v1 payload length " + std::to_string(frame[1]) + ", node-mavlink 2.3.0 sends " +
                     std::to_string(Msg::kLength) + " (the full message)\n";
          OurParser ours;
          ours.feed(frame);
          if (ours.frames.size() != 1) return diffs + "  our parser refused it\n";
          return diffs + compareBitExact(ours.frames[0].as<Msg>(), msg);
        });
      }
    }
  });
  const auto peer = runPeer({"encode"}, lines);
  ASSERT_TRUE(peer.failure.empty()) << peer.failure;
  ASSERT_EQ(peer.lines.size(), lines.size());
  Failures failures;
  for (std::size_t k = 0; k < lines.size(); ++k) {
    const auto frame = fromHex(peer.lines[k]);
    const std::string diffs = frame && frame->size() > 8 ? checks[k](*frame) : "  not encoded\n";
    if (!diffs.empty()) failures.add(lines[k] + " -> " + peer.lines[k] + ":\n" + diffs);
  }
  EXPECT_EQ(failures.count(), 0u);
}

// The zero-payload divergence pinned, on its own: all-zero ATTITUDE from node-mavlink has a
// zero-byte payload, ours keeps one byte; each side reads the other's as all zero.
TEST(MavlinkConformance, AllZeroPayloadTruncationDiffersButDecodesAlike) {
  GLINT_SKIP_WITHOUT_PEER();
  mav::Encoder encoder(9, 8);
  const auto ours = encoder.encode(mav::Attitude{});
  ASSERT_EQ(ours[1], 1);  // the specification's rule: the first payload byte is kept
  const auto encoded = runPeer({"encode"}, {request("ATTITUDE", 9, 8, 0, 2, json::object()).dump()});
  ASSERT_TRUE(encoded.failure.empty()) << encoded.failure;
  ASSERT_EQ(encoded.lines.size(), 1u);
  const auto theirs = fromHex(encoded.lines[0]);
  ASSERT_TRUE(theirs.has_value());
  EXPECT_EQ((*theirs)[1], 0) << "node-mavlink's all-zero payload: " << encoded.lines[0];
  OurParser parser;
  parser.feed(*theirs);
  ASSERT_EQ(parser.frames.size(), 1u);
  EXPECT_EQ(compareBitExact(parser.frames[0].as<mav::Attitude>(), mav::Attitude{}), "");

  const auto decoded = runPeer({"decode"}, {toHex(ours)});
  ASSERT_TRUE(decoded.failure.empty()) << decoded.failure;
  ASSERT_EQ(decoded.lines.size(), 1u);
  const json got = parsePeerLine(decoded.lines[0]);
  ASSERT_FALSE(got.contains("error")) << got.dump();
  EXPECT_EQ(compareWithJson(mav::Attitude{}, got["fields"]), "");
  EXPECT_EQ(got["payload_length"], 1);
}

// (c) Our signed frames verify in node-mavlink with the same key (and the link id and timestamp
// read back); with another key, none does.
TEST(MavlinkConformance, OurSignedFramesVerifyInNodeMavlink) {
  GLINT_SKIP_WITHOUT_PEER();
  Rng rng(kSeed ^ 0x05);
  mav::SigningKey key{}, wrong_key{};
  for (auto& b : key) b = static_cast<uint8_t>(rng());
  wrong_key = key;
  wrong_key[rng() % wrong_key.size()] ^= static_cast<uint8_t>(1u << (rng() % 8));  // one bit off
  uint64_t clock_10us = rng() % (1ull << 40);  // somewhere in the first ~350 years of the 48-bit clock
  struct Case {
    std::string label;
    std::vector<uint8_t> frame;
    uint8_t sysid, compid, seq, link_id;
    uint64_t timestamp_10us;
    std::function<std::string(const json&)> compare_fields;
  };
  std::vector<Case> cases;
  std::map<std::string, int> per_message;
  mav::forEachMessageType([&](auto proto) {
    using Msg = decltype(proto);
    for (int i = 0; i < kSignedCasesPerType; ++i) {
      Shape shape;
      const Msg msg = randomMessage<Msg>(rng, i, &shape);
      const auto sysid = static_cast<uint8_t>(1 + rng() % 255), compid = static_cast<uint8_t>(rng() % 256);
      const auto link_id = static_cast<uint8_t>(rng() % 256);
      mav::Encoder encoder(sysid, compid);
      encoder.enableSigning({key, link_id});
      clock_10us += 1 + rng() % 100'000;  // a fresh encoder each case: any clock is the next timestamp
      if (i % 4 == 0) clock_10us -= clock_10us % 100;  // whole ms too (node-mavlink's own signing unit)
      const uint64_t ts = clock_10us;
      encoder.setSigningClock([ts] { return ts; });
      cases.push_back({std::string(Msg::kName) + " signed case " + std::to_string(i), encoder.encode(msg), sysid,
                       compid, 0, link_id, ts, [msg](const json& fields) { return compareWithJson(msg, fields); }});
      ++per_message[Msg::kName];
    }
  });
  std::vector<std::string> lines;
  for (const auto& c : cases) lines.push_back(toHex(c.frame));
  const auto right = runPeer({"decode", "--key", keyHex(key)}, lines);
  ASSERT_TRUE(right.failure.empty()) << right.failure;
  ASSERT_EQ(right.lines.size(), cases.size());
  const auto wrong = runPeer({"decode", "--key", keyHex(wrong_key)}, lines);
  ASSERT_TRUE(wrong.failure.empty()) << wrong.failure;
  ASSERT_EQ(wrong.lines.size(), cases.size());

  Failures failures;
  std::size_t verified = 0, refused_with_wrong_key = 0;
  for (std::size_t k = 0; k < cases.size(); ++k) {
    const Case& c = cases[k];
    const json got = parsePeerLine(right.lines[k]);
    const json got_wrong = parsePeerLine(wrong.lines[k]);
    std::string diffs;
    if (got.contains("error")) {
      diffs = "  node-mavlink: " + got["error"].dump() + "\n";
    } else {
      diffs = c.compare_fields(got["fields"]);
      auto expect = [&](const char* key_name, const json& want) {
        if (got.value(key_name, json()) != want)
          diffs += std::string("  ") + key_name + ": node-mavlink " + got.value(key_name, json()).dump() +
                   ", sent " + want.dump() + "\n";
      };
      expect("sysid", c.sysid);
      expect("compid", c.compid);
      expect("seq", c.seq);
      expect("signed", true);
      expect("signature_ok", true);
      expect("link_id", c.link_id);
      expect("timestamp", std::to_string(c.timestamp_10us));
      if (got.value("signature_ok", json()) == true) ++verified;
    }
    if (got_wrong.value("signature_ok", json()) == false) {
      ++refused_with_wrong_key;
    } else {
      diffs += "  with a wrong key node-mavlink says signature_ok " + got_wrong.value("signature_ok", json()).dump() + "\n";
    }
    if (!diffs.empty()) failures.add(c.label + " (frame " + lines[k] + "):\n" + diffs);
  }
  EXPECT_EQ(failures.count(), 0u) << "of " << cases.size() << " frames";
  EXPECT_EQ(verified, cases.size());
  EXPECT_EQ(refused_with_wrong_key, cases.size());
  countCases("ours_signed->node", per_message);
  std::printf("[ node ] %zu signed frames: %zu verified with the key, %zu refused with a wrong key (%.2f s)\n",
              cases.size(), verified, refused_with_wrong_key, right.seconds + wrong.seconds);
}

// (c) node-mavlink's signed frames verify in our Parser (values, link id and timestamp as sent);
// with another key our Parser refuses every one of them as a bad signature.
TEST(MavlinkConformance, NodeSignedFramesVerifyInOurParser) {
  GLINT_SKIP_WITHOUT_PEER();
  Rng rng(kSeed ^ 0x06);
  mav::SigningKey key{}, wrong_key{};
  for (auto& b : key) b = static_cast<uint8_t>(rng());
  wrong_key = key;
  wrong_key[rng() % wrong_key.size()] ^= static_cast<uint8_t>(1u << (rng() % 8));
  uint64_t clock_10us = rng() % (1ull << 40);
  struct Case {
    std::string label;
    uint8_t link_id;
    uint64_t timestamp_10us;
    std::function<std::string(const mav::Frame&)> compare;
  };
  std::vector<Case> cases;
  std::vector<std::string> lines;
  std::map<std::string, int> per_message;
  mav::forEachMessageType([&](auto proto) {
    using Msg = decltype(proto);
    for (int i = 0; i < kSignedCasesPerType; ++i) {
      Shape shape;
      const Msg msg = randomMessage<Msg>(rng, i, &shape);
      const auto sysid = static_cast<uint8_t>(1 + rng() % 255), compid = static_cast<uint8_t>(rng() % 256);
      const auto seq = static_cast<uint8_t>(rng() % 256), link_id = static_cast<uint8_t>(rng() % 256);
      // Rising across all frames, so every (sysid, compid, link) stream advances: no replay refusals.
      clock_10us += 1 + rng() % 100'000;
      if (i % 4 == 0) clock_10us += 100 - clock_10us % 100;  // whole ms: node-mavlink's sign() alone
      json r = request(Msg::kName, sysid, compid, seq, 2, fieldsJson(msg));
      r["sign"] = {{"key", keyHex(key)}, {"link_id", link_id}, {"timestamp", std::to_string(clock_10us)}};
      lines.push_back(r.dump());
      cases.push_back({std::string(Msg::kName) + " signed case " + std::to_string(i), link_id, clock_10us,
                       [msg, sysid, compid, seq](const mav::Frame& f) {
                         return frameDiffs(f, Msg::kId, sysid, compid, seq, 2) + compareBitExact(f.as<Msg>(), msg);
                       }});
      ++per_message[Msg::kName];
    }
  });
  const auto peer = runPeer({"encode"}, lines);
  ASSERT_TRUE(peer.failure.empty()) << peer.failure;
  ASSERT_EQ(peer.lines.size(), cases.size());

  OurParser verifier(mav::VerifyOptions{key, /*require_signed=*/true, {}});
  OurParser wrong(mav::VerifyOptions{wrong_key, /*require_signed=*/true, {}});
  Failures failures;
  for (std::size_t k = 0; k < cases.size(); ++k) {
    const Case& c = cases[k];
    const auto frame = fromHex(peer.lines[k]);
    if (!frame) {
      failures.add(c.label + ": node-mavlink did not encode: " + peer.lines[k]);
      continue;
    }
    const std::size_t before = verifier.frames.size();
    verifier.feed(*frame);
    wrong.feed(*frame);
    std::string diffs;
    if (verifier.frames.size() != before + 1) {
      const auto& n = verifier.parser.counts();
      diffs = "  our parser refused it (signature failures " + std::to_string(n.signature_failures) + ", replayed " +
              std::to_string(n.replayed) + ", crc errors " + std::to_string(n.crc_errors) + ")\n";
    } else {
      const mav::Frame& f = verifier.frames.back();
      diffs = c.compare(f);
      if (!f.is_signed) diffs += "  not marked signed\n";
      if (f.link_id != c.link_id)
        diffs += "  link id " + std::to_string(f.link_id) + ", sent " + std::to_string(c.link_id) + "\n";
      if (f.sign_timestamp != c.timestamp_10us)
        diffs += "  timestamp " + std::to_string(f.sign_timestamp) + ", sent " + std::to_string(c.timestamp_10us) + "\n";
    }
    if (!diffs.empty()) failures.add(c.label + " (node-mavlink frame " + peer.lines[k] + "):\n" + diffs);
  }
  EXPECT_EQ(failures.count(), 0u) << "of " << cases.size() << " frames";
  EXPECT_EQ(verifier.parser.counts().signature_failures, 0u);
  EXPECT_EQ(wrong.frames.size(), 0u) << "frames accepted with a wrong key";
  EXPECT_EQ(wrong.parser.counts().signature_failures, cases.size());
  countCases("node_signed->ours", per_message);
  std::printf("[ node ] %zu signed frames: %zu verified by our parser, %" PRIu64 " refused with a wrong key (%.2f s)\n",
              cases.size(), verifier.frames.size(), wrong.parser.counts().signature_failures, peer.seconds);
}

// Every live process type under a flood of hostile messages over udpm, inside a private network
// namespace: at least 10^5 messages on the channels it subscribes to — random bytes, the right
// fingerprint followed by garbage, truncations, inflated array counts, absurd values (NaN, inf,
// 1e308), far-future, INT64_MAX and negative times — mixed with valid ones so that it keeps
// working. Checked: it stays alive, its heartbeat never falls silent for more than 2 s, its peak
// resident memory (VmHWM) stays bounded, it keeps publishing and all it publishes is finite and
// plausible (positions within 10 km, speeds within 100 m/s), and SIGINT sent during
// the flood stops it within 1 s. The figures are printed (messages, peak RSS, longest heartbeat
// gap, stop time) and recorded as test properties.
#include <gtest/gtest.h>

#include <glint/agent_state_t.hpp>
#include <glint/blob_observation_t.hpp>
#include <glint/formation_t.hpp>
#include <glint/odometry_t.hpp>
#include <glint/relative_poses_t.hpp>
#include <glint/status_t.hpp>
#include <glint/truth_t.hpp>
#include <glint/uwb_range_t.hpp>
#include <glint/velocity_cmd_t.hpp>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <mutex>
#include <ostream>
#include <random>
#include <thread>

#include "process_harness.hpp"
#include "runtime/bus.hpp"
#include "sanity/carried_range.hpp"

using glint::runtime::LcmBus;
using glint::testing::Child;
using glint::testing::InNamespace;
using namespace std::chrono_literals;
using Bytes = std::vector<uint8_t>;

namespace {

constexpr int64_t kMessages = 100000;
constexpr double kMaxHeartbeatGapS = 2.0;
constexpr double kMaxPeakRssMb = 256.0;
constexpr double kMaxStopS = 1.0;

template <class Msg>
Bytes encode(const Msg& m) {
  Bytes b(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}

// A valid message of the channel at message time utime, with n array elements (where the type
// has an array); the fuzzer finds the count's offset by encoding it with n and n + 1 elements.
using Maker = std::function<Bytes(int64_t utime, int n)>;

struct Channel {
  std::string name;
  Maker make;
  std::size_t count_offset = 0;  // 0: no array count
};

std::size_t findCountOffset(const Maker& make) {
  const Bytes a = make(1000000, 2), b = make(1000000, 3);
  if (a.size() == b.size()) return 0;
  for (std::size_t k = 8; k < a.size() && k < b.size(); ++k)
    if (a[k] != b[k]) return k >= 3 ? k - 3 : 0;  // the last byte of the big-endian int32 count
  return 0;
}

glint::uwb_range_t range(int64_t utime, int a, int b, double r) {
  glint::uwb_range_t m{};
  m.utime = utime;
  m.sender_id = -1;
  m.initiator_id = a;
  m.responder_id = b;
  m.range_m = r;
  return m;
}

glint::odometry_t odometry(int64_t utime, int id) {
  glint::odometry_t o{};
  o.utime = utime;
  o.sender_id = id;
  o.vel_mps[0] = 0.1;
  o.vel_mps[1] = -0.05;
  o.height_m = 1.0;
  o.yaw_rad = 0.2;
  return o;
}

Maker odometryMaker(int id) {
  return [id](int64_t t, int) { return encode(odometry(t, id)); };
}

Maker rangeMaker() {
  return [](int64_t t, int) { return encode(range(t, 0, 1 + static_cast<int>(t / 1000) % 3, 3.0)); };
}

Maker agentStateMaker(int id) {
  return [id](int64_t t, int n) {
    glint::agent_state_t s{};
    s.utime = t;
    s.sender_id = id;
    s.vel_mps[0] = 0.1 * id;
    s.vel_mps[1] = 0.05;
    s.height_m = 1.0 + 0.1 * id;
    for (int k = 0; k < n; ++k) s.ranges.push_back(*glint::sanity::carry(range(t - 1000 * k, id, (id + 1 + k) % 4, 2.0 + k), t));
    s.num_ranges = static_cast<int32_t>(s.ranges.size());
    return encode(s);
  };
}

Maker formationMaker() {
  return [](int64_t t, int n) {
    glint::formation_t f{};
    f.utime = t;
    f.sender_id = -1;
    f.leader_id = 0;
    for (int k = 0; k < n; ++k) {
      f.agent_id.push_back(k);
      f.offset_m.push_back({2.0 * k, 0.0, 0.0});
    }
    f.num_agents = n;
    return encode(f);
  };
}

Maker relativePosesMaker(int observer) {
  return [observer](int64_t t, int n) {
    glint::relative_poses_t r{};
    r.utime = t;
    r.sender_id = observer;
    for (int k = 0; k < n; ++k) {
      glint::relative_pose_t p{};
      p.utime = t;
      p.sender_id = observer;
      p.target_id = k == observer ? n : k;
      p.source = glint::relative_pose_t::SOURCE_FUSED;
      p.valid = true;
      p.position_m[0] = 2.0 * (k + 1);
      p.position_m[1] = 0.5;
      p.yaw_rad = 0.1;
      for (int d = 0; d < 4; ++d) p.covariance[5 * d] = 0.01;
      p.num_measurements = 50;
      p.sources = glint::relative_pose_t::SOURCE_BIT_UWB;
      r.poses.push_back(p);
    }
    r.num_poses = n;
    return encode(r);
  };
}

Maker truthMaker() {
  return [](int64_t t, int n) {
    glint::truth_t m{};
    m.utime = t;
    m.sender_id = -1;
    for (int k = 0; k < n; ++k) {
      m.agent_id.push_back(k);
      m.position_m.push_back({1.5 * k, 0.3 * k, 1.0});
      m.vel_mps.push_back({0.0, 0.0, 0.0});
      m.yaw_rad.push_back(0.1 * k);
      m.frame_yaw_rad.push_back(0.0);
    }
    m.num_agents = n;
    return encode(m);
  };
}

Maker velocityMaker(int id) {
  return [id](int64_t t, int) {
    glint::velocity_cmd_t c{};
    c.utime = t;
    c.sender_id = id;
    c.target_id = id;
    c.mode = glint::velocity_cmd_t::MODE_VELOCITY;
    c.vel_mps[0] = 0.1;
    return encode(c);
  };
}

// What the fuzzer sends. kMalformed: random bytes and truncations (and valid messages), which the
// decoder refuses outright; kHostile adds what gets past a fingerprint check: the right
// fingerprint then garbage, inflated array counts, absurd doubles (NaN, inf, 1e308, 1e20) and
// poisoned times (INT64_MAX, INT64_MIN, far future, negative).
enum class Flood { kMalformed, kHostile };

// The hostile stream: message k's kind cycles, its content is drawn from a seeded generator.
class Fuzzer {
 public:
  Fuzzer(std::vector<Channel> channels, Flood flood) : channels_(std::move(channels)), flood_(flood) {
    for (auto& c : channels_) c.count_offset = findCountOffset(c.make);
  }

  // The next message: its channel and bytes.
  std::pair<const std::string*, Bytes> next() {
    const Channel& c = channels_[k_ % channels_.size()];
    static const int kMalformedKinds[] = {0, 2, 6};
    const uint64_t step = k_ / channels_.size();
    const int kind = flood_ == Flood::kHostile ? static_cast<int>(step % 8) : kMalformedKinds[step % 3];
    ++k_;
    valid_utime_ += 2000;
    Bytes b = c.make(valid_utime_, 2);
    switch (kind) {
      case 0:  // random bytes
        b.resize(uniform(0, 300));
        for (auto& x : b) x = static_cast<uint8_t>(rng_());
        break;
      case 1: {  // the right fingerprint, then garbage
        b.resize(8 + uniform(0, 300));
        for (std::size_t i = 8; i < b.size(); ++i) b[i] = static_cast<uint8_t>(rng_());
        break;
      }
      case 2:  // truncated
        b.resize(uniform(0, b.size() - 1));
        break;
      case 3: {  // an inflated array count (else an inflated int32 somewhere)
        static const uint32_t kCounts[] = {0x20000000u, 0x7fffffffu, 20000000u, 0xffffffffu, 0x80000000u, 65536u};
        const std::size_t off = c.count_offset ? c.count_offset : 8 + uniform(0, b.size() - 12);
        putBe32(&b[off], kCounts[uniform(0, 5)]);
        break;
      }
      case 4: {  // absurd doubles anywhere in the payload
        static const double kValues[] = {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                                         -std::numeric_limits<double>::infinity(), 1.7e308, -1e20, 1e20, 4.9e-324};
        for (int n = 0; n < 3 && b.size() >= 24; ++n) {
          uint64_t bits;
          std::memcpy(&bits, &kValues[uniform(0, 6)], 8);
          putBe64(&b[16 + uniform(0, b.size() - 24)], bits);
        }
        break;
      }
      case 5: {  // a poisoned time: far future, INT64_MAX, INT64_MIN, negative, zero
        static const int64_t kTimes[] = {std::numeric_limits<int64_t>::max(), std::numeric_limits<int64_t>::min(),
                                         int64_t{4102444800000000}, -1, 0, int64_t{1} << 62};
        putBe64(&b[8], static_cast<uint64_t>(kTimes[uniform(0, 5)]));
        break;
      }
      default:  // 6, 7: valid, so that the process keeps working under the flood
        break;
    }
    return {&c.name, std::move(b)};
  }

 private:
  std::size_t uniform(std::size_t lo, std::size_t hi) {
    return hi <= lo ? lo : lo + static_cast<std::size_t>(rng_() % (hi - lo + 1));
  }
  static void putBe32(uint8_t* p, uint32_t v) {
    for (int i = 3; i >= 0; --i, v >>= 8) p[i] = static_cast<uint8_t>(v);
  }
  static void putBe64(uint8_t* p, uint64_t v) {
    for (int i = 7; i >= 0; --i, v >>= 8) p[i] = static_cast<uint8_t>(v);
  }

  std::vector<Channel> channels_;
  Flood flood_;
  std::mt19937_64 rng_{20251215};
  uint64_t k_ = 0;
  int64_t valid_utime_ = 1000000;
};

bool finite(double v) { return std::isfinite(v); }
template <class T, std::size_t N>
bool finite(const T (&a)[N]) {
  for (T v : a)
    if (!std::isfinite(v)) return false;
  return true;
}
bool finite(const std::vector<double>& a) {
  for (double v : a)
    if (!std::isfinite(v)) return false;
  return true;
}
bool finite(const glint::uwb_range_t& m) { return finite(m.range_m); }
bool finite(const glint::carried_range_t&) { return true; }  // integers only
bool finite(const glint::odometry_t& m) {
  return finite(m.vel_mps) && finite(m.height_m) && finite(m.roll_rad) && finite(m.pitch_rad) && finite(m.yaw_rad) &&
         finite(m.yaw_rate_radps);
}
bool finite(const glint::agent_state_t& m) {
  bool ok = finite(m.vel_mps) && finite(m.height_m) && finite(m.yaw_rad) && finite(m.yaw_rate_radps);
  for (const auto& r : m.ranges) ok = ok && finite(r);
  return ok;
}
bool finite(const glint::relative_poses_t& m) {
  bool ok = true;
  for (const auto& p : m.poses)
    ok = ok && finite(p.position_m) && finite(p.yaw_rad) && finite(p.covariance) && finite(p.cost) &&
         finite(p.heading_margin) && finite(p.age_s);
  return ok;
}
bool finite(const glint::velocity_cmd_t& m) { return finite(m.vel_mps) && finite(m.yaw_rate_radps); }
bool finite(const glint::blob_observation_t& m) {
  bool ok = finite(m.height_m) && finite(m.roll_rad) && finite(m.pitch_rad);
  for (const auto& b : m.blobs) ok = ok && finite(b.row_px) && finite(b.col_px) && finite(b.extent_v_px) && finite(b.extent_h_px);
  return ok;
}
bool finite(const glint::truth_t& m) {
  bool ok = true;
  for (const auto& p : m.position_m) ok = ok && finite(p);
  for (const auto& v : m.vel_mps) ok = ok && finite(v);
  for (double y : m.yaw_rad) ok = ok && finite(y);
  return ok;
}
bool finite(const glint::formation_t& m) {
  bool ok = true;
  for (const auto& o : m.offset_m) ok = ok && finite(o);
  return ok;
}
bool finite(const glint::status_t& m) {
  return finite(m.uptime_s) && finite(m.receive_rate_hz) && finite(m.publish_rate_hz);
}

// Absurd but finite: beyond anything a small swarm flies (positions within 10 km, speeds and
// commands within 100 m/s).
template <class Msg>
bool plausible(const Msg&) { return true; }
template <class T>
bool small(const T (&v)[3], double limit) { return std::hypot(v[0], v[1], v[2]) <= limit; }
bool plausible(const glint::relative_poses_t& m) {
  for (const auto& p : m.poses)
    if (p.valid && !small(p.position_m, 1e4)) return false;
  return true;
}
bool plausible(const glint::velocity_cmd_t& m) { return small(m.vel_mps, 100.0); }
bool plausible(const glint::agent_state_t& m) { return small(m.vel_mps, 100.0) && std::abs(m.height_m) <= 1e4; }
bool plausible(const glint::odometry_t& m) { return small(m.vel_mps, 100.0) && std::abs(m.height_m) <= 1e4; }
bool plausible(const glint::truth_t& m) {
  for (const auto& p : m.position_m)
    if (p.size() == 3 && std::hypot(p[0], p[1], p[2]) > 1e4) return false;
  return true;
}

double peakRssMb(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  return -1.0;
}

// What the test hears from the process under fuzz: its heartbeats (wall-clock gaps) and every
// message it publishes on the watched channels (non-finite ones counted).
class Listener {
 public:
  explicit Listener(std::string status_channel) : bus_(glint::testing::kTestLcmUrl) {
    bus_.subscribe<glint::status_t>(status_channel, [this](const glint::status_t& s, const std::string&) {
      std::lock_guard<std::mutex> lock(mutex_);
      const auto now = std::chrono::steady_clock::now();
      if (beats_ > 0) max_gap_s_ = std::max(max_gap_s_, std::chrono::duration<double>(now - last_beat_).count());
      last_beat_ = now;
      ++beats_;
      last_ = s;
      if (!finite(s)) ++non_finite_;
    }, 100);
  }
  template <class Msg>
  void watch(const std::string& regex) {
    bus_.subscribe<Msg>(regex, [this](const Msg& m, const std::string&) {
      std::lock_guard<std::mutex> lock(mutex_);
      ++outputs_;
      if (!finite(m)) ++non_finite_;
      else if (!plausible(m)) ++absurd_;
    }, 10000);
  }
  void start() {
    thread_ = std::thread([this] {
      while (!stop_) bus_.spinOnce(20);
    });
  }
  void stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  ~Listener() { stop(); }

  int beats() {
    std::lock_guard<std::mutex> lock(mutex_);
    return beats_;
  }
  // The longest gap between heartbeats, counting the silence since the last one.
  double maxGapS() {
    std::lock_guard<std::mutex> lock(mutex_);
    const double since = std::chrono::duration<double>(std::chrono::steady_clock::now() - last_beat_).count();
    return std::max(max_gap_s_, beats_ > 0 ? since : 0.0);
  }
  glint::status_t last() {
    std::lock_guard<std::mutex> lock(mutex_);
    return last_;
  }
  int64_t outputs() {
    std::lock_guard<std::mutex> lock(mutex_);
    return outputs_;
  }
  int64_t nonFinite() {
    std::lock_guard<std::mutex> lock(mutex_);
    return non_finite_;
  }
  int64_t absurd() {
    std::lock_guard<std::mutex> lock(mutex_);
    return absurd_;
  }

 private:
  LcmBus bus_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::mutex mutex_;
  int beats_ = 0;
  double max_gap_s_ = 0.0;
  std::chrono::steady_clock::time_point last_beat_;
  glint::status_t last_{};
  int64_t outputs_ = 0, non_finite_ = 0, absurd_ = 0;
};

struct Target {
  std::string label;
  std::vector<std::string> argv;  // argv[0]: the binary's name
  std::string status_channel;
  std::function<std::vector<Channel>()> channels;
  std::function<void(Listener&)> watch;
};

// gtest prints a parameter it cannot print as its bytes: the label says it all.
void PrintTo(const Target& t, std::ostream* os) { *os << t.label; }

class FuzzProcess : public InNamespace, public ::testing::WithParamInterface<Target> {
 protected:
  void fuzz(Flood kind);
};

TEST_P(FuzzProcess, MalformedFlood) { fuzz(Flood::kMalformed); }

// Well-formed messages carrying inflated counts (once a resize to the count before the bytes were
// known: GBs per message, SIGSEGV), absurd values and INT64_MAX / far-future / negative times
// (once a stall): every process type stays alive, heartbeats on time and publishes nothing absurd.
TEST_P(FuzzProcess, HostileFlood) {
  fuzz(Flood::kHostile);
}

void FuzzProcess::fuzz(Flood kind) {
  const Target& t = GetParam();
  std::vector<std::string> argv = t.argv;
  argv[0] = glint::testing::binDir() + "/" + argv[0];
  argv.insert(argv.end(), {"--lcm-url", glint::testing::kTestLcmUrl, "--log-level", "warn"});

  Listener listener(t.status_channel);
  t.watch(listener);
  listener.start();
  Child child(argv, logPath("fuzz_" + t.label));
  const auto up_deadline = std::chrono::steady_clock::now() + 10s;
  while (listener.beats() < 1 && std::chrono::steady_clock::now() < up_deadline) std::this_thread::sleep_for(20ms);
  ASSERT_GE(listener.beats(), 1) << t.label << " never sent a heartbeat\n" << child.output();

  // The flood, paced at about 25000 messages a second (4 s for 10^5), on another thread so that
  // SIGINT can be sent while it goes on.
  LcmBus publisher(glint::testing::kTestLcmUrl);
  Fuzzer fuzzer(t.channels(), kind);
  std::atomic<int64_t> sent{0};
  std::atomic<bool> stop_flood{false};
  std::thread flood([&] {
    const auto start = std::chrono::steady_clock::now();
    while (!stop_flood) {
      auto [channel, bytes] = fuzzer.next();
      publisher.publishBytes(*channel, bytes.data(), static_cast<uint32_t>(bytes.size()));
      const int64_t n = ++sent;
      if (n % 250 == 0) std::this_thread::sleep_until(start + std::chrono::microseconds(n * 40));
    }
  });
  const auto flood_start = std::chrono::steady_clock::now();
  bool died = false;
  while (sent < kMessages) {
    std::this_thread::sleep_for(50ms);
    if (!child.alive()) {
      died = true;
      break;
    }
  }
  const double flood_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - flood_start).count();
  const double peak_mb = died ? -1.0 : peakRssMb(child.pid());
  const double max_gap_s = listener.maxGapS();
  const glint::status_t status = listener.last();

  // SIGINT while the flood goes on.
  const auto stop_start = std::chrono::steady_clock::now();
  if (!died) child.signal(SIGINT);
  const int code = died ? child.waitExit(0ms) : child.waitExit(2000ms);
  const double stop_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - stop_start).count();
  stop_flood = true;
  flood.join();
  std::this_thread::sleep_for(100ms);
  listener.stop();

  std::printf("[fuzz %s] %-16s sent %lld in %.1f s; it received %lld, decode errors %lld, rejected %lld, dropped %lld; "
              "published %lld checked (%lld non-finite, %lld absurd); peak RSS %.1f MB; longest heartbeat gap %.2f s; "
              "SIGINT -> exit %d in %.3f s\n",
              kind == Flood::kHostile ? "hostile" : "malformed", t.label.c_str(), static_cast<long long>(sent.load()), flood_s,
              static_cast<long long>(status.messages_received), static_cast<long long>(status.decode_errors),
              static_cast<long long>(status.rejected_inputs), static_cast<long long>(status.dropped),
              static_cast<long long>(listener.outputs()), static_cast<long long>(listener.nonFinite()),
              static_cast<long long>(listener.absurd()), peak_mb,
              max_gap_s, code, stop_s);
  RecordProperty("messages_sent", std::to_string(sent.load()));
  RecordProperty("peak_rss_mb", std::to_string(peak_mb));
  RecordProperty("max_heartbeat_gap_s", std::to_string(max_gap_s));
  RecordProperty("sigint_exit_s", std::to_string(stop_s));

  ASSERT_FALSE(died) << t.label << " died under the flood (" << child.describeExit() << ")\n" << child.output();
  EXPECT_GE(sent.load(), kMessages);
  EXPECT_GT(status.decode_errors + status.rejected_inputs, 0) << "the flood never reached " << t.label;
  EXPECT_LE(max_gap_s, kMaxHeartbeatGapS) << t.label << "'s heartbeat fell silent under the flood";
  EXPECT_GT(peak_mb, 0.0);
  EXPECT_LE(peak_mb, kMaxPeakRssMb) << t.label << "'s memory grew under the flood";
  EXPECT_EQ(listener.nonFinite(), 0) << t.label << " published non-finite values";
  EXPECT_EQ(listener.absurd(), 0) << t.label << " published absurd values";
  EXPECT_GT(listener.outputs(), 0) << t.label << " published nothing under the flood";
  EXPECT_EQ(code, 0) << t.label << " did not exit 0 after SIGINT\n" << child.output();
  EXPECT_LE(stop_s, kMaxStopS) << t.label << " took too long to stop on SIGINT";
}

std::vector<Target> targets() {
  std::vector<Target> v;
  v.push_back({"estimator", {"glint-estimator", "--id", "0"}, "STATUS_ESTIMATOR_0",
               [] {
                 return std::vector<Channel>{{"AGENT_STATE_0", agentStateMaker(0)},
                                             {"AGENT_STATE_1", agentStateMaker(1)},
                                             {"AGENT_STATE_2", agentStateMaker(2)}};
               },
               [](Listener& l) { l.watch<glint::relative_poses_t>("REL_POSE_0"); }});
  v.push_back({"controller", {"glint-controller", "--id", "1"}, "STATUS_CONTROLLER_1",
               [] {
                 return std::vector<Channel>{{"FORMATION", formationMaker()},
                                             {"REL_POSE_1", relativePosesMaker(1)},
                                             {"ODOM_1", odometryMaker(1)}};
               },
               [](Listener& l) { l.watch<glint::velocity_cmd_t>("CMD_VEL_1"); }});
  v.push_back({"agent", {"glint-agent", "--id", "1"}, "STATUS_AGENT_1",
               [] { return std::vector<Channel>{{"ODOM_1", odometryMaker(1)}, {"UWB_RANGE", rangeMaker()}}; },
               [](Listener& l) { l.watch<glint::agent_state_t>("AGENT_STATE_1"); }});
  v.push_back({"sim_agent_camera",
               {"glint-sim-agent", "--id", "0", "--camera", "--scenario", "reflection-indoor"},
               "STATUS_AGENT_0",
               [] {
                 return std::vector<Channel>{{"TRUTH", truthMaker()}, {"ODOM_0", odometryMaker(0)},
                                             {"UWB_RANGE", rangeMaker()}};
               },
               [](Listener& l) {
                 l.watch<glint::agent_state_t>("AGENT_STATE_0");
                 l.watch<glint::blob_observation_t>("BLOBS_0");
               }});
  v.push_back({"sim", {"glint-sim", "--duration", "600"}, "STATUS_SIM_ALL",
               [] {
                 return std::vector<Channel>{{"CMD_VEL_0", velocityMaker(0)}, {"CMD_VEL_1", velocityMaker(1)},
                                             {"CMD_VEL_2", velocityMaker(2)}};
               },
               [](Listener& l) {
                 l.watch<glint::truth_t>("TRUTH");
                 l.watch<glint::odometry_t>("ODOM_[0-9]+");
                 l.watch<glint::uwb_range_t>("UWB_RANGE");
                 l.watch<glint::formation_t>("FORMATION");
               }});
  return v;
}

INSTANTIATE_TEST_SUITE_P(EveryLiveProcess, FuzzProcess, ::testing::ValuesIn(targets()),
                         [](const ::testing::TestParamInfo<Target>& info) { return info.param.label; });

}  // namespace

// The simulator's emulated LinkTrack radios (sim/emulated_linktrack.hpp, sim/linktrack_pty.hpp):
// their bytes parse back (the uwb room's LinkTrackParser) to the world's ranges, to the mm and the
// ms; a second process opens and reads the pseudo-terminal; a full terminal drops whole frames and
// never blocks; the devices scenario.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <poll.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

#include "sim/emulated_linktrack.hpp"
#include "sim/linktrack_pty.hpp"
#include "sim/scenario.hpp"
#include "sim/world.hpp"

namespace {

using glint::linktrack::LinkTrackFrame;
using glint::linktrack::LinkTrackParser;
using glint::sim::EmulatedLinkTrack;
using glint::sim::RangeEvent;

glint::sim::Scenario devicesScenario() {
  return glint::sim::loadScenario(std::string(GLINT_SOURCE_DIR) + "/config/scenarios/devices.yaml");
}

std::vector<uint8_t> drain(EmulatedLinkTrack& radio) {
  std::vector<uint8_t> bytes(radio.queued().begin(), radio.queued().end());
  radio.consumed(bytes.size());
  return bytes;
}

}  // namespace

TEST(EmulatedLinkTrack, DevicesScenarioIsMavlinkWithLinkTracks) {
  const auto s = devicesScenario();
  EXPECT_EQ(s.name, "devices");
  EXPECT_EQ(s.uwb.device, "linktrack");
  EXPECT_TRUE(s.autopilot.enabled);
  EXPECT_EQ(s.seed, 7u);
  const auto m = glint::sim::loadScenario(std::string(GLINT_SOURCE_DIR) + "/config/scenarios/mavlink.yaml");
  EXPECT_TRUE(m.uwb.device.empty());
  ASSERT_EQ(s.numAgents(), m.numAgents());
  for (int i = 0; i < s.numAgents(); ++i) EXPECT_EQ(s.agents[i].position_m, m.agents[i].position_m);
  EXPECT_THROW(glint::sim::parseScenario("agents: [{id: 0, position_m: [0, 0, 1]}]\nformation: {offsets_m: [[0, 0, 0]]}\n"
                                         "uwb: {device: dw1000}\n"),
               glint::sim::ScenarioError);
}

// Every exchange of 20 s of the devices scenario's world, through both ends' radios and the
// parser: each aircraft's stream holds exactly its exchanges, in order, each with its own id, the
// other end as the one node, the distance to the mm (int24 mm, rounded) and the time to the ms
// (system time = sim time in ms: the world ranges on whole ms), NLOS outliers' first path 10 dB down.
TEST(EmulatedLinkTrack, BytesParseBackToTheWorldsRanges) {
  auto scenario = devicesScenario();
  scenario.duration_s = 20.0;
  glint::sim::World world(scenario, 0);
  const int n = world.numAgents();
  std::vector<EmulatedLinkTrack> radios;
  for (int id = 0; id < n; ++id) radios.emplace_back(id, 1 << 20);
  std::vector<std::vector<RangeEvent>> expected(static_cast<std::size_t>(n));
  int nlos = 0;
  std::vector<std::vector<LinkTrackFrame>> parsed(static_cast<std::size_t>(n));
  std::vector<std::unique_ptr<LinkTrackParser>> parsers;
  for (int id = 0; id < n; ++id)
    parsers.push_back(std::make_unique<LinkTrackParser>([&parsed, id](const LinkTrackFrame& f) { parsed[id].push_back(f); }));
  while (!world.done()) {
    for (const auto& r : world.step(0.002).ranges) {
      nlos += r.nlos;
      for (const int id : {r.id_a, r.id_b}) {
        ASSERT_TRUE(radios[id].onRange(r));
        expected[id].push_back(r);
      }
    }
    for (int id = 0; id < n; ++id) {
      const auto bytes = drain(radios[id]);
      // Feed in awkward pieces: the parser resynchronises on nothing here.
      for (std::size_t k = 0; k < bytes.size(); k += 37) parsers[id]->feed(bytes.data() + k, std::min<std::size_t>(37, bytes.size() - k));
    }
  }
  EXPECT_GT(nlos, 50);  // 3 % of 5000 exchanges
  std::size_t total = 0;
  for (int id = 0; id < n; ++id) {
    parsers[id]->flush();
    const auto& c = parsers[id]->counts();
    EXPECT_EQ(c.bytes_skipped, 0u);
    EXPECT_EQ(c.checksum_failures + c.length_errors + c.cut_short, 0u);
    ASSERT_EQ(parsed[id].size(), expected[id].size()) << "aircraft " << id;
    EXPECT_EQ(radios[id].counters().frames, expected[id].size()) << "a third aircraft's radio hears nothing";
    EXPECT_EQ(radios[id].counters().frames_written, expected[id].size());
    EXPECT_EQ(radios[id].counters().dropped, 0u);
    for (std::size_t k = 0; k < parsed[id].size(); ++k) {
      const LinkTrackFrame& f = parsed[id][k];
      const RangeEvent& r = expected[id][k];
      EXPECT_EQ(f.type, glint::linktrack::FrameType::kNodeFrame2);
      EXPECT_EQ(f.role, glint::linktrack::role::kTag);
      EXPECT_EQ(f.id, id);
      EXPECT_EQ(static_cast<int64_t>(f.system_time_ms) * 1000, r.utime) << "the ms is the sim's";
      ASSERT_EQ(f.nodes.size(), 1u);
      EXPECT_EQ(f.nodes[0].id, id == r.id_a ? r.id_b : r.id_a);
      EXPECT_EQ(std::lround(f.nodes[0].distance_m * 1000.0), std::lround(r.range_m * 1000.0));
      EXPECT_LE(std::abs(f.nodes[0].distance_m - r.range_m), 0.0005 + 1e-12);
      EXPECT_EQ(f.nodes[0].rx_rssi_dbm, -80.0);
      EXPECT_EQ(f.nodes[0].fp_rssi_dbm, r.nlos ? -92.0 : -82.0);
    }
    total += parsed[id].size();
  }
  EXPECT_EQ(total, 2u * 5000u);  // 250 Hz x 20 s, each heard by both ends
}

TEST(EmulatedLinkTrack, SystemTimeWrapsAtTwoToThe32Ms) {
  EXPECT_EQ(glint::sim::linktrackSystemTimeMs(0), 0u);
  EXPECT_EQ(glint::sim::linktrackSystemTimeMs(4'000), 4u);
  EXPECT_EQ(glint::sim::linktrackSystemTimeMs(4'999), 4u);
  EXPECT_EQ(glint::sim::linktrackSystemTimeMs((int64_t{1} << 32) * 1000 + 7'000), 7u);
  RangeEvent r{12'000, 1, 3, 2.5};
  EXPECT_THROW(glint::sim::linktrackFrame(r, 2), std::invalid_argument);
  EXPECT_EQ(glint::sim::linktrackPtyFile("/runs/x", 3), "/runs/x/linktrack_3.pty");
}

// A second process opens the terminal by the path the simulator names and reads the frames the
// radio writes; the terminal is raw: bytes that a cooked terminal would translate or swallow
// (CR 0x0d, XON/XOFF 0x11/0x13, ^C 0x03, ^D 0x04) arrive as they were written.
TEST(LinkTrackPty, ASecondProcessOpensAndReadsIt) {
  glint::sim::LinkTrackPty pty;
  ASSERT_EQ(pty.slavePath().rfind("/dev/pts/", 0), 0u) << pty.slavePath();
  EmulatedLinkTrack radio(0);
  std::vector<RangeEvent> sent;
  for (int k = 0; k < 200; ++k) {
    // Distances whose mm bytes hit the control characters.
    RangeEvent r{int64_t{4000} * (k + 1), 0, 1 + k % 3, (0x0d + 0x1100 * (k % 5) + 0x13 * (k % 7) + 0x03 * k) * 1e-3};
    r.nlos = k % 11 == 0;
    sent.push_back(r);
    radio.onRange(r);
  }
  const std::size_t total_bytes = radio.queued().size();
  int result_pipe[2];
  ASSERT_EQ(::pipe(result_pipe), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {  // the driver: open the named terminal, read until every byte came or 5 s
    ::close(result_pipe[0]);
    const int fd = ::open(pty.slavePath().c_str(), O_RDONLY | O_NOCTTY);
    if (fd < 0) ::_exit(10);
    std::vector<uint8_t> got;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    while (got.size() < total_bytes && std::chrono::steady_clock::now() < deadline) {
      pollfd p{fd, POLLIN, 0};
      if (::poll(&p, 1, 100) <= 0) continue;
      uint8_t buf[4096];
      const ssize_t n = ::read(fd, buf, sizeof(buf));
      if (n > 0) got.insert(got.end(), buf, buf + n);
    }
    std::size_t off = 0;
    while (off < got.size()) {
      const ssize_t w = ::write(result_pipe[1], got.data() + off, got.size() - off);
      if (w <= 0) ::_exit(11);
      off += static_cast<std::size_t>(w);
    }
    ::_exit(0);
  }
  ::close(result_pipe[1]);
  ::usleep(100'000);  // the reader opens the slave while the simulator holds it too
  while (!radio.queued().empty()) {
    pty.flush(radio);
    ::usleep(1000);
  }
  std::vector<uint8_t> got;
  uint8_t buf[4096];
  ssize_t n;
  while ((n = ::read(result_pipe[0], buf, sizeof(buf))) > 0) got.insert(got.end(), buf, buf + n);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 0);
  ASSERT_EQ(got.size(), total_bytes);
  std::vector<LinkTrackFrame> frames;
  LinkTrackParser parser([&](const LinkTrackFrame& f) { frames.push_back(f); });
  parser.feed(got);
  parser.flush();
  ASSERT_EQ(frames.size(), sent.size());
  for (std::size_t k = 0; k < sent.size(); ++k) {
    EXPECT_EQ(frames[k].system_time_ms * int64_t{1000}, sent[k].utime);
    EXPECT_EQ(std::lround(frames[k].nodes.at(0).distance_m * 1000), std::lround(sent[k].range_m * 1000));
    EXPECT_EQ(frames[k].nodes[0].id, sent[k].id_b);
  }
  EXPECT_EQ(radio.counters().frames_written, sent.size());
}

// Nobody reads: the terminal fills, the writes return at once, the radio's bounded queue drops
// whole frames and counts them; a reader that comes later gets only whole frames.
TEST(LinkTrackPty, AFullTerminalDropsWholeFramesAndNeverBlocks) {
  glint::sim::LinkTrackPty pty;
  EmulatedLinkTrack radio(2, 8 * 1024);
  const auto start = std::chrono::steady_clock::now();
  int64_t t = 0;
  for (int k = 0; k < 20000; ++k) {
    radio.onRange(RangeEvent{t += 4000, 2, k % 5 == 2 ? 0 : k % 5, 1.0 + 1e-3 * (k % 1000)});
    if (k % 10 == 0) pty.flush(radio);
  }
  pty.flush(radio);
  const double took_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_LT(took_s, 5.0);
  const auto& c = radio.counters();
  EXPECT_EQ(c.frames, 20000u);
  EXPECT_GT(c.dropped, 10000u);
  EXPECT_GT(c.bytes_written, 0u);
  // Now a reader: open, read what the terminal holds; then the queue's rest.
  const int fd = ::open(pty.slavePath().c_str(), O_RDONLY | O_NOCTTY | O_NONBLOCK);
  ASSERT_GE(fd, 0);
  std::vector<uint8_t> got;
  uint8_t buf[4096];
  for (int idle = 0; idle < 50;) {
    pty.flush(radio);
    const ssize_t n = ::read(fd, buf, sizeof(buf));
    if (n > 0) {
      got.insert(got.end(), buf, buf + n);
      idle = 0;
    } else {
      ++idle;
      ::usleep(2000);
    }
  }
  ::close(fd);
  EXPECT_TRUE(radio.queued().empty());
  EXPECT_EQ(got.size(), radio.counters().bytes_written);
  std::size_t frames = 0;
  LinkTrackParser parser([&](const LinkTrackFrame&) { ++frames; });
  parser.feed(got);
  parser.flush();
  EXPECT_EQ(parser.counts().bytes_skipped, 0u) << "only whole frames reach the terminal";
  EXPECT_EQ(frames, c.frames - c.dropped);
  EXPECT_EQ(frames, radio.counters().frames_written);
}

// The file that names the terminal is written whole (a reader never sees half a path).
TEST(LinkTrackPty, NamesItsTerminalInAFile) {
  const auto dir = std::filesystem::temp_directory_path() / ("glint-pty-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  glint::sim::LinkTrackPty pty;
  const std::string file = glint::sim::linktrackPtyFile(dir.string(), 4);
  glint::sim::writeFileAtomically(file, pty.slavePath() + "\n");
  std::ifstream in(file);
  std::string path;
  ASSERT_TRUE(std::getline(in, path));
  EXPECT_EQ(path, pty.slavePath());
  EXPECT_FALSE(std::filesystem::exists(file + ".tmp"));
  std::filesystem::remove_all(dir);
}

// The Nooploop LinkTrack UWB module's serial protocol (NLink): the two ranging frames glint reads,
// NodeFrame2 (0x55 0x04) and NodeFrame3 (0x55 0x05), decoded and encoded (the simulator's emulated
// LinkTrack and the tests), and a resynchronising stream parser. Plain C++, no LCM. Written from
// the vendor's documentation and public parsers' layouts; uwb/README.md gives every byte offset
// with its source and where the sources disagree.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

namespace glint::linktrack {

inline constexpr uint8_t kFrameHeader = 0x55;  // every LinkTrack frame's first byte

// The function mark (second byte) of the frames that are decoded.
enum class FrameType : uint8_t { kNodeFrame2 = 0x04, kNodeFrame3 = 0x05 };
const char* frameTypeName(FrameType type);

// Role byte values (the vendor's enumeration); any other value is reported as it is.
namespace role {
inline constexpr uint8_t kNode = 0, kAnchor = 1, kTag = 2, kConsole = 3, kDtMaster = 4, kDtSlave = 5, kMonitor = 6;
}

// The byte layouts (offsets from the frame's first byte; multi-byte fields little-endian).
namespace layout {
inline constexpr std::size_t kLengthOffset = 2;       // u16: the whole frame's length, header to checksum
inline constexpr std::size_t kRoleOffset = 4, kIdOffset = 5;
inline constexpr std::size_t kChecksumBytes = 1;      // last byte: sum of all before it, mod 256
inline constexpr std::size_t kMaxNodes = 255;         // the node count is one byte

namespace nf2 {
inline constexpr std::size_t kSystemTimeOffset = 6;   // u32 ms
inline constexpr std::size_t kEopOffset = 10;         // 3 x u8, m x 100 (not decoded)
inline constexpr std::size_t kPositionOffset = 13;    // 3 x int24, m x 1000
inline constexpr std::size_t kVelocityOffset = 22;    // 3 x int24, m/s x 10000
inline constexpr std::size_t kLocalTimeOffset = 102;  // u32 ms
inline constexpr std::size_t kVoltageOffset = 116;    // u16, V x 1000
inline constexpr std::size_t kCountOffset = 118;      // u8: valid nodes
inline constexpr std::size_t kFixedBytes = 119;       // before the first node block
inline constexpr std::size_t kNodeBytes = 13;         // role, id, int24 dis, fp, rx, u32 time, 2 reserved
inline constexpr std::size_t kNodeTimeOffset = 7;     // in a node block: u32 ms
}  // namespace nf2

namespace nf3 {
inline constexpr std::size_t kLocalTimeOffset = 6;    // u32 ms (note: before the system time here)
inline constexpr std::size_t kSystemTimeOffset = 10;  // u32 ms
inline constexpr std::size_t kVoltageOffset = 18;     // u16, V x 1000
inline constexpr std::size_t kCountOffset = 20;       // u8: valid nodes
inline constexpr std::size_t kFixedBytes = 21;
inline constexpr std::size_t kNodeBytes = 7;          // role, id, int24 dis, fp, rx (no time)
}  // namespace nf3

// In a node block (both frames).
inline constexpr std::size_t kNodeRoleOffset = 0, kNodeIdOffset = 1, kNodeDistanceOffset = 2;
inline constexpr std::size_t kNodeFpRssiOffset = 5, kNodeRxRssiOffset = 6;

inline constexpr std::size_t kNf2MinBytes = nf2::kFixedBytes + kChecksumBytes;                             // 120
inline constexpr std::size_t kNf2MaxBytes = kNf2MinBytes + kMaxNodes * nf2::kNodeBytes;                    // 3435
inline constexpr std::size_t kNf3MinBytes = nf3::kFixedBytes + kChecksumBytes;                             // 22
inline constexpr std::size_t kNf3MaxBytes = kNf3MinBytes + kMaxNodes * nf3::kNodeBytes;                    // 1807
// Another function mark: the longest stated length the parser waits for (larger is garbage).
inline constexpr std::size_t kMaxOtherFrameBytes = 4096;
inline constexpr std::size_t kMinOtherFrameBytes = 5;  // header, mark, length, checksum
}  // namespace layout

inline constexpr int32_t kInt24Min = -8'388'608, kInt24Max = 8'388'607;

// One remote node's block: the range to it and its signal levels.
struct LinkTrackNode {
  uint8_t role = 0;
  uint8_t id = 0;
  double distance_m = 0.0;     // signed int24 mm / 1000: may be <= 0 (reported, not refused here)
  double fp_rssi_dbm = 0.0;    // first-path level: u8 / -2, in [-127.5, 0]
  double rx_rssi_dbm = 0.0;    // received level: u8 / -2, in [-127.5, 0]
  uint32_t system_time_ms = 0; // NodeFrame2 only (the node block's u32); 0 in a NodeFrame3
  bool operator==(const LinkTrackNode& o) const;
};

struct LinkTrackFrame {
  FrameType type = FrameType::kNodeFrame2;
  uint8_t role = 0;             // the module's own role and id
  uint8_t id = 0;
  uint32_t system_time_ms = 0;  // the network's (synchronised) time
  uint32_t local_time_ms = 0;   // the module's own clock
  double supply_voltage_v = 0.0;
  // NodeFrame2 only (zero in a NodeFrame3): the module's own solved position and velocity.
  std::array<double, 3> position_m{};
  std::array<double, 3> velocity_m_s{};
  std::vector<LinkTrackNode> nodes;
  bool operator==(const LinkTrackFrame& o) const;
};

// A distance the driver may use as a range: finite and 0 < d <= 1000 m (sanity::bounds::kRangeM).
// The parser hands on every distance the module sent; refusing is the driver's business.
bool distanceWithinBounds(double distance_m);

// The frame's bytes. Throws std::invalid_argument for what the format cannot carry: more than 255
// nodes, a distance or position outside int24 after scaling, a signal level outside [-127.5, 0]
// dBm, a voltage outside [0, 65.535] V, anything not finite. Values are rounded to the format's
// steps (1 mm, 0.5 dB, 0.1 mm/s, 1 mV). Fields glint does not decode (IMU, angles, quaternion,
// precision, reserved) are written as zeros.
std::vector<uint8_t> encodeNodeFrame2(const LinkTrackFrame& frame);
std::vector<uint8_t> encodeNodeFrame3(const LinkTrackFrame& frame);
std::vector<uint8_t> encodeFrame(const LinkTrackFrame& frame);  // by frame.type

// One whole frame in `bytes` (exactly `length` bytes): true and `out` filled if it is a good
// NodeFrame2/3 (header, mark, length consistent with the node count, checksum).
bool decodeFrame(const uint8_t* bytes, std::size_t length, LinkTrackFrame& out);

// What the parser saw, totals. After flush(): bytes == frame_bytes + other_bytes + bytes_skipped.
struct LinkTrackCounts {
  uint64_t bytes = 0;              // fed
  uint64_t frames = 0;             // good NodeFrame2/3 handed on
  uint64_t node_frame2 = 0, node_frame3 = 0;
  uint64_t ranges = 0;             // node blocks in those frames
  uint64_t checksum_failures = 0;  // a NodeFrame2/3 whose lengths agreed but whose checksum failed
  uint64_t length_errors = 0;      // a NodeFrame2/3 start whose length is out of bounds or disagrees with its node count
  uint64_t cut_short = 0;          // a NodeFrame2/3 start with another frame starting inside its span, or cut by the input's end
  uint64_t other_types = 0;        // frames of another function mark (length and check good): skipped whole
  uint64_t resyncs = 0;            // times the parser lost the frame boundary and searched for it
  uint64_t bytes_skipped = 0;      // bytes in no good frame (garbage and damaged frames)
  uint64_t frame_bytes = 0;        // bytes of the good NodeFrame2/3
  uint64_t other_bytes = 0;        // bytes of the skipped other-type frames
};

// A resynchronising stream parser: feed it any bytes in any pieces; it calls on_frame for every
// good NodeFrame2/3 and counts everything else. Its buffer is fixed (two of the longest frames),
// the frame it hands on reuses one node array reserved for 255 nodes: nothing is allocated while
// parsing, and no length is believed before it is checked against its bounds and node count.
// Never throws (but for what on_frame throws).
class LinkTrackParser {
 public:
  using FrameHandler = std::function<void(const LinkTrackFrame&)>;
  explicit LinkTrackParser(FrameHandler on_frame);

  void feed(const uint8_t* data, std::size_t length);
  void feed(const std::vector<uint8_t>& bytes) { feed(bytes.data(), bytes.size()); }
  // The input has ended (a file's end, a closed port): a frame start still waiting for bytes is
  // counted as cut short and stepped over, and any complete frame behind it is read; the parser
  // is then empty and may be fed a new input.
  void flush();
  const LinkTrackCounts& counts() const { return counts_; }

 private:
  enum class Failure : uint8_t { kChecksum, kLength };
  std::size_t tryFrame(std::size_t at, bool at_end);
  std::size_t tryNodeFrame(std::size_t at, bool at_end);
  std::size_t tryOtherFrame(std::size_t at, bool at_end);
  // >0: a good NodeFrame2/3 starts at `at` (its length); 0: none; SIZE_MAX: not known yet.
  std::size_t goodNodeFrameAt(std::size_t at) const;
  int goodNodeFrameIn(std::size_t from, std::size_t to) const;
  void consumeBuffered(bool at_end);
  void skip(std::size_t count);  // bytes in no good frame
  void noteFrameStart(uint64_t stream_at);
  void fail(uint64_t stream_at, std::size_t stated_length, Failure kind);
  void settlePending(uint64_t stream_position, bool force);
  void countFailure(Failure kind);

  FrameHandler on_frame_;
  LinkTrackFrame frame_;
  LinkTrackCounts counts_;
  std::array<uint8_t, 2 * layout::kMaxOtherFrameBytes> buf_{};
  std::size_t buffered_ = 0;
  uint64_t stream_offset_ = 0;  // of buf_[0] in the whole input
  bool in_garbage_ = false;
  // A failed NodeFrame2/3 start is counted once it is known whether another frame starts inside
  // its stated span (then it was cut short) or not (then it was damaged).
  bool pending_ = false;
  Failure pending_kind_ = Failure::kChecksum;
  uint64_t pending_end_ = 0;
  uint64_t cut_at_end_until_ = 0;  // flush: starts inside a frame already counted as cut short
};

}  // namespace glint::linktrack

#include "uwb/linktrack.hpp"

#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

#include "sanity/bounds.hpp"

namespace glint::linktrack {

namespace {

constexpr uint8_t kAnchorFrame0Mark = 0x00;  // fixed 896 bytes, no length field, last byte 0xEE
constexpr uint8_t kTagFrame0Mark = 0x01;     // fixed 128 bytes, no length field, checksum
constexpr std::size_t kAnchorFrame0Bytes = 896;
constexpr std::size_t kTagFrame0Bytes = 128;
constexpr uint8_t kAnchorFrame0Tail = 0xEE;
constexpr std::size_t kNotYet = std::numeric_limits<std::size_t>::max();

// The variable part of a NodeFrame2/3: where its count is, how long its blocks are.
struct NodeLayout {
  FrameType type;
  std::size_t fixed_bytes, node_bytes, count_offset, min_bytes, max_bytes;
};
constexpr NodeLayout kNf2{FrameType::kNodeFrame2, layout::nf2::kFixedBytes, layout::nf2::kNodeBytes,
                          layout::nf2::kCountOffset, layout::kNf2MinBytes, layout::kNf2MaxBytes};
constexpr NodeLayout kNf3{FrameType::kNodeFrame3, layout::nf3::kFixedBytes, layout::nf3::kNodeBytes,
                          layout::nf3::kCountOffset, layout::kNf3MinBytes, layout::kNf3MaxBytes};

const NodeLayout* nodeLayout(uint8_t mark) {
  if (mark == static_cast<uint8_t>(FrameType::kNodeFrame2)) return &kNf2;
  if (mark == static_cast<uint8_t>(FrameType::kNodeFrame3)) return &kNf3;
  return nullptr;
}

// A stated length a frame of this layout can have (some whole number of nodes, at most 255).
bool lengthPlausible(const NodeLayout& l, std::size_t length) {
  return length >= l.min_bytes && length <= l.max_bytes && (length - l.min_bytes) % l.node_bytes == 0;
}

uint16_t le16(const uint8_t* p) { return static_cast<uint16_t>(p[0] | (p[1] << 8)); }
uint32_t le32(const uint8_t* p) {
  return static_cast<uint32_t>(p[0]) | (static_cast<uint32_t>(p[1]) << 8) | (static_cast<uint32_t>(p[2]) << 16) |
         (static_cast<uint32_t>(p[3]) << 24);
}
int32_t int24(const uint8_t* p) {
  uint32_t u = static_cast<uint32_t>(p[0]) | (static_cast<uint32_t>(p[1]) << 8) | (static_cast<uint32_t>(p[2]) << 16);
  if (u & 0x800000u) u |= 0xFF000000u;  // sign-extend bit 23
  return static_cast<int32_t>(u);
}
uint8_t sum8(const uint8_t* p, std::size_t n) {
  uint32_t s = 0;
  for (std::size_t i = 0; i < n; ++i) s += p[i];
  return static_cast<uint8_t>(s);
}
// 0 - x rather than -x: a level of 0 reads +0 dBm, not -0.
double rssiDbm(uint8_t raw) { return 0.0 - 0.5 * raw; }

void put16(uint8_t* p, uint16_t v) { p[0] = static_cast<uint8_t>(v); p[1] = static_cast<uint8_t>(v >> 8); }
void put32(uint8_t* p, uint32_t v) { for (int k = 0; k < 4; ++k) p[k] = static_cast<uint8_t>(v >> (8 * k)); }
void put24(uint8_t* p, int32_t v) {
  const auto u = static_cast<uint32_t>(v);
  for (int k = 0; k < 3; ++k) p[k] = static_cast<uint8_t>(u >> (8 * k));
}

[[noreturn]] void refuse(const char* what, double value) {
  throw std::invalid_argument(std::string("linktrack encode: ") + what + " " + std::to_string(value) +
                              " cannot be carried");
}
// v x scale, rounded, as an int24; `!(a && b)` also refuses NaN.
int32_t scaledInt24(double v, double scale, const char* what) {
  const double s = std::round(v * scale);
  if (!(s >= kInt24Min && s <= kInt24Max)) refuse(what, v);
  return static_cast<int32_t>(s);
}
uint8_t rssiByte(double dbm, const char* what) {
  const double s = std::round(dbm * -2.0);
  if (!(s >= 0.0 && s <= 255.0)) refuse(what, dbm);
  return static_cast<uint8_t>(s);
}
uint16_t voltageWord(double volts) {
  const double s = std::round(volts * 1000.0);
  if (!(s >= 0.0 && s <= 65535.0)) refuse("supply voltage (V)", volts);
  return static_cast<uint16_t>(s);
}

void decodeNode(const uint8_t* p, FrameType type, LinkTrackNode& n) {
  n.role = p[layout::kNodeRoleOffset];
  n.id = p[layout::kNodeIdOffset];
  n.distance_m = int24(p + layout::kNodeDistanceOffset) / 1000.0;
  n.fp_rssi_dbm = rssiDbm(p[layout::kNodeFpRssiOffset]);
  n.rx_rssi_dbm = rssiDbm(p[layout::kNodeRxRssiOffset]);
  n.system_time_ms = type == FrameType::kNodeFrame2 ? le32(p + layout::nf2::kNodeTimeOffset) : 0;
}

// The frame at `b`, whose lengths and checksum are already checked.
void decodeChecked(const uint8_t* b, const NodeLayout& l, LinkTrackFrame& out) {
  out.type = l.type;
  out.role = b[layout::kRoleOffset];
  out.id = b[layout::kIdOffset];
  out.position_m = {};
  out.velocity_m_s = {};
  if (l.type == FrameType::kNodeFrame2) {
    out.system_time_ms = le32(b + layout::nf2::kSystemTimeOffset);
    out.local_time_ms = le32(b + layout::nf2::kLocalTimeOffset);
    out.supply_voltage_v = le16(b + layout::nf2::kVoltageOffset) / 1000.0;
    for (int k = 0; k < 3; ++k) {
      out.position_m[k] = int24(b + layout::nf2::kPositionOffset + 3 * k) / 1000.0;
      out.velocity_m_s[k] = int24(b + layout::nf2::kVelocityOffset + 3 * k) / 10000.0;
    }
  } else {
    out.system_time_ms = le32(b + layout::nf3::kSystemTimeOffset);
    out.local_time_ms = le32(b + layout::nf3::kLocalTimeOffset);
    out.supply_voltage_v = le16(b + layout::nf3::kVoltageOffset) / 1000.0;
  }
  const std::size_t count = b[l.count_offset];
  out.nodes.resize(count);  // within the parser's reserved capacity: no allocation
  for (std::size_t i = 0; i < count; ++i) decodeNode(b + l.fixed_bytes + i * l.node_bytes, l.type, out.nodes[i]);
}

// Header, role, id, count and nodes; the caller writes the frame's own fields, then seals it.
std::vector<uint8_t> encodeCommon(const LinkTrackFrame& f, const NodeLayout& l) {
  if (f.nodes.size() > layout::kMaxNodes) refuse("node count", static_cast<double>(f.nodes.size()));
  const std::size_t length = l.min_bytes + f.nodes.size() * l.node_bytes;
  std::vector<uint8_t> out(length, 0);
  out[0] = kFrameHeader;
  out[1] = static_cast<uint8_t>(l.type);
  put16(out.data() + layout::kLengthOffset, static_cast<uint16_t>(length));
  out[layout::kRoleOffset] = f.role;
  out[layout::kIdOffset] = f.id;
  out[l.count_offset] = static_cast<uint8_t>(f.nodes.size());
  for (std::size_t i = 0; i < f.nodes.size(); ++i) {
    const LinkTrackNode& n = f.nodes[i];
    uint8_t* p = out.data() + l.fixed_bytes + i * l.node_bytes;
    p[layout::kNodeRoleOffset] = n.role;
    p[layout::kNodeIdOffset] = n.id;
    put24(p + layout::kNodeDistanceOffset, scaledInt24(n.distance_m, 1000.0, "distance (m)"));
    p[layout::kNodeFpRssiOffset] = rssiByte(n.fp_rssi_dbm, "fp_rssi (dBm)");
    p[layout::kNodeRxRssiOffset] = rssiByte(n.rx_rssi_dbm, "rx_rssi (dBm)");
    if (l.type == FrameType::kNodeFrame2) put32(p + layout::nf2::kNodeTimeOffset, n.system_time_ms);
  }
  return out;
}

void seal(std::vector<uint8_t>& out) { out.back() = sum8(out.data(), out.size() - 1); }

}  // namespace

const char* frameTypeName(FrameType type) {
  return type == FrameType::kNodeFrame2 ? "NodeFrame2" : "NodeFrame3";
}

bool LinkTrackNode::operator==(const LinkTrackNode& o) const {
  return role == o.role && id == o.id && distance_m == o.distance_m && fp_rssi_dbm == o.fp_rssi_dbm &&
         rx_rssi_dbm == o.rx_rssi_dbm && system_time_ms == o.system_time_ms;
}

bool LinkTrackFrame::operator==(const LinkTrackFrame& o) const {
  return type == o.type && role == o.role && id == o.id && system_time_ms == o.system_time_ms &&
         local_time_ms == o.local_time_ms && supply_voltage_v == o.supply_voltage_v && position_m == o.position_m &&
         velocity_m_s == o.velocity_m_s && nodes == o.nodes;
}

bool distanceWithinBounds(double distance_m) {
  return sanity::bounds::kRangeM.holds(distance_m) && distance_m > 0.0;
}

std::vector<uint8_t> encodeNodeFrame2(const LinkTrackFrame& f) {
  std::vector<uint8_t> out = encodeCommon(f, kNf2);
  uint8_t* b = out.data();
  put32(b + layout::nf2::kSystemTimeOffset, f.system_time_ms);
  for (int k = 0; k < 3; ++k) {
    put24(b + layout::nf2::kPositionOffset + 3 * k, scaledInt24(f.position_m[k], 1000.0, "position (m)"));
    put24(b + layout::nf2::kVelocityOffset + 3 * k, scaledInt24(f.velocity_m_s[k], 10000.0, "velocity (m/s)"));
  }
  put32(b + layout::nf2::kLocalTimeOffset, f.local_time_ms);
  put16(b + layout::nf2::kVoltageOffset, voltageWord(f.supply_voltage_v));
  seal(out);
  return out;
}

std::vector<uint8_t> encodeNodeFrame3(const LinkTrackFrame& f) {
  std::vector<uint8_t> out = encodeCommon(f, kNf3);
  uint8_t* b = out.data();
  put32(b + layout::nf3::kLocalTimeOffset, f.local_time_ms);
  put32(b + layout::nf3::kSystemTimeOffset, f.system_time_ms);
  put16(b + layout::nf3::kVoltageOffset, voltageWord(f.supply_voltage_v));
  seal(out);
  return out;
}

std::vector<uint8_t> encodeFrame(const LinkTrackFrame& f) {
  return f.type == FrameType::kNodeFrame2 ? encodeNodeFrame2(f) : encodeNodeFrame3(f);
}

bool decodeFrame(const uint8_t* b, std::size_t length, LinkTrackFrame& out) {
  if (length < 4 || b[0] != kFrameHeader) return false;
  const NodeLayout* l = nodeLayout(b[1]);
  if (l == nullptr || le16(b + layout::kLengthOffset) != length || !lengthPlausible(*l, length)) return false;
  if (length != l->min_bytes + b[l->count_offset] * l->node_bytes) return false;
  if (sum8(b, length - 1) != b[length - 1]) return false;
  decodeChecked(b, *l, out);
  return true;
}

// ---- the stream parser ----

LinkTrackParser::LinkTrackParser(FrameHandler on_frame) : on_frame_(std::move(on_frame)) {
  frame_.nodes.reserve(layout::kMaxNodes);
}

void LinkTrackParser::feed(const uint8_t* data, std::size_t length) {
  counts_.bytes += length;
  while (length > 0) {
    const std::size_t take = std::min(length, buf_.size() - buffered_);
    std::memcpy(buf_.data() + buffered_, data, take);
    buffered_ += take;
    data += take;
    length -= take;
    consumeBuffered(false);
  }
}

void LinkTrackParser::flush() { consumeBuffered(true); }

// Takes every decidable frame from buf_; what is left is the start of one still waiting for
// bytes (at the end of the input: nothing).
void LinkTrackParser::consumeBuffered(bool at_end) {
  std::size_t begin = 0;
  while (begin < buffered_) {
    settlePending(stream_offset_ + begin, false);
    if (buf_[begin] != kFrameHeader) {
      const void* hit = std::memchr(buf_.data() + begin, kFrameHeader, buffered_ - begin);
      const std::size_t next = hit ? static_cast<std::size_t>(static_cast<const uint8_t*>(hit) - buf_.data()) : buffered_;
      skip(next - begin);
      begin = next;
      continue;
    }
    const std::size_t used = tryFrame(begin, at_end);
    if (used == 0) break;  // waiting for bytes (never at the end)
    begin += used;
  }
  std::memmove(buf_.data(), buf_.data() + begin, buffered_ - begin);
  buffered_ -= begin;
  stream_offset_ += begin;
  if (at_end) {
    settlePending(stream_offset_, true);
    cut_at_end_until_ = 0;
  }
}

void LinkTrackParser::skip(std::size_t count) {
  if (count == 0) return;
  counts_.bytes_skipped += count;
  if (!in_garbage_) ++counts_.resyncs;
  in_garbage_ = true;
}

// A frame (good, other-type or failed) starts at stream offset `at`: a pending failure whose span
// holds it was cut short; one whose span ended before it was damaged.
void LinkTrackParser::noteFrameStart(uint64_t at) {
  if (!pending_) return;
  if (at < pending_end_) ++counts_.cut_short;
  else countFailure(pending_kind_);
  pending_ = false;
}

void LinkTrackParser::fail(uint64_t at, std::size_t stated_length, Failure kind) {
  noteFrameStart(at);
  pending_ = true;
  pending_kind_ = kind;
  pending_end_ = at + stated_length;
}

void LinkTrackParser::settlePending(uint64_t position, bool force) {
  if (pending_ && (force || position >= pending_end_)) {
    countFailure(pending_kind_);
    pending_ = false;
  }
}

void LinkTrackParser::countFailure(Failure kind) {
  if (kind == Failure::kChecksum) ++counts_.checksum_failures;
  else ++counts_.length_errors;
}

// One frame start (0x55) at buf_[at]: the bytes it takes (a whole frame, or 1 to step over a false
// start), or 0 when more bytes are needed.
std::size_t LinkTrackParser::tryFrame(std::size_t at, bool at_end) {
  if (buffered_ - at < 2) {
    if (!at_end) return 0;
    skip(1);
    return 1;
  }
  return nodeLayout(buf_[at + 1]) ? tryNodeFrame(at, at_end) : tryOtherFrame(at, at_end);
}

std::size_t LinkTrackParser::tryNodeFrame(std::size_t at, bool at_end) {
  const NodeLayout& l = *nodeLayout(buf_[at + 1]);
  const uint8_t* b = buf_.data() + at;
  const std::size_t avail = buffered_ - at;
  const uint64_t stream_at = stream_offset_ + at;
  // Cut by the input's end: counted once per span (starts inside it are its own bytes).
  auto cut_at_end = [&](std::size_t stated_length) -> std::size_t {
    noteFrameStart(stream_at);
    if (stream_at >= cut_at_end_until_) {
      ++counts_.cut_short;
      cut_at_end_until_ = stream_at + stated_length;
    }
    skip(1);
    return 1;
  };
  if (avail < 4) return at_end ? cut_at_end(avail) : 0;
  const std::size_t length = le16(b + layout::kLengthOffset);
  if (!lengthPlausible(l, length)) {  // not a span to believe: a false start or a damaged length
    ++counts_.length_errors;
    skip(1);
    return 1;
  }
  if (avail <= l.count_offset) return at_end ? cut_at_end(length) : 0;
  if (length != l.min_bytes + b[l.count_offset] * l.node_bytes) {
    fail(stream_at, length, Failure::kLength);
    skip(1);
    return 1;
  }
  if (avail < length) return at_end ? cut_at_end(length) : 0;
  if (sum8(b, length - 1) != b[length - 1]) {
    fail(stream_at, length, Failure::kChecksum);
    skip(1);
    return 1;
  }
  noteFrameStart(stream_at);
  decodeChecked(b, l, frame_);
  ++counts_.frames;
  ++(l.type == FrameType::kNodeFrame2 ? counts_.node_frame2 : counts_.node_frame3);
  counts_.ranges += frame_.nodes.size();
  counts_.frame_bytes += length;
  in_garbage_ = false;
  on_frame_(frame_);
  return length;
}

std::size_t LinkTrackParser::goodNodeFrameAt(std::size_t at) const {
  const std::size_t avail = buffered_ - at;
  if (avail < 2) return kNotYet;
  const NodeLayout* l = nodeLayout(buf_[at + 1]);
  if (l == nullptr) return 0;
  if (avail < 4) return kNotYet;
  const uint8_t* b = buf_.data() + at;
  const std::size_t length = le16(b + layout::kLengthOffset);
  if (!lengthPlausible(*l, length)) return 0;
  if (avail <= l->count_offset) return kNotYet;
  if (length != l->min_bytes + b[l->count_offset] * l->node_bytes) return 0;
  if (avail < length) return kNotYet;
  return sum8(b, length - 1) == b[length - 1] ? length : 0;
}

// Whether a good NodeFrame2/3 starts in buf_[from, to): 1 yes, 0 no, -1 not known yet (a start
// there is still incomplete).
int LinkTrackParser::goodNodeFrameIn(std::size_t from, std::size_t to) const {
  int result = 0;
  for (std::size_t q = from; q < to; ++q) {
    const void* hit = std::memchr(buf_.data() + q, kFrameHeader, to - q);
    if (hit == nullptr) break;
    q = static_cast<std::size_t>(static_cast<const uint8_t*>(hit) - buf_.data());
    const std::size_t inner = goodNodeFrameAt(q);
    if (inner == kNotYet) result = -1;
    else if (inner > 0) return 1;
  }
  return result;
}

// Another function mark: skipped whole when its length is plausible and its check holds, and no
// good NodeFrame2/3 starts inside it (then it was a false start in garbage, which must not
// swallow the frames behind it); otherwise stepped over as garbage.
std::size_t LinkTrackParser::tryOtherFrame(std::size_t at, bool at_end) {
  const uint8_t* b = buf_.data() + at;
  const std::size_t avail = buffered_ - at;
  const uint8_t mark = b[1];
  auto garbage = [&]() -> std::size_t { skip(1); return 1; };
  std::size_t length = kAnchorFrame0Bytes;
  if (mark == kTagFrame0Mark) {
    length = kTagFrame0Bytes;
  } else if (mark != kAnchorFrame0Mark) {
    if (avail < 4) return at_end ? garbage() : 0;
    length = le16(b + layout::kLengthOffset);
    if (length < layout::kMinOtherFrameBytes || length > layout::kMaxOtherFrameBytes) return garbage();
  }
  if (avail < length) {
    // Waiting could hold back good frames for up to its length: not when one is already here.
    if (at_end || goodNodeFrameIn(at + 1, buffered_) == 1) return garbage();
    return 0;
  }
  const bool check = mark == kAnchorFrame0Mark ? b[length - 1] == kAnchorFrame0Tail
                                               : sum8(b, length - 1) == b[length - 1];
  if (!check) return garbage();
  const int inner = goodNodeFrameIn(at + 1, at + length);
  if (inner == 1) return garbage();
  if (inner == -1 && !at_end) return 0;  // decide once that frame is complete
  noteFrameStart(stream_offset_ + at);
  ++counts_.other_types;
  counts_.other_bytes += length;
  in_garbage_ = false;
  return length;
}

}  // namespace glint::linktrack

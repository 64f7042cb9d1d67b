#include "estimator/checkpoint.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <charconv>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>

namespace glint::estimator {

namespace {

using json = nlohmann::json;

constexpr int64_t kMaxUtime = 4102444800LL * 1000000LL;  // 2100-01-01, as sanity/bounds.hpp
constexpr int kMaxId = 1023;
constexpr int64_t kMaxRangeLeadUs = 10'000'000;
constexpr double kMaxDistanceM = 1000.0, kMaxBiasMps = 1.0, kMaxSpeedMps = 50.0, kMaxHeightM = 1000.0;
constexpr double kMaxHeadingInfo = 1e8;  // rad⁻²: a heading known to 0.006°

uint64_t fnv1a64(const std::string& s) {
  uint64_t h = 1469598103934665603ULL;
  for (const unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return h;
}

// Each reader throws std::runtime_error naming the field.
struct Fail : std::runtime_error {
  using std::runtime_error::runtime_error;
};

double number(const json& j, const std::string& field, double bound) {
  if (!j.is_number()) throw Fail(field + ": not a number");
  const double v = j.get<double>();
  if (!std::isfinite(v)) throw Fail(field + ": not finite");
  if (std::abs(v) > bound) throw Fail(field + ": " + std::to_string(v) + " is beyond " + std::to_string(bound));
  return v;
}

int64_t utime(const json& j, const std::string& field) {
  if (!j.is_number_integer()) throw Fail(field + ": not an integer time");
  const int64_t v = j.get<int64_t>();
  if (v < 0 || v > kMaxUtime) throw Fail(field + ": time " + std::to_string(v) + " out of [0, 2100-01-01]");
  return v;
}

int id(const json& j, const std::string& field) {
  if (!j.is_number_integer()) throw Fail(field + ": not an integer id");
  const int64_t v = j.get<int64_t>();
  if (v < 0 || v > kMaxId) throw Fail(field + ": id " + std::to_string(v) + " out of [0, 1023]");
  return static_cast<int>(v);
}

// An antenna: -1 (the body origin) or a tag id of the broadcast's table.
int tag(const json& j, const std::string& field) {
  if (!j.is_number_integer()) throw Fail(field + ": not an integer tag");
  const int64_t v = j.get<int64_t>();
  if (v < -1 || v > kMaxId) throw Fail(field + ": tag " + std::to_string(v) + " out of [-1, 1023]");
  return static_cast<int>(v);
}

template <int N>
Eigen::Matrix<double, N, 1> vector(const json& j, const std::string& field, double bound) {
  if (!j.is_array() || j.size() != N) throw Fail(field + ": expected " + std::to_string(N) + " numbers");
  Eigen::Matrix<double, N, 1> v;
  for (int k = 0; k < N; ++k) v[k] = number(j[k], field + "[" + std::to_string(k) + "]", bound);
  if (v.norm() > bound) throw Fail(field + ": norm beyond " + std::to_string(bound));
  return v;
}

const json& member(const json& j, const char* key, const std::string& where) {
  if (!j.is_object() || !j.contains(key)) throw Fail(where + key + ": missing");
  return j.at(key);
}

const json& list(const json& j, const char* key) {
  const json& l = member(j, key, "");
  if (!l.is_array()) throw Fail(std::string(key) + ": not a list");
  if (l.size() > static_cast<size_t>(kMaxCheckpointEntries))
    throw Fail(std::string(key) + ": " + std::to_string(l.size()) + " entries, more than " +
               std::to_string(kMaxCheckpointEntries));
  return l;
}

WarmState parsePayload(const json& j, int expected_self_id) {
  WarmState w;
  w.self_id = id(member(j, "self_id", ""), "self_id");
  if (w.self_id != expected_self_id)
    throw Fail("self_id: the checkpoint is aircraft " + std::to_string(w.self_id) + "'s, not " +
               std::to_string(expected_self_id) + "'s");
  w.utime = utime(member(j, "utime", ""), "utime");
  std::set<int> seen;
  const json& ns = list(j, "neighbours");
  for (size_t k = 0; k < ns.size(); ++k) {
    const std::string f = "neighbours[" + std::to_string(k) + "].";
    WarmNeighbour n;
    n.id = id(member(ns[k], "id", f), f + "id");
    if (n.id == w.self_id || !seen.insert(n.id).second) throw Fail(f + "id: the observer itself or a duplicate");
    n.utime = utime(member(ns[k], "utime", f), f + "utime");
    n.p_m = vector<3>(member(ns[k], "p_m", f), f + "p_m", kMaxDistanceM);
    n.yaw_rad = number(member(ns[k], "yaw_rad", f), f + "yaw_rad", 8 * M_PI);
    n.bias_mps = vector<2>(member(ns[k], "bias_mps", f), f + "bias_mps", kMaxBiasMps);
    if (ns[k].contains("heading_prior")) {  // optional: absent in checkpoints of estimators without it
      const json& hp = ns[k]["heading_prior"];
      const std::string g = f + "heading_prior.";
      n.heading_prior_yaw_rad = number(member(hp, "yaw_rad", g), g + "yaw_rad", 8 * M_PI);
      n.heading_prior_info_per_rad2 = number(member(hp, "info_per_rad2", g), g + "info_per_rad2", kMaxHeadingInfo);
      if (n.heading_prior_info_per_rad2 < 0) throw Fail(g + "info_per_rad2: negative");
      n.heading_prior_utime = utime(member(hp, "utime", g), g + "utime");
      if (n.heading_prior_utime > w.utime) throw Fail(g + "utime: later than the checkpoint's");
    }
    if (n.utime > w.utime) throw Fail(f + "utime: later than the checkpoint's");
    w.neighbours.push_back(n);
  }
  seen.clear();
  const json& ts = list(j, "tracks");
  for (size_t k = 0; k < ts.size(); ++k) {
    const std::string f = "tracks[" + std::to_string(k) + "].";
    WarmTrack t;
    t.id = id(member(ts[k], "id", f), f + "id");
    if (!seen.insert(t.id).second) throw Fail(f + "id: a duplicate");
    const json& segs = member(ts[k], "segments", f);
    if (!segs.is_array() || segs.size() > kMaxCheckpointSegments) throw Fail(f + "segments: not a list, or too long");
    for (size_t s = 0; s < segs.size(); ++s) {
      const std::string g = f + "segments[" + std::to_string(s) + "]";
      if (!segs[s].is_array() || segs[s].size() != 6) throw Fail(g + ": expected [start, end, vx, vy, vz, height]");
      WarmSegment seg;
      seg.start_utime = utime(segs[s][0], g + ".start");
      seg.end_utime = utime(segs[s][1], g + ".end");
      if (seg.end_utime <= seg.start_utime || seg.end_utime > w.utime ||
          (!t.segments.empty() && seg.start_utime < t.segments.back().end_utime))
        throw Fail(g + ": times out of order or later than the checkpoint's");
      for (int a = 0; a < 3; ++a) seg.vel_mps[a] = number(segs[s][2 + a], g + ".velocity", kMaxSpeedMps);
      seg.height_m = number(segs[s][5], g + ".height", kMaxHeightM);
      t.segments.push_back(seg);
    }
    w.tracks.push_back(std::move(t));
  }
  const json& rs = member(j, "ranges", "");
  if (!rs.is_array() || rs.size() > kMaxCheckpointRanges) throw Fail("ranges: not a list, or too long");
  for (size_t k = 0; k < rs.size(); ++k) {
    const std::string f = "ranges[" + std::to_string(k) + "]";
    if (!rs[k].is_array() || rs[k].size() != 6) throw Fail(f + ": expected [utime, id, id, tag, tag, range]");
    WarmRange r;
    r.utime = utime(rs[k][0], f + ".utime");
    r.id_lo = id(rs[k][1], f + ".id");
    r.id_hi = id(rs[k][2], f + ".id");
    r.tag_lo = tag(rs[k][3], f + ".tag");
    r.tag_hi = tag(rs[k][4], f + ".tag");
    r.range_m = number(rs[k][5], f + ".range", kMaxDistanceM);
    // A broadcast may carry a range taken up to 10 s from its own time (sanity/message_checks.hpp).
    if (r.id_lo >= r.id_hi || !(r.range_m > 0) || r.utime > w.utime + kMaxRangeLeadUs)
      throw Fail(f + ": ids not ascending, range not positive or more than 10 s after the checkpoint");
    w.ranges.push_back(r);
  }
  return w;
}

}  // namespace

std::string checkpointPath(const std::string& dir, int self_id) {
  return dir + "/estimator-" + std::to_string(self_id) + ".ckpt";
}

namespace {

// The payload is written as text directly, not built as a JSON document first: at forty aircraft
// a checkpoint holds ~40 000 ranges and every estimator writes one each 2.5 s, and the document's
// allocations cost more than the estimator's own work. Doubles in their shortest form that reads
// back exactly (std::to_chars; a whole number keeps its ".0"), keys in the order json::dump sorts
// them: the layout a document gave, numbers perhaps spelled otherwise (1e-04 for 0.0001) but read
// back the same.
class PayloadText {
 public:
  explicit PayloadText(std::size_t reserve) { out_.reserve(reserve); }
  PayloadText& raw(const char* text) {
    out_ += text;
    return *this;
  }
  PayloadText& integer(int64_t v) {
    char buf[24];
    const auto r = std::to_chars(buf, buf + sizeof(buf), v);
    out_.append(buf, r.ptr);
    return *this;
  }
  PayloadText& real(double v) {
    if (!std::isfinite(v)) return raw("null");  // as json::dump writes it; the reader refuses it
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof(buf), v);
    out_.append(buf, r.ptr);
    // A whole number keeps its ".0", as json::dump writes it: still a real when read back.
    if (std::find_if(buf, r.ptr, [](char c) { return c == '.' || c == 'e'; }) == r.ptr) out_ += ".0";
    return *this;
  }
  template <class Vec>
  PayloadText& reals(const Vec& v) {
    raw("[");
    for (int k = 0; k < v.size(); ++k) (k ? raw(",") : *this).real(v[k]);
    return raw("]");
  }
  std::string take() { return std::move(out_); }

 private:
  std::string out_;
};

}  // namespace

std::string encodeCheckpoint(const WarmState& w) {
  std::size_t segments = 0;
  for (const auto& t : w.tracks) segments += t.segments.size();
  PayloadText j(256 + 160 * w.neighbours.size() + 96 * segments + 56 * w.ranges.size());
  j.raw("{\"neighbours\":[");
  for (std::size_t k = 0; k < w.neighbours.size(); ++k) {
    const auto& n = w.neighbours[k];
    j.raw(k ? ",{" : "{").raw("\"bias_mps\":").reals(n.bias_mps);
    if (n.heading_prior_info_per_rad2 > 0)
      j.raw(",\"heading_prior\":{\"info_per_rad2\":").real(n.heading_prior_info_per_rad2).raw(",\"utime\":")
          .integer(n.heading_prior_utime).raw(",\"yaw_rad\":").real(n.heading_prior_yaw_rad).raw("}");
    j.raw(",\"id\":").integer(n.id).raw(",\"p_m\":").reals(n.p_m).raw(",\"utime\":").integer(n.utime);
    j.raw(",\"yaw_rad\":").real(n.yaw_rad).raw("}");
  }
  j.raw("],\"ranges\":[");
  for (std::size_t k = 0; k < w.ranges.size(); ++k) {
    const auto& r = w.ranges[k];
    j.raw(k ? ",[" : "[").integer(r.utime).raw(",").integer(r.id_lo).raw(",").integer(r.id_hi).raw(",");
    j.integer(r.tag_lo).raw(",").integer(r.tag_hi).raw(",").real(r.range_m).raw("]");
  }
  j.raw("],\"self_id\":").integer(w.self_id).raw(",\"tracks\":[");
  for (std::size_t k = 0; k < w.tracks.size(); ++k) {
    const auto& t = w.tracks[k];
    j.raw(k ? ",{" : "{").raw("\"id\":").integer(t.id).raw(",\"segments\":[");
    for (std::size_t m = 0; m < t.segments.size(); ++m) {
      const auto& g = t.segments[m];
      j.raw(m ? ",[" : "[").integer(g.start_utime).raw(",").integer(g.end_utime).raw(",").real(g.vel_mps.x()).raw(",");
      j.real(g.vel_mps.y()).raw(",").real(g.vel_mps.z()).raw(",").real(g.height_m).raw("]");
    }
    j.raw("]}");
  }
  j.raw("],\"utime\":").integer(w.utime).raw("}");
  const std::string payload = j.take();
  char header[96];
  std::snprintf(header, sizeof(header), "GLINTCKPT %d %zu %016" PRIx64 "\n", kCheckpointVersion, payload.size(),
                fnv1a64(payload));
  return header + payload;
}

std::optional<WarmState> decodeCheckpoint(const std::string& bytes, int expected_self_id, std::string* why) {
  const auto refuse = [&](const std::string& reason) {
    if (why) *why = reason;
    return std::nullopt;
  };
  if (bytes.size() > kMaxCheckpointBytes) return refuse("larger than " + std::to_string(kMaxCheckpointBytes) + " bytes");
  const size_t eol = bytes.find('\n');
  if (eol == std::string::npos || eol > 80) return refuse("no header line (not a checkpoint, or truncated)");
  int version = 0;
  unsigned long long length = 0, sum = 0;
  char magic[16] = {0};
  if (std::sscanf(bytes.substr(0, eol).c_str(), "%15s %d %llu %llx", magic, &version, &length, &sum) != 4 ||
      std::string(magic) != "GLINTCKPT")
    return refuse("bad header line (not a checkpoint)");
  if (version != kCheckpointVersion)
    return refuse("version " + std::to_string(version) + ", this estimator reads version " + std::to_string(kCheckpointVersion));
  const std::string payload = bytes.substr(eol + 1);
  if (payload.size() != length)
    return refuse("truncated or padded: " + std::to_string(payload.size()) + " payload bytes, header says " +
                  std::to_string(length));
  if (fnv1a64(payload) != sum) return refuse("checksum mismatch (corrupt)");
  try {
    return parsePayload(json::parse(payload), expected_self_id);
  } catch (const std::exception& e) {
    return refuse(e.what());
  }
}

bool writeCheckpoint(const std::string& path, const WarmState& state, std::string* why, std::size_t* bytes_written) {
  const std::string bytes = encodeCheckpoint(state);
  if (bytes_written) *bytes_written = bytes.size();
  const std::string tmp = path + ".tmp." + std::to_string(getpid());
  const int fd = open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    if (why) *why = "cannot create " + tmp;
    return false;
  }
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = write(fd, bytes.data() + done, bytes.size() - done);
    if (n <= 0) break;
    done += static_cast<size_t>(n);
  }
  const bool ok = done == bytes.size();
  close(fd);
  if (!ok || std::rename(tmp.c_str(), path.c_str()) != 0) {
    unlink(tmp.c_str());
    if (why) *why = "cannot write " + path;
    return false;
  }
  return true;
}

std::optional<WarmState> readCheckpoint(const std::string& path, int expected_self_id, std::string* why) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    if (why) *why = "no checkpoint at " + path;
    return std::nullopt;
  }
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < 0 || static_cast<size_t>(size) > kMaxCheckpointBytes) {
    if (why) *why = path + ": larger than " + std::to_string(kMaxCheckpointBytes) + " bytes, or unreadable";
    return std::nullopt;
  }
  in.seekg(0);
  std::string bytes(static_cast<size_t>(size), '\0');  // what the file holds, no more
  in.read(bytes.data(), size);
  bytes.resize(static_cast<size_t>(in.gcount()));
  return decodeCheckpoint(bytes, expected_self_id, why);
}

std::string checkAge(const WarmState& state, int64_t first_utime, double max_age_s) {
  const double age_s = (first_utime - state.utime) * 1e-6;
  if (age_s < -0.5)
    return "the checkpoint is " + std::to_string(-age_s) + " s later than the first message (another run, or a clock that went back)";
  if (age_s > max_age_s)
    return "the checkpoint is " + std::to_string(age_s) + " s old (at most " + std::to_string(max_age_s) + " s)";
  return {};
}

}  // namespace glint::estimator

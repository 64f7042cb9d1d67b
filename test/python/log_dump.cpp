// log_dump LOG: every intact record of a glint log as one JSON line, read by the C++ reader
// (runtime::LogReader), signature trailers stripped unverified (runtime::parseTrailer) and decoded
// with the checked decoder (lcmtypes::decodeChecked) of its channel's type, then one last line with
// the reader's counts. For test/python: the Python reader (python/glint_log) must give the same.
//
// Every field of every message is printed under its .lcm name; strings and byte arrays as hex
// (the raw bytes: Python decodes strings with 'replace'), doubles as JSON numbers (null when not
// finite).
#include <cstdio>
#include <regex>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include <glint/agent_state_t.hpp>
#include <glint/blob_observation_t.hpp>
#include <glint/carried_range_t.hpp>
#include <glint/dataset_info_t.hpp>
#include <glint/formation_t.hpp>
#include <glint/image_t.hpp>
#include <glint/odometry_t.hpp>
#include <glint/pose_summary_t.hpp>
#include <glint/relative_poses_t.hpp>
#include <glint/status_t.hpp>
#include <glint/truth_t.hpp>
#include <glint/uwb_range_t.hpp>
#include <glint/velocity_cmd_t.hpp>

#include "lcmtypes/check.hpp"
#include "runtime/log_file.hpp"
#include "runtime/signing.hpp"

using nlohmann::json;

namespace {

std::string hex(const std::string& s) {
  static const char* d = "0123456789abcdef";
  std::string out;
  for (const unsigned char c : s) out += {d[c >> 4], d[c & 15]};
  return out;
}
std::string hex(const std::vector<uint8_t>& v) { return hex(std::string(v.begin(), v.end())); }
template <class T, size_t N>
json arr(const T (&a)[N]) {
  return json(std::vector<T>(a, a + N));
}
template <class T>
json rows3(const std::vector<std::vector<T>>& v) {
  return json(v);
}

json toJson(const glint::uwb_range_t& m) {
  return {{"utime", m.utime}, {"sender_id", m.sender_id}, {"initiator_id", m.initiator_id},
          {"responder_id", m.responder_id}, {"range_m", m.range_m}, {"initiator_tag", m.initiator_tag},
          {"responder_tag", m.responder_tag}};
}
json toJson(const glint::truth_t& m) {
  return {{"utime", m.utime}, {"sender_id", m.sender_id}, {"num_agents", m.num_agents}, {"agent_id", m.agent_id},
          {"position_m", rows3(m.position_m)}, {"vel_mps", rows3(m.vel_mps)}, {"yaw_rad", m.yaw_rad},
          {"frame_yaw_rad", m.frame_yaw_rad}};
}
json toJson(const glint::carried_range_t& m) {
  return {{"age_us", m.age_us}, {"initiator_id", m.initiator_id}, {"responder_id", m.responder_id},
          {"range_mm", m.range_mm}, {"initiator_tag", m.initiator_tag}, {"responder_tag", m.responder_tag}};
}
json toJson(const glint::formation_t& m) {
  return {{"utime", m.utime}, {"sender_id", m.sender_id}, {"leader_id", m.leader_id}, {"num_agents", m.num_agents},
          {"agent_id", m.agent_id}, {"offset_m", rows3(m.offset_m)}};
}
json toJson(const glint::odometry_t& m) {
  return {{"utime", m.utime}, {"sender_id", m.sender_id}, {"vel_mps", arr(m.vel_mps)}, {"height_m", m.height_m},
          {"roll_rad", m.roll_rad}, {"pitch_rad", m.pitch_rad}, {"yaw_rad", m.yaw_rad},
          {"yaw_rate_radps", m.yaw_rate_radps}};
}
json toJson(const glint::agent_state_t& m) {
  json ranges = json::array();
  for (const auto& r : m.ranges) ranges.push_back(toJson(r));
  return {{"utime", m.utime}, {"sender_id", m.sender_id}, {"vel_mps", arr(m.vel_mps)}, {"height_m", m.height_m},
          {"yaw_rad", m.yaw_rad}, {"yaw_rate_radps", m.yaw_rate_radps}, {"num_ranges", m.num_ranges},
          {"ranges", ranges}, {"num_tags", m.num_tags}, {"tag_id", m.tag_id}, {"tag_offset_m", rows3(m.tag_offset_m)}};
}
json toJson(const glint::relative_poses_t& m) {
  json poses = json::array();
  for (const auto& p : m.poses)
    poses.push_back({{"utime", p.utime}, {"sender_id", p.sender_id}, {"target_id", p.target_id},
                     {"source", p.source}, {"valid", p.valid}, {"stale", p.stale},
                     {"position_m", arr(p.position_m)}, {"yaw_rad", p.yaw_rad}, {"covariance", arr(p.covariance)},
                     {"cost", p.cost}, {"heading_margin", p.heading_margin},
                     {"num_measurements", p.num_measurements}, {"age_s", p.age_s}, {"sources", p.sources}});
  return {{"utime", m.utime}, {"sender_id", m.sender_id}, {"num_poses", m.num_poses}, {"poses", poses}};
}
json toJson(const glint::velocity_cmd_t& m) {
  return {{"utime", m.utime}, {"sender_id", m.sender_id}, {"target_id", m.target_id}, {"mode", m.mode},
          {"vel_mps", arr(m.vel_mps)}, {"yaw_rate_radps", m.yaw_rate_radps}};
}
json toJson(const glint::status_t& m) {
  json channels = json::array();
  for (const auto& c : m.channel) channels.push_back(hex(c));
  return {{"utime", m.utime}, {"sender_id", m.sender_id}, {"process", hex(m.process)}, {"state", m.state},
          {"uptime_s", m.uptime_s}, {"last_message_utime", m.last_message_utime},
          {"messages_received", m.messages_received}, {"messages_published", m.messages_published},
          {"decode_errors", m.decode_errors}, {"rejected_inputs", m.rejected_inputs}, {"dropped", m.dropped},
          {"receive_rate_hz", m.receive_rate_hz}, {"publish_rate_hz", m.publish_rate_hz}, {"detail", hex(m.detail)},
          {"traffic_period_s", m.traffic_period_s}, {"num_channels", m.num_channels}, {"channel", channels},
          {"channel_bus", m.channel_bus}, {"channel_bytes", m.channel_bytes}};
}
json toJson(const glint::pose_summary_t& m) {
  // sigma_code is byte[n][4]: each row as hex, as the other byte arrays.
  json sigma_code = json::array();
  for (const auto& row : m.sigma_code) sigma_code.push_back(hex(row));
  return {{"utime", m.utime}, {"sender_id", m.sender_id}, {"num_neighbours", m.num_neighbours},
          {"num_poses", m.num_poses}, {"target_id", m.target_id}, {"flags", m.flags}, {"sources", m.sources},
          {"position_cm", rows3(m.position_cm)}, {"yaw_mrad", m.yaw_mrad}, {"sigma_code", sigma_code},
          {"xy_correlation_pct", m.xy_correlation_pct}};
}
json toJson(const glint::blob_observation_t& m) {
  json blobs = json::array();
  for (const auto& b : m.blobs)
    blobs.push_back({{"row_px", b.row_px}, {"col_px", b.col_px}, {"area_px", b.area_px}, {"box_row_px", b.box_row_px},
                     {"box_col_px", b.box_col_px}, {"box_height_px", b.box_height_px},
                     {"box_width_px", b.box_width_px}, {"blob_class", b.blob_class},
                     {"transmitter_id", b.transmitter_id}, {"extent_v_px", b.extent_v_px},
                     {"extent_h_px", b.extent_h_px}});
  return {{"utime", m.utime}, {"sender_id", m.sender_id}, {"camera_id", m.camera_id},
          {"image_height_px", m.image_height_px}, {"image_width_px", m.image_width_px}, {"threshold", m.threshold},
          {"height_m", m.height_m}, {"roll_rad", m.roll_rad}, {"pitch_rad", m.pitch_rad}, {"num_blobs", m.num_blobs},
          {"blobs", blobs}};
}
json toJson(const glint::image_t& m) {
  return {{"utime", m.utime}, {"sender_id", m.sender_id}, {"camera_id", m.camera_id}, {"width_px", m.width_px},
          {"height_px", m.height_px}, {"row_stride_bytes", m.row_stride_bytes}, {"pixel_format", m.pixel_format},
          {"size_bytes", m.size_bytes}, {"data", hex(m.data)}};
}
json toJson(const glint::dataset_info_t& m) {
  return {{"utime", m.utime}, {"sender_id", m.sender_id}, {"format", hex(m.format)}, {"source", hex(m.source)},
          {"odometry_kind", m.odometry_kind}, {"odometry", hex(m.odometry)},
          {"odometry_noise_mps", m.odometry_noise_mps}, {"height_kind", m.height_kind}, {"height", hex(m.height)},
          {"note", hex(m.note)}};
}

template <class Msg>
void decodeInto(const uint8_t* data, uint32_t size, json* line) {
  Msg msg;
  std::string why;
  if (glint::lcmtypes::decodeChecked(data, size, &msg, &why)) {
    (*line)["ok"] = true;
    (*line)["msg"] = toJson(msg);
  } else {
    (*line)["ok"] = false;
    (*line)["error"] = why;
  }
}

using Decoder = void (*)(const uint8_t*, uint32_t, json*);
// The channels as the processes subscribe them (python/glint_log/reader.py CHANNEL_TYPES).
const std::vector<std::tuple<std::regex, const char*, Decoder>>& channelTypes() {
  static const std::vector<std::tuple<std::regex, const char*, Decoder>> table = {
      {std::regex("TRUTH"), "truth_t", decodeInto<glint::truth_t>},
      {std::regex("FORMATION"), "formation_t", decodeInto<glint::formation_t>},
      {std::regex("DATASET"), "dataset_info_t", decodeInto<glint::dataset_info_t>},
      {std::regex("UWB_RANGE"), "uwb_range_t", decodeInto<glint::uwb_range_t>},
      {std::regex("ODOM_[0-9]+"), "odometry_t", decodeInto<glint::odometry_t>},
      {std::regex("AGENT_STATE_[0-9]+"), "agent_state_t", decodeInto<glint::agent_state_t>},
      {std::regex("REL_POSE_[0-9]+"), "relative_poses_t", decodeInto<glint::relative_poses_t>},
      {std::regex("POSE_SUMMARY_[0-9]+"), "pose_summary_t", decodeInto<glint::pose_summary_t>},
      {std::regex("CMD_VEL_[0-9]+"), "velocity_cmd_t", decodeInto<glint::velocity_cmd_t>},
      {std::regex("STATUS_.*"), "status_t", decodeInto<glint::status_t>},
      {std::regex("BLOBS_[0-9]+"), "blob_observation_t", decodeInto<glint::blob_observation_t>},
      {std::regex("(CAMERA|IMAGE)_[0-9]+"), "image_t", decodeInto<glint::image_t>},
  };
  return table;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: log_dump LOG\n");
    return 2;
  }
  glint::runtime::LogReader reader(argv[1]);
  if (!reader.good()) {
    std::fprintf(stderr, "log_dump: cannot open %s\n", argv[1]);
    return 1;
  }
  glint::runtime::LogRecord record;
  int64_t events = 0;
  while (reader.next(&record)) {
    json line = {{"event", record.event_number}, {"timestamp_us", record.timestamp_us}, {"channel", record.channel}};
    const auto* data = record.data.data();
    auto size = static_cast<uint32_t>(record.data.size());
    glint::runtime::SignatureTrailer trailer;
    if (glint::runtime::parseTrailer(data, size, &trailer) == glint::runtime::TrailerParse::kOk) {
      size = trailer.payload_size;
      line["signer"] = hex(trailer.sender);
    }
    line["type"] = nullptr;
    for (const auto& [pattern, name, decode] : channelTypes()) {
      if (!std::regex_match(record.channel, pattern)) continue;
      line["type"] = name;
      decode(data, size, &line);
      break;
    }
    std::puts(line.dump().c_str());
    ++events;
  }
  const json end = {{"end", true}, {"events", events}, {"corrupt_records", reader.corruptRecords()},
                    {"truncated_tail_bytes", reader.truncatedTailBytes()}};
  std::puts(end.dump().c_str());
  return 0;
}

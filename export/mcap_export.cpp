#include "export/mcap_export.hpp"

#include <algorithm>
#include <climits>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <tuple>
#include <type_traits>

#include "export/foxglove_scene.hpp"
#include "export/json_codec.hpp"
#include "export/mcap_writer.hpp"
#include "lcmtypes/check.hpp"
#include "runtime/log_file.hpp"
#include "runtime/signing.hpp"

namespace glint::exporter {

namespace {

template <class T, class = void>
struct HasUtime : std::false_type {};
template <class T>
struct HasUtime<T, std::void_t<decltype(T::utime)>> : std::true_type {};

// One record decoded and written as JSON by the type whose fingerprint it carries.
class Converter {
 public:
  explicit Converter(McapWriter& writer) : writer_(writer) {}

  // False when no glint type has this fingerprint, or its decoder refuses the bytes.
  enum class Result { kWritten, kUnknownType, kDecodeError };
  Result convert(const std::string& channel, const uint8_t* data, uint32_t size, int64_t recv_utime) {
    if (size < 8) return Result::kUnknownType;
    int64_t hash = 0;
    for (int k = 0; k < 8; ++k) hash = static_cast<int64_t>((static_cast<uint64_t>(hash) << 8) | data[k]);
    Result result = Result::kUnknownType;
    std::apply([&](auto... type) { (void)((tryType(type, hash, channel, data, size, recv_utime, &result)) || ...); },
               MessageTypes{});
    return result;
  }

 private:
  template <class T>
  bool tryType(const T&, int64_t hash, const std::string& channel, const uint8_t* data, uint32_t size,
               int64_t recv_utime, Result* result) {
    if (hash != T::getHash()) return false;
    T msg;
    if (!lcmtypes::decodeChecked(data, size, &msg)) {
      *result = Result::kDecodeError;
      return true;
    }
    int64_t utime = message_clock_us_;
    if constexpr (HasUtime<T>::value && !std::is_same_v<T, glint::status_t>) {
      utime = std::max<int64_t>(0, msg.utime);
      message_clock_us_ = std::max(message_clock_us_, utime);
    }
    json_.clear();
    JsonCodec<T>::write(json_, msg);
    const uint64_t log_ns = static_cast<uint64_t>(utime) * 1000;
    const uint64_t publish_ns = static_cast<uint64_t>(std::max<int64_t>(0, recv_utime)) * 1000;
    writer_.write(channelId(channel, JsonCodec<T>::kName, JsonCodec<T>::schema(), true), sequence_++, log_ns, publish_ns,
                  json_);
    *result = Result::kWritten;
    // The 3D scene beside it (export/foxglove_scene.hpp).
    if constexpr (std::is_same_v<T, glint::truth_t>) {
      writeScene("/tf", "foxglove.FrameTransforms", frameTransformsSchema(), frameTransformsJson(msg), log_ns, publish_ns);
      truth_ = msg;
      // The targets move with the leader: redrawn at 5 Hz of message time.
      if (formation_ && msg.utime - formation_scene_utime_ >= 200'000) writeFormation(log_ns, publish_ns);
    } else if constexpr (std::is_same_v<T, glint::relative_poses_t>) {
      writeScene("/scene/" + channel, "foxglove.SceneUpdate", sceneUpdateSchema(), sceneUpdateJson(msg), log_ns, publish_ns);
    } else if constexpr (std::is_same_v<T, glint::formation_t>) {
      formation_ = msg;
      if (truth_) writeFormation(log_ns, publish_ns);
    }
    return true;
  }

  void writeScene(const std::string& topic, const char* schema_name, const char* schema, const std::string& json,
                  uint64_t log_ns, uint64_t publish_ns) {
    if (json.empty()) return;
    writer_.write(channelId(topic, schema_name, schema, false), sequence_++, log_ns, publish_ns, json);
    ++derived_;
  }

  void writeFormation(uint64_t log_ns, uint64_t publish_ns) {
    formation_scene_utime_ = truth_->utime;
    writeScene("/scene/formation", "foxglove.SceneUpdate", sceneUpdateSchema(), formationSceneJson(*formation_, *truth_),
               log_ns, publish_ns);
  }

  uint16_t channelId(const std::string& topic, const std::string& schema_name, const char* schema_text, bool lcm) {
    auto it = channels_.find({topic, schema_name});
    if (it != channels_.end()) return it->second;
    auto schema = schemas_.find(schema_name);
    if (schema == schemas_.end())
      schema = schemas_.emplace(schema_name, writer_.addSchema(schema_name, "jsonschema", schema_text)).first;
    std::map<std::string, std::string> metadata;
    if (lcm) metadata["lcm_type"] = schema_name;
    const uint16_t id = writer_.addChannel(schema->second, topic, "json", metadata);
    channels_.emplace(std::make_pair(topic, schema_name), id);
    return id;
  }

 public:
  int64_t derived() const { return derived_; }

 private:

  McapWriter& writer_;
  std::map<std::string, uint16_t> schemas_;
  std::map<std::pair<std::string, std::string>, uint16_t> channels_;
  std::string json_;
  uint32_t sequence_ = 0;
  int64_t message_clock_us_ = 0;
  int64_t derived_ = 0;
  std::optional<glint::truth_t> truth_;          // the latest, for the formation's targets
  std::optional<glint::formation_t> formation_;  // the latest shape
  int64_t formation_scene_utime_ = INT64_MIN / 2;
};

}  // namespace

ExportCounts exportMcap(const std::string& log_path, const std::string& mcap_path, bool compress) {
  runtime::LogReader reader(log_path);
  if (!reader.good()) throw std::runtime_error("cannot read the log " + log_path);
  ExportCounts counts;
  McapWriter writer(mcap_path, "", "glint-export", 1 << 20, compress ? McapCompression::kZstd : McapCompression::kNone);
  Converter converter(writer);
  runtime::LogRecord record;
  while (reader.next(&record)) {
    ++counts.records;
    auto size = static_cast<uint32_t>(record.data.size());
    runtime::SignatureTrailer trailer;
    if (runtime::parseTrailer(record.data.data(), size, &trailer) == runtime::TrailerParse::kOk)
      size = trailer.payload_size;
    switch (converter.convert(record.channel, record.data.data(), size, record.timestamp_us)) {
      case Converter::Result::kWritten: ++counts.messages, ++counts.per_channel[record.channel]; break;
      case Converter::Result::kUnknownType: ++counts.unknown_type; break;
      case Converter::Result::kDecodeError: ++counts.decode_errors; break;
    }
  }
  writer.close();
  counts.scene_messages = converter.derived();
  counts.corrupt_records = reader.corruptRecords();
  counts.truncated_tail_bytes = reader.truncatedTailBytes();
  counts.lcm_bytes = std::filesystem::file_size(log_path);
  counts.mcap_bytes = writer.counts().bytes;
  counts.chunks = writer.counts().chunks;
  return counts;
}

}  // namespace glint::exporter

#include "export/mcap_export.hpp"

#include <algorithm>
#include <filesystem>
#include <stdexcept>
#include <tuple>
#include <type_traits>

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
    writer_.write(channelId<T>(channel), sequence_++, static_cast<uint64_t>(utime) * 1000,
                  static_cast<uint64_t>(std::max<int64_t>(0, recv_utime)) * 1000, json_);
    *result = Result::kWritten;
    return true;
  }

  template <class T>
  uint16_t channelId(const std::string& channel) {
    const std::string name = JsonCodec<T>::kName;
    auto it = channels_.find({channel, name});
    if (it != channels_.end()) return it->second;
    auto schema = schemas_.find(name);
    if (schema == schemas_.end()) schema = schemas_.emplace(name, writer_.addSchema(name, "jsonschema", JsonCodec<T>::schema())).first;
    const uint16_t id = writer_.addChannel(schema->second, channel, "json", {{"lcm_type", name}});
    channels_.emplace(std::make_pair(channel, name), id);
    return id;
  }

  McapWriter& writer_;
  std::map<std::string, uint16_t> schemas_;
  std::map<std::pair<std::string, std::string>, uint16_t> channels_;
  std::string json_;
  uint32_t sequence_ = 0;
  int64_t message_clock_us_ = 0;
};

}  // namespace

ExportCounts exportMcap(const std::string& log_path, const std::string& mcap_path) {
  runtime::LogReader reader(log_path);
  if (!reader.good()) throw std::runtime_error("cannot read the log " + log_path);
  ExportCounts counts;
  McapWriter writer(mcap_path, "", "glint-export");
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
  counts.corrupt_records = reader.corruptRecords();
  counts.truncated_tail_bytes = reader.truncatedTailBytes();
  counts.lcm_bytes = std::filesystem::file_size(log_path);
  counts.mcap_bytes = writer.counts().bytes;
  counts.chunks = writer.counts().chunks;
  return counts;
}

}  // namespace glint::exporter

#include "export/mcap_writer.hpp"

#include <zlib.h>
#include <zstd.h>

#include <algorithm>

namespace glint::exporter {

namespace {

constexpr char kMagic[8] = {'\x89', 'M', 'C', 'A', 'P', '0', '\r', '\n'};
enum Opcode : uint8_t {
  kHeader = 0x01, kFooter = 0x02, kSchema = 0x03, kChannel = 0x04, kMessage = 0x05, kChunk = 0x06,
  kMessageIndex = 0x07, kChunkIndex = 0x08, kStatistics = 0x0B, kSummaryOffset = 0x0E, kDataEnd = 0x0F
};

// Little-endian fields (the specification's "Serialization").
void u16(std::string& b, uint16_t v) {
  for (int k = 0; k < 2; ++k) b += static_cast<char>((v >> (8 * k)) & 0xff);
}
void u32(std::string& b, uint32_t v) {
  for (int k = 0; k < 4; ++k) b += static_cast<char>((v >> (8 * k)) & 0xff);
}
void u64(std::string& b, uint64_t v) {
  for (int k = 0; k < 8; ++k) b += static_cast<char>((v >> (8 * k)) & 0xff);
}
void str(std::string& b, const std::string& s) {
  if (s.size() > UINT32_MAX) throw McapError("a string longer than 4 GiB");
  u32(b, static_cast<uint32_t>(s.size()));
  b += s;
}
std::string record(uint8_t opcode, const std::string& content) {
  std::string r;
  r.reserve(9 + content.size());
  r += static_cast<char>(opcode);
  u64(r, content.size());
  r += content;
  return r;
}
unsigned long crc32Of(unsigned long crc, const std::string& bytes) {
  return ::crc32(crc, reinterpret_cast<const Bytef*>(bytes.data()), static_cast<uInt>(bytes.size()));
}

}  // namespace

McapWriter::McapWriter(const std::string& path, std::string profile, std::string library, std::size_t chunk_bytes,
                       McapCompression compression)
    : file_(path, std::ios::binary | std::ios::trunc),
      chunk_bytes_(std::max<std::size_t>(chunk_bytes, 1024)),
      compression_(compression) {
  if (!file_) throw McapError("cannot create " + path);
  crc_ = ::crc32(0L, Z_NULL, 0);
  std::string header;
  str(header, profile);
  str(header, library);
  emit(std::string(kMagic, sizeof(kMagic)) + record(kHeader, header));
}

McapWriter::~McapWriter() {
  try {
    close();
  } catch (...) {  // a destructor must not throw; close() said it first if called
  }
}

uint16_t McapWriter::addSchema(const std::string& name, const std::string& encoding, const std::string& data) {
  if (schemas_.size() >= UINT16_MAX - 1) throw McapError("more than 65534 schemas");
  schemas_.push_back(Schema{name, encoding, data});
  return static_cast<uint16_t>(schemas_.size());
}

uint16_t McapWriter::addChannel(uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                                const std::map<std::string, std::string>& metadata) {
  if (schema_id > schemas_.size()) throw McapError("channel " + topic + ": no schema " + std::to_string(schema_id));
  if (channels_.size() >= UINT16_MAX) throw McapError("more than 65535 channels");
  channels_.push_back(Channel{schema_id, topic, message_encoding, metadata});
  return static_cast<uint16_t>(channels_.size() - 1);  // channel ids from 0 (allowed: only schema 0 means none)
}

std::string McapWriter::schemaRecord(uint16_t id, const Schema& s) {
  std::string c;
  u16(c, id);
  str(c, s.name);
  str(c, s.encoding);
  str(c, s.data);
  return record(kSchema, c);
}

std::string McapWriter::channelRecord(uint16_t id, const Channel& ch) {
  std::string c;
  u16(c, id);
  u16(c, ch.schema_id);
  str(c, ch.topic);
  str(c, ch.encoding);
  std::string map;
  for (const auto& [k, v] : ch.metadata) str(map, k), str(map, v);
  str(c, map);  // a map is its byte length and its entries, as a string is
  return record(kChannel, c);
}

void McapWriter::write(uint16_t channel_id, uint32_t sequence, uint64_t log_time_ns, uint64_t publish_time_ns,
                       const std::string& data) {
  if (closed_) throw McapError("write after close");
  if (channel_id >= channels_.size()) throw McapError("no channel " + std::to_string(channel_id));
  Channel& ch = channels_[channel_id];
  // A chunk's messages refer only to schemas and channels written before them in the file.
  if (!ch.in_chunk) {
    if (ch.schema_id != 0 && !schemas_[ch.schema_id - 1].in_chunk) {
      chunk_ += schemaRecord(ch.schema_id, schemas_[ch.schema_id - 1]);
      schemas_[ch.schema_id - 1].in_chunk = true;
    }
    chunk_ += channelRecord(channel_id, ch);
    ch.in_chunk = true;
  }
  std::string c;
  c.reserve(22 + data.size());
  u16(c, channel_id);
  u32(c, sequence);
  u64(c, log_time_ns);
  u64(c, publish_time_ns);
  c += data;
  chunk_index_[channel_id].emplace_back(log_time_ns, chunk_.size());
  chunk_ += record(kMessage, c);
  chunk_start_ns_ = chunk_has_messages_ ? std::min(chunk_start_ns_, log_time_ns) : log_time_ns;
  chunk_end_ns_ = chunk_has_messages_ ? std::max(chunk_end_ns_, log_time_ns) : log_time_ns;
  start_ns_ = counts_.messages > 0 ? std::min(start_ns_, log_time_ns) : log_time_ns;
  end_ns_ = counts_.messages > 0 ? std::max(end_ns_, log_time_ns) : log_time_ns;
  chunk_has_messages_ = true;
  ++counts_.messages;
  ++channel_counts_[channel_id];
  if (chunk_.size() >= chunk_bytes_) flushChunk();
}

void McapWriter::emit(const std::string& bytes) {
  file_.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!file_) throw McapError("writing the MCAP file failed (disk full?)");
  crc_ = crc32Of(crc_, bytes);
  offset_ += bytes.size();
}

void McapWriter::flushChunk() {
  if (chunk_.empty()) return;
  std::string c;
  u64(c, chunk_has_messages_ ? chunk_start_ns_ : 0);
  u64(c, chunk_has_messages_ ? chunk_end_ns_ : 0);
  u64(c, chunk_.size());
  u32(c, static_cast<uint32_t>(crc32Of(::crc32(0L, Z_NULL, 0), chunk_)));  // of the uncompressed records
  std::string packed;
  if (compression_ == McapCompression::kZstd) {
    packed.resize(ZSTD_compressBound(chunk_.size()));
    const std::size_t n = ZSTD_compress(packed.data(), packed.size(), chunk_.data(), chunk_.size(), 3);
    if (ZSTD_isError(n)) throw McapError(std::string("zstd: ") + ZSTD_getErrorName(n));
    packed.resize(n);
  }
  const std::string& stored = compression_ == McapCompression::kZstd ? packed : chunk_;
  str(c, compression_ == McapCompression::kZstd ? "zstd" : "");
  u64(c, stored.size());
  c += stored;
  ChunkIndex index{chunk_has_messages_ ? chunk_start_ns_ : 0, chunk_has_messages_ ? chunk_end_ns_ : 0, offset_, 0, 0,
                   chunk_.size(), stored.size(), {}};
  const std::string chunk_record = record(kChunk, c);
  emit(chunk_record);
  index.length = chunk_record.size();
  const uint64_t index_start = offset_;
  for (auto& [channel, entries] : chunk_index_) {
    // In log-time order (messages of one channel may come out of order in the LCM log).
    std::stable_sort(entries.begin(), entries.end());
    std::string m;
    u16(m, channel);
    u32(m, static_cast<uint32_t>(entries.size() * 16));
    for (const auto& [t, off] : entries) u64(m, t), u64(m, off);
    index.index_offsets[channel] = offset_;
    emit(record(kMessageIndex, m));
  }
  index.index_length = offset_ - index_start;
  chunk_indexes_.push_back(std::move(index));
  ++counts_.chunks;
  chunk_.clear();
  chunk_index_.clear();
  chunk_has_messages_ = false;
}

void McapWriter::close() {
  if (closed_) return;
  closed_ = true;
  flushChunk();
  std::string data_end;
  u32(data_end, static_cast<uint32_t>(crc_));  // everything from the magic to here
  emit(record(kDataEnd, data_end));

  const uint64_t summary_start = offset_;
  crc_ = ::crc32(0L, Z_NULL, 0);  // from here the summary CRC
  struct Group {
    uint8_t opcode;
    uint64_t start, length;
  };
  std::vector<Group> groups;
  auto group = [&](uint8_t opcode, const std::vector<std::string>& records) {
    if (records.empty()) return;
    Group g{opcode, offset_, 0};
    for (const auto& r : records) emit(r), g.length += r.size();
    groups.push_back(g);
  };
  std::vector<std::string> records;
  for (std::size_t k = 0; k < schemas_.size(); ++k) records.push_back(schemaRecord(static_cast<uint16_t>(k + 1), schemas_[k]));
  group(kSchema, records);
  records.clear();
  for (std::size_t k = 0; k < channels_.size(); ++k) records.push_back(channelRecord(static_cast<uint16_t>(k), channels_[k]));
  group(kChannel, records);
  std::string stats;
  u64(stats, counts_.messages);
  u16(stats, static_cast<uint16_t>(schemas_.size()));
  u32(stats, static_cast<uint32_t>(channels_.size()));
  u32(stats, 0);  // attachments
  u32(stats, 0);  // metadata
  u32(stats, counts_.chunks);
  u64(stats, counts_.messages > 0 ? start_ns_ : 0);
  u64(stats, counts_.messages > 0 ? end_ns_ : 0);
  std::string counts_map;
  for (const auto& [channel, n] : channel_counts_) u16(counts_map, channel), u64(counts_map, n);
  str(stats, counts_map);
  group(kStatistics, {record(kStatistics, stats)});
  records.clear();
  for (const auto& ci : chunk_indexes_) {
    std::string c;
    u64(c, ci.start_ns);
    u64(c, ci.end_ns);
    u64(c, ci.offset);
    u64(c, ci.length);
    std::string offsets;
    for (const auto& [channel, off] : ci.index_offsets) u16(offsets, channel), u64(offsets, off);
    str(c, offsets);
    u64(c, ci.index_length);
    str(c, compression_ == McapCompression::kZstd ? "zstd" : "");
    u64(c, ci.compressed_size);
    u64(c, ci.size);
    records.push_back(record(kChunkIndex, c));
  }
  group(kChunkIndex, records);
  const uint64_t summary_offset_start = offset_;
  for (const auto& g : groups) {
    std::string c;
    c += static_cast<char>(g.opcode);
    u64(c, g.start);
    u64(c, g.length);
    emit(record(kSummaryOffset, c));
  }
  // The footer: its CRC covers the summary, the summary offsets and the footer up to itself.
  std::string footer;
  footer += static_cast<char>(kFooter);
  u64(footer, 8 + 8 + 4);
  u64(footer, summary_start);
  u64(footer, groups.empty() ? 0 : summary_offset_start);
  const unsigned long summary_crc = crc32Of(crc_, footer);
  u32(footer, static_cast<uint32_t>(summary_crc));
  emit(footer + std::string(kMagic, sizeof(kMagic)));
  file_.flush();
  if (!file_) throw McapError("writing the MCAP file failed (disk full?)");
  counts_.bytes = offset_;
}

}  // namespace glint::exporter
